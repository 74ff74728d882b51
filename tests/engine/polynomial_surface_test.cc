#include "engine/polynomial_surface.h"
#include "model/surface_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace genu {
namespace {

// h = 1 + 2u + 3v^2: degree 2, graded order (0,0),(1,0),(0,1),(2,0),(1,1),(0,2).
PolynomialSurface HandSurface(PolynomialSurface::Chart chart) {
  PolynomialSurface s;
  s.chart = chart;
  s.degree = 2;
  s.coefficients = {1.0, 2.0, 0.0, 0.0, 0.0, 3.0};
  s.hull.u = {-1.0, 1.0, 1.0, -1.0};
  s.hull.v = {-3.0, -3.0, 3.0, 3.0};
  s.UpdateBounds();
  return s;
}

TEST(PolynomialSurface, GradedIndexOrder) {
  EXPECT_EQ(PolynomialSurface::Index(0, 0), 0);
  EXPECT_EQ(PolynomialSurface::Index(1, 0), 1);
  EXPECT_EQ(PolynomialSurface::Index(0, 1), 2);
  EXPECT_EQ(PolynomialSurface::Index(2, 0), 3);
  EXPECT_EQ(PolynomialSurface::Index(1, 1), 4);
  EXPECT_EQ(PolynomialSurface::Index(0, 2), 5);
  EXPECT_EQ(PolynomialSurface::Index(3, 0), 6);
  EXPECT_EQ(PolynomialSurface::NumCoefficients(4), 15);
}

TEST(PolynomialSurface, HeightGradientAndNormalByHand) {
  const PolynomialSurface s = HandSurface(PolynomialSurface::Chart::kCartesian);
  // At (u, v) = (0.5, 2): h = 1 + 1 + 12 = 14, P_u = 2, P_v = 6 v = 12.
  EXPECT_DOUBLE_EQ(s.Height(0.5, 2.0), 14.0);
  double Pu, Pv;
  s.Gradient(0.5, 2.0, &Pu, &Pv);
  EXPECT_DOUBLE_EQ(Pu, 2.0);
  EXPECT_DOUBLE_EQ(Pv, 12.0);
  double Puu, Puv, Pvv;
  s.SecondDerivatives(0.5, 2.0, &Puu, &Puv, &Pvv);
  EXPECT_DOUBLE_EQ(Puu, 0.0);
  EXPECT_DOUBLE_EQ(Puv, 0.0);
  EXPECT_DOUBLE_EQ(Pvv, 6.0);
  // Outward normal (-P_u, 1, -P_v) / |.| = (-2, 1, -12) / sqrt(149).
  const Eigen::Vector3d n = s.Normal_S(0.5, 2.0);
  const double k = 1.0 / std::sqrt(149.0);
  EXPECT_NEAR(n.x(), -2.0 * k, 1e-15);
  EXPECT_NEAR(n.y(), 1.0 * k, 1e-15);
  EXPECT_NEAR(n.z(), -12.0 * k, 1e-15);
  EXPECT_TRUE(s.Point_S(0.5, 2.0).isApprox(Eigen::Vector3d(0.5, 14.0, 2.0)));
}

TEST(PolynomialSurface, CylindricalNormalIsPerpendicularToTheSurfaceTangents) {
  const PolynomialSurface s = HandSurface(PolynomialSurface::Chart::kCylindrical);
  const double u = 0.4, v = 0.7, e = 1e-6;
  const Eigen::Vector3d su = (s.Point_S(u + e, v) - s.Point_S(u - e, v)) / (2 * e);
  const Eigen::Vector3d sv = (s.Point_S(u, v + e) - s.Point_S(u, v - e)) / (2 * e);
  const Eigen::Vector3d n = s.Normal_S(u, v);
  EXPECT_NEAR(n.norm(), 1.0, 1e-15);
  EXPECT_NEAR(n.dot(su) / su.norm(), 0.0, 1e-9);
  EXPECT_NEAR(n.dot(sv) / sv.norm(), 0.0, 1e-9);
  // Outward: away from the axis.
  EXPECT_GT(n.dot(Eigen::Vector3d(std::cos(u), std::sin(u), 0.0)), 0.0);
  // Chart coordinates of the surface point give back (u, v, P).
  const Eigen::Vector3d uvh = s.Chart_S(s.Point_S(u, v));
  EXPECT_NEAR(uvh.x(), u, 1e-15);
  EXPECT_NEAR(uvh.y(), v, 1e-15);
  EXPECT_NEAR(uvh.z(), s.Height(u, v), 1e-14);
}

TEST(PolynomialSurface, BoundsEncloseTheHeightsAndTaylorBoundHolds) {
  const PolynomialSurface s = HandSurface(PolynomialSurface::Chart::kCartesian);
  // Over [-1, 1] x [-3, 3]: P ranges over [1 - 2, 1 + 2 + 27] = [-1, 30].
  EXPECT_LE(s.bounds.h_min, -1.0);
  EXPECT_GE(s.bounds.h_max, 30.0);
  EXPECT_LE(s.bounds.h_max, 31.0);
  EXPECT_GE(s.bounds.P_vv_max, 6.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0), V(-3.0, 3.0);
  for (int k = 0; k < 1000; ++k) {
    const double u0 = 0.5 * U(rng), v0 = 0.5 * V(rng), du = 0.3, dv = 0.8;
    const double bound = s.HeightUpperBound(u0, v0, du, dv);
    for (double a : {-1.0, 0.0, 1.0}) {
      for (double b : {-1.0, 0.0, 1.0}) EXPECT_LE(s.Height(u0 + a * du, v0 + b * dv), bound);
    }
  }
}

TEST(PolynomialSurface, FitRecoversAnExactCubic) {
  // P = 0.5 - u + 2v + 0.25u^2 - uv + 3v^2 + 0.1u^3 - 0.2u^2 v + 0.3 u v^2 - 0.4 v^3
  const std::vector<double> c = {0.5, -1.0, 2.0, 0.25, -1.0, 3.0, 0.1, -0.2, 0.3, -0.4};
  PolynomialSurface exact;
  exact.degree = 3;
  exact.coefficients = c;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 2.0), V(0.5, 1.5);
  std::vector<double> u, v, h;
  for (int k = 0; k < 200; ++k) {
    u.push_back(U(rng));
    v.push_back(V(rng));
    h.push_back(exact.Height(u.back(), v.back()));
  }
  const PolynomialFit fit = FitPolynomialSurface(u, v, h, 3);
  ASSERT_EQ(fit.coefficients.size(), c.size());
  for (size_t k = 0; k < c.size(); ++k) EXPECT_NEAR(fit.coefficients[k], c[k], 1e-12) << k;
  EXPECT_LT(fit.max_residual_m, 1e-12);
}

