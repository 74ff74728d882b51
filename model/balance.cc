#include "model/balance.h"

#include <Eigen/QR>

#include <cmath>
#include <limits>
#include <numbers>

#include "engine/kinematics.h"
#include "engine/small_matrix.h"
#include "engine/units.h"

namespace genu {
namespace {

// Body poses at q (double), as Eigen quantities.
struct Poses {
  std::array<Mat3<double>, kNumBodies> R;
  std::array<Vec3<double>, kNumBodies> p;
  Poses(const Model& model, const VectorQ& q, double t = 0.0) {
    BodyPoses<double>(model, q.data(), t, R, p);
  }
  Eigen::Vector3d Point(int body, const Eigen::Vector3d& p_B) const {
    const Vec3<double> w = p[body] + R[body] * Lift<double>(p_B);
    return Eigen::Vector3d(w.x, w.y, w.z);
  }
  double MidfootX(const Model& model) const { return Point(kFoot, model.p_FootoGround_Foot).x(); }
};

// The pelvis's mass at activity time t: times the torso-mass factor in a time-driven activity.
double PelvisMass(const Model& model, double t) {
  const double m = model.bodies[kPelvis].mass_kg;
  return model.driver == ActivityDriver::kTime ? m * model.torso_mass.Factor(t) : m;
}

}  // namespace

TrunkBalance SolveBalancedTrunk(const Model& model, const VectorQ& q, double target_m, double t) {
  const Poses poses(model, q, t);
  // Every body but the pelvis where q puts it; the pelvis's mass at its hip centre.
  const double m_pelvis = PelvisMass(model, t);
  double mass = 0.0, moment_others = 0.0;
  for (int b = 0; b < kNumBodies; ++b) {
    const BodyInertia& body = model.bodies[b];
    mass += b == kPelvis ? m_pelvis : body.mass_kg;
    if (b != kPelvis) moment_others += body.mass_kg * poses.Point(b, body.p_BoBcm_B).x();
  }
  const BodyInertia& pelvis = model.bodies[kPelvis];
  const double x_hip = poses.Point(kPelvis, Eigen::Vector3d::Zero()).x();
  const Eigen::Vector3d& c = pelvis.p_BoBcm_B;
  const double r = std::hypot(c.x(), c.y());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (m_pelvis <= 0.0 || r <= 0.0) return {nan, nan};
  // r sin(θ + φ) = A: the upper body's COM ahead of the hip that balances the rest.
  const double x_target = poses.MidfootX(model) + target_m;
  const double A = (mass * x_target - moment_others) / m_pelvis - x_hip;
  const double ratio = A / r;
  if (std::abs(ratio) > 1.0) return {nan, ratio};
  const double phi = std::atan2(c.x(), c.y());
  return {(std::asin(ratio) - phi) * kDegPerRad, ratio};
}

double KneeNeutralCentreOfMass(const Model& model, const VectorQ& q, double t) {
  const Poses poses(model, q, t);
  const double x_knee = poses.Point(kFemur, Eigen::Vector3d::Zero()).x();
  double mass = 0.0, moment = 0.0;
  for (int b = 0; b < kNumBodies; ++b) {
    const BodyInertia& body = model.bodies[b];
    const bool above = b == kFemur || b == kPatella || b == kPelvis;
    const double m = b == kPelvis ? PelvisMass(model, t) : body.mass_kg;
    mass += m;
    moment += m * (above ? x_knee : poses.Point(b, body.p_BoBcm_B).x());
  }
  return moment / mass - poses.MidfootX(model);
}

double CentreOfMassAheadOfMidfoot(const Model& model, const VectorQ& q) {
  const Poses poses(model, q);
  double mass = 0.0, moment = 0.0;
  for (int b = 0; b < kNumBodies; ++b) {
    const BodyInertia& body = model.bodies[b];
    mass += body.mass_kg;
    moment += body.mass_kg * poses.Point(b, body.p_BoBcm_B).x();
  }
  return moment / mass - poses.MidfootX(model);
}

PolynomialCurveFit FitPolynomialCurve(const std::vector<double>& x, const std::vector<double>& y,
                                      double tolerance, int max_degree) {
  // Least squares in s = x / h (h the largest |x|), which keeps the Vandermonde matrix well
  // conditioned; the coefficients of s^k become those of x^k divided by h^k.
  double h = 0.0;
  for (double v : x) h = std::max(h, std::abs(v));
  if (h == 0.0) h = 1.0;
  const int n = static_cast<int>(x.size());
  PolynomialCurveFit best;
  best.max_error = std::numeric_limits<double>::infinity();
  for (int degree = 1; degree <= max_degree && degree < n; ++degree) {
    Eigen::MatrixXd V(n, degree + 1);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      double s = 1.0;
      for (int k = 0; k <= degree; ++k, s *= x[i] / h) V(i, k) = s;
      b[i] = y[i];
    }
    const Eigen::VectorXd a = V.colPivHouseholderQr().solve(b);
    PolynomialCurveFit fit;
    for (int k = 0; k <= degree; ++k) fit.polynomial.c.push_back(a[k] / std::pow(h, k));
    for (int i = 0; i < n; ++i) {
      const double e = std::abs(fit.polynomial(x[i]) - y[i]);
      if (e > fit.max_error) {
        fit.max_error = e;
        fit.worst_x = x[i];
      }
    }
    if (fit.max_error < best.max_error) best = fit;
    if (best.max_error <= tolerance) break;
  }
  return best;
}

}  // namespace genu
