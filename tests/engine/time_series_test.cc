// The C2 spline and the zero-phase low-pass of engine/time_series.h: interpolation, derivatives
// against finite differences, continuity at the knots, Taylor-number evaluation, filter gain.
#include "engine/time_series.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/jet.h"

namespace genu {
namespace {

// Samples of sin(2 pi f t) + 0.3 t^2 on a non-uniform grid.
struct Samples {
  std::vector<double> t, y;
};
Samples Smooth() {
  Samples s;
  for (int i = 0; i <= 80; ++i) {
    const double t = 0.025 * i + 0.004 * std::sin(1.7 * i);
    s.t.push_back(t);
    s.y.push_back(std::sin(2.0 * std::numbers::pi * 0.8 * t) + 0.3 * t * t);
  }
  return s;
}

TEST(CubicSpline, InterpolatesEverySample) {
  const Samples s = Smooth();
  const CubicSpline spline(s.t, s.y);
  for (size_t i = 0; i < s.t.size(); ++i) EXPECT_NEAR(spline(s.t[i]), s.y[i], 1e-12) << i;
}

TEST(CubicSpline, RateAndAccelerationMatchFiniteDifferences) {
  const Samples s = Smooth();
  const CubicSpline spline(s.t, s.y);
  const double h = 1e-5;
  for (double t = 0.013; t < 1.99; t += 0.0371) {
    const CubicSpline::Sample e = spline.Evaluate(t);
    const double rate_fd = (spline(t + h) - spline(t - h)) / (2.0 * h);
    const double accel_fd = (spline.Evaluate(t + h).rate - spline.Evaluate(t - h).rate) / (2.0 * h);
    EXPECT_NEAR(e.rate, rate_fd, 1e-6 * (1.0 + std::abs(e.rate))) << t;
    EXPECT_NEAR(e.accel, accel_fd, 1e-4 * (1.0 + std::abs(e.accel))) << t;
  }
}

TEST(CubicSpline, ValueRateAndAccelerationContinuousAtKnots) {
  const Samples s = Smooth();
  const CubicSpline spline(s.t, s.y);
  for (size_t i = 1; i + 1 < s.t.size(); ++i) {
    const CubicSpline::Sample before = spline.Evaluate(s.t[i] - 1e-12);
    const CubicSpline::Sample after = spline.Evaluate(s.t[i]);
    EXPECT_NEAR(before.value, after.value, 1e-9) << i;
    EXPECT_NEAR(before.rate, after.rate, 1e-7) << i;
    EXPECT_NEAR(before.accel, after.accel, 1e-5) << i;
  }
}

TEST(CubicSpline, ApproximatesTheSampledFunctionAndItsDerivatives) {
  const Samples s = Smooth();
  const CubicSpline spline(s.t, s.y);
  const double w = 2.0 * std::numbers::pi * 0.8;
  for (double t = 0.3; t < 1.7; t += 0.05) {
    const CubicSpline::Sample e = spline.Evaluate(t);
    EXPECT_NEAR(e.value, std::sin(w * t) + 0.3 * t * t, 1e-5);
    EXPECT_NEAR(e.rate, w * std::cos(w * t) + 0.6 * t, 1e-3);
    EXPECT_NEAR(e.accel, -w * w * std::sin(w * t) + 0.6, 0.05);
  }
}

TEST(CubicSpline, TaylorNumbersCarryRateAndAcceleration) {
  // Along t = t0 + s: d1 is the rate, d2 the acceleration.
  const Samples s = Smooth();
  const CubicSpline spline(s.t, s.y);
  for (double t = 0.1; t < 1.9; t += 0.23) {
    const Jet j = spline(Jet(t, 1.0, 0.0));
    const CubicSpline::Sample e = spline.Evaluate(t);
    EXPECT_DOUBLE_EQ(j.v, e.value);
    EXPECT_NEAR(j.d1, e.rate, 1e-12 * (1 + std::abs(e.rate)));
    EXPECT_NEAR(j.d2, e.accel, 1e-10 * (1 + std::abs(e.accel)));
  }
}

// Clamped ends take the slopes given and still pass through every sample with C2 joins; a
// cubic polynomial is reproduced exactly by the spline clamped to its own end slopes (a
// natural spline would bend it at the ends).
TEST(CubicSpline, ClampedEndsTakeTheirSlopesAndReproduceACubic) {
  auto cubic = [](double t) { return 1.0 - 2.0 * t + 0.5 * t * t + 0.25 * t * t * t; };
  auto slope = [](double t) { return -2.0 + t + 0.75 * t * t; };
  std::vector<double> t, y;
  for (int i = 0; i <= 6; ++i) {
    t.push_back(0.3 * i + 0.05 * (i % 2));
    y.push_back(cubic(t.back()));
  }
  const CubicSpline clamped(t, y, slope(t.front()), slope(t.back()));
  for (double x = t.front(); x <= t.back(); x += 0.013) {
    EXPECT_NEAR(clamped(x), cubic(x), 1e-12) << x;
    EXPECT_NEAR(clamped.Evaluate(x).rate, slope(x), 1e-11) << x;
  }
  const CubicSpline start_at_rest(t, y, 0.0);
  EXPECT_NEAR(start_at_rest.Evaluate(t.front()).rate, 0.0, 1e-12);
  EXPECT_NEAR(start_at_rest.Evaluate(t.back()).accel, 0.0, 1e-9);  // the other end natural
  for (size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(start_at_rest(t[i]), y[i], 1e-12) << i;
}

TEST(CubicSpline, TwoSamplesAreAStraightLine) {
  const CubicSpline spline({1.0, 3.0}, {2.0, 6.0});
  EXPECT_DOUBLE_EQ(spline(2.0), 4.0);
  EXPECT_DOUBLE_EQ(spline.Evaluate(2.5).rate, 2.0);
  EXPECT_DOUBLE_EQ(spline.Evaluate(2.5).accel, 0.0);
}

TEST(LowPassZeroPhase, KeepsConstantsAndSlowSinesAttenuatesFastOnes) {
  const double dt = 1.0 / 120.0;
  std::vector<double> constant(240, 3.5), slow, fast;
  for (int i = 0; i < 240; ++i) {
    slow.push_back(std::sin(2.0 * std::numbers::pi * 1.0 * i * dt));
    fast.push_back(std::sin(2.0 * std::numbers::pi * 30.0 * i * dt));
  }
  const std::vector<double> c = LowPassZeroPhase(constant, dt, 6.0);
  const std::vector<double> s = LowPassZeroPhase(slow, dt, 6.0);
  const std::vector<double> f = LowPassZeroPhase(fast, dt, 6.0);
  for (double v : c) EXPECT_NEAR(v, 3.5, 1e-9);
  // Away from the ends: no phase shift, gain 1 / (1 + (1/6)^4) for the two passes.
  for (int i = 60; i < 180; ++i) {
    EXPECT_NEAR(s[i], slow[i], 2e-3) << i;
    EXPECT_LT(std::abs(f[i]), 0.01) << i;  // (6/30)^4 = 0.0016 by the two passes
  }
}

}  // namespace
}  // namespace genu