TEST(PolynomialSurface, FitOfASpherePatchReportsItsResidual) {
  // h = R - sqrt(R^2 - u^2 - v^2), R = 30 mm, over |u|, |v| <= 10 mm, degree 4. The first term
  // left out is (u^2 + v^2)^3 / (16 R^5), 0.02 mm at the corners.
  const double R = 0.030;
  std::vector<double> u, v, h;
  for (int a = 0; a <= 40; ++a) {
    for (int b = 0; b <= 40; ++b) {
      u.push_back(-0.01 + 0.0005 * a);
      v.push_back(-0.01 + 0.0005 * b);
      h.push_back(R - std::sqrt(R * R - u.back() * u.back() - v.back() * v.back()));
    }
  }
  const PolynomialFit fit = FitPolynomialSurface(u, v, h, 4);
  EXPECT_GT(fit.rms_residual_m, 1e-7);
  EXPECT_LT(fit.rms_residual_m, 5e-6);
  EXPECT_GE(fit.max_residual_m, fit.rms_residual_m);
  EXPECT_LT(fit.max_residual_m, 2e-5);
  // Degree 6 does better.
  EXPECT_LT(FitPolynomialSurface(u, v, h, 6).rms_residual_m, 0.2 * fit.rms_residual_m);
}

TEST(PolynomialSurface, FitWithTooFewOrDegenerateSamplesThrows) {
  EXPECT_THROW(FitPolynomialSurface({0, 1, 2}, {0, 1, 2}, {0, 1, 2}, 2), std::invalid_argument);
  std::vector<double> u(20), v(20, 1.0), h(20);
  for (int k = 0; k < 20; ++k) u[k] = h[k] = k;  // all on v = 1: v is undetermined
  EXPECT_THROW(FitPolynomialSurface(u, v, h, 2), std::invalid_argument);
}

}  // namespace
}  // namespace genu
