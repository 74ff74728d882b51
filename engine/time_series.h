// Tabulated functions of time for measured activities: a zero-phase low-pass filter and a C2
// cubic spline that the kinematics can evaluate on any scalar (double, Jet, Dual).
//
// Spline: through samples (t_i, y_i), i = 0..n-1, strictly increasing t, the natural cubic
// spline (y'' = 0 at both ends), stored per interval as
//   y(t) = a_i + b_i x + c_i x^2 + d_i x^3,   x = t - t_i,   t_i <= t < t_{i+1}
// so value, rate and acceleration are continuous everywhere (the integrator and the bias
// accelerations of engine/jet.h need the second derivative). Outside [t_0, t_{n-1}] the end
// intervals' cubics continue, which keeps all three continuous there too.
//
// Filter: second-order Butterworth low-pass run forward and backward (zero phase, fourth
// order in magnitude), the usual treatment of motion-capture angles before differentiation
// (Winter, Biomechanics and Motor Control of Human Movement, 4th ed., 2009, §3.4). The ends
// are padded with an odd reflection of the signal so the filter does not start from zero.
#pragma once

#include <limits>
#include <vector>

namespace genu {

class CubicSpline {
 public:
  CubicSpline() = default;
  // t strictly increasing, at least two samples (checked by the caller; asserted here).
  // Natural ends (zero second derivative), or an end clamped to a given slope (y per unit t):
  // a NaN slope leaves that end natural.
  CubicSpline(const std::vector<double>& t, const std::vector<double>& y,
              double start_slope = std::numeric_limits<double>::quiet_NaN(),
              double end_slope = std::numeric_limits<double>::quiet_NaN());

  bool empty() const { return t_.empty(); }
  double t_front() const { return t_.front(); }
  double t_back() const { return t_.back(); }

  template <typename S>
  S operator()(S t) const {
    const int i = Interval(Value(t));
    const S x = t - t_[i];
    return a_[i] + x * (b_[i] + x * (c_[i] + x * d_[i]));
  }
  // Value, first and second derivative at t.
  struct Sample {
    double value, rate, accel;
  };
  Sample Evaluate(double t) const;

 private:
  int Interval(double t) const;  // i with t_i <= t < t_{i+1}, clamped to [0, n-2]
  static double Value(double x) { return x; }
  template <typename S>
  static double Value(const S& x) {
    return x.v;
  }
  std::vector<double> t_, a_, b_, c_, d_;
};

// y filtered by a zero-phase second-order Butterworth low-pass of cutoff_hz, for samples at
// the uniform interval dt_s. cutoff_hz must lie below the Nyquist frequency 1 / (2 dt_s).
std::vector<double> LowPassZeroPhase(const std::vector<double>& y, double dt_s, double cutoff_hz);

}  // namespace genu
