#include "engine/time_series.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace genu {

CubicSpline::CubicSpline(const std::vector<double>& t, const std::vector<double>& y,
                         double start_slope, double end_slope)
    : t_(t), a_(y) {
  const int n = static_cast<int>(t.size());
  assert(n >= 2 && y.size() == t.size());
  // Second derivatives m_i from the tridiagonal continuity conditions (Thomas algorithm). A
  // natural end has m = 0; an end clamped to slope s has 2 h m_0 + h m_1 = 6 ((y_1 - y_0) / h - s)
  // (and its mirror at the other end).
  std::vector<double> h(n - 1), m(n, 0.0), diag(n, 1.0), rhs(n, 0.0), upper(n, 0.0), lower(n, 0.0);
  for (int i = 0; i + 1 < n; ++i) h[i] = t[i + 1] - t[i];
  if (!std::isnan(start_slope)) {
    diag[0] = 2.0 * h[0];
    upper[0] = h[0];
    rhs[0] = 6.0 * ((y[1] - y[0]) / h[0] - start_slope);
  }
  for (int i = 1; i + 1 < n; ++i) {
    lower[i] = h[i - 1];
    diag[i] = 2.0 * (h[i - 1] + h[i]);
    upper[i] = h[i];
    rhs[i] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
  }
  if (!std::isnan(end_slope)) {
    lower[n - 1] = h[n - 2];
    diag[n - 1] = 2.0 * h[n - 2];
    rhs[n - 1] = 6.0 * (end_slope - (y[n - 1] - y[n - 2]) / h[n - 2]);
  }
  // Forward elimination of each lower entry with the row above, then back substitution.
  for (int i = 1; i < n; ++i) {
    const double w = lower[i] / diag[i - 1];
    diag[i] -= w * upper[i - 1];
    rhs[i] -= w * rhs[i - 1];
  }
  m[n - 1] = rhs[n - 1] / diag[n - 1];
  for (int i = n - 2; i >= 0; --i) m[i] = (rhs[i] - upper[i] * m[i + 1]) / diag[i];
  b_.resize(n - 1);
  c_.resize(n - 1);
  d_.resize(n - 1);
  a_.resize(n - 1);
  for (int i = 0; i + 1 < n; ++i) {
    b_[i] = (y[i + 1] - y[i]) / h[i] - h[i] * (2.0 * m[i] + m[i + 1]) / 6.0;
    c_[i] = 0.5 * m[i];
    d_[i] = (m[i + 1] - m[i]) / (6.0 * h[i]);
  }
}

int CubicSpline::Interval(double t) const {
  const int n = static_cast<int>(t_.size());
  const auto it = std::upper_bound(t_.begin(), t_.end(), t);
  const int i = static_cast<int>(it - t_.begin()) - 1;
  return std::clamp(i, 0, n - 2);
}

CubicSpline::Sample CubicSpline::Evaluate(double t) const {
  const int i = Interval(t);
  const double x = t - t_[i];
  return {a_[i] + x * (b_[i] + x * (c_[i] + x * d_[i])),
          b_[i] + x * (2.0 * c_[i] + 3.0 * x * d_[i]), 2.0 * c_[i] + 6.0 * x * d_[i]};
}

std::vector<double> LowPassZeroPhase(const std::vector<double>& y, double dt_s, double cutoff_hz) {
  const int n = static_cast<int>(y.size());
  if (n < 2) return y;
  // Bilinear transform with the cutoff pre-warped: K = tan(pi fc dt).
  const double k = std::tan(std::numbers::pi * cutoff_hz * dt_s);
  const double norm = 1.0 + std::numbers::sqrt2 * k + k * k;
  const double b0 = k * k / norm, b1 = 2.0 * b0, b2 = b0;
  const double a1 = 2.0 * (k * k - 1.0) / norm;
  const double a2 = (1.0 - std::numbers::sqrt2 * k + k * k) / norm;

  // Odd reflection about each end: 2 y_0 - y_i before, 2 y_{n-1} - y_{n-1-i} after.
  const int pad = std::min(n - 1, 3 * static_cast<int>(std::ceil(1.0 / (cutoff_hz * dt_s))));
  std::vector<double> x;
  x.reserve(n + 2 * pad);
  for (int i = pad; i >= 1; --i) x.push_back(2.0 * y[0] - y[i]);
  x.insert(x.end(), y.begin(), y.end());
  for (int i = 1; i <= pad; ++i) x.push_back(2.0 * y[n - 1] - y[n - 1 - i]);

  // One pass, started in the steady state of its first input (unit gain at zero frequency).
  auto pass = [&](std::vector<double>& s) {
    double x1 = s[0], x2 = s[0], y1 = s[0], y2 = s[0];
    for (double& v : s) {
      const double out = b0 * v + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1;
      x1 = v;
      y2 = y1;
      y1 = out;
      v = out;
    }
  };
  pass(x);
  std::reverse(x.begin(), x.end());
  pass(x);
  std::reverse(x.begin(), x.end());
  return std::vector<double>(x.begin() + pad, x.begin() + pad + n);
}

}  // namespace genu
