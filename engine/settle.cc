#include "engine/settle.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "engine/forward.h"

namespace genu {
namespace {

bool IsRotation(int i) {
  return i == kKneeFlexion || i == kKneeAdduction || i == kKneeRotation || i == kPfFlexion ||
         i == kPfTilt || i == kPfSpin;
}

// Unknowns z: z[0] = quadriceps force (N), z[i] = q[i] for i >= 1 (flexion is held).
// Residuals: the generalised forces, scaled by their tolerances.
VectorQ Residual(const Model& model, Workspace& ws, const VectorQ& z, double flexion) {
  ws.q = z;
  ws.q[kKneeFlexion] = flexion;
  ws.u.setZero();
  ws.quadriceps_force_N = z[0];
  Forward(model, ws);
  VectorQ r = ws.qfrc_applied - ws.qfrc_bias;
  for (int i = 0; i < kNq; ++i) {
    r[i] /= IsRotation(i) ? model.solver.settle_moment_tolerance_N_m
                          : model.solver.settle_force_tolerance_N;
  }
  return r;
}

// The largest change of a coordinate in one step: 5 deg of rotation, 2 mm of translation (a
// point of a 16 mm button moves 1.4 mm when it turns by 5 deg), about the range over which the
// contact's linearisation holds. The quadriceps force is not bounded.
double StepLimit(int i) {
  if (i == 0) return std::numeric_limits<double>::infinity();
  return IsRotation(i) ? 5.0 * std::numbers::pi / 180.0 : 2e-3;
}

// A candidate step shortened (its direction kept) so that no coordinate moves further than its
// limit. Without the bound, one Newton step from the zero-height placement can turn the
// patellar button by tens of degrees in spin, which the contact of a rotationally symmetric
// button does not resist and the unloaded patellar ligament hardly does, and carry it across
// the trochlea's hull, where its points no longer push back; the search then ends in a false
// equilibrium with the button millimetres inside the groove.
VectorQ Bounded(const VectorQ& step) {
  double scale = 1.0;
  for (int i = 0; i < kNq; ++i) {
    if (std::abs(step[i]) * scale > StepLimit(i)) scale = StepLimit(i) / std::abs(step[i]);
  }
  return scale * step;
}

}  // namespace

SettleResult Settle(const Model& model, Workspace& ws) {
  SettleResult result;
  const double flexion = ws.q[kKneeFlexion];
  VectorQ z = ws.q;
  z[0] = ws.quadriceps_force_N;
  VectorQ r = Residual(model, ws, z, flexion);
  auto converged = [](const VectorQ& r) { return r.cwiseAbs().maxCoeff() < 1.0; };
  for (result.iterations = 0; result.iterations < 100 && !converged(r); ++result.iterations) {
    MatrixQ J;
    for (int j = 0; j < kNq; ++j) {
      VectorQ zp = z;
      const double h = j == 0 ? 1e-3 : (IsRotation(j) ? 1e-7 : 1e-8);
      zp[j] += h;
      J.col(j) = (Residual(model, ws, zp, flexion) - r) / h;
    }
    // Newton step first, then Levenberg-Marquardt steps of growing damping when the residual
    // does not fall (contact makes the residual only piecewise smooth).
    const MatrixQ JtJ = J.transpose() * J;
    const VectorQ Jtr = J.transpose() * r;
    VectorQ z_try, r_try;
    bool improved = false;
    double lambda = 0.0;
    for (int k = 0; k < 24 && !improved; ++k) {
      const VectorQ step = Bounded(
          lambda == 0.0
              ? VectorQ(J.fullPivLu().solve(-r))
              : VectorQ((JtJ + lambda * MatrixQ(JtJ.diagonal().asDiagonal())).ldlt().solve(-Jtr)));
      // A short backtracking line search along each candidate direction.
      double alpha = 1.0;
      for (int b = 0; b < 4 && !improved; ++b, alpha *= 0.5) {
        z_try = z + alpha * step;
        z_try[0] = std::max(0.0, z_try[0]);
        r_try = Residual(model, ws, z_try, flexion);
        improved = r_try.allFinite() && r_try.norm() < r.norm();
      }
      lambda = lambda == 0.0 ? 1e-3 : lambda * 10.0;
    }
    if (!improved) break;
    z = z_try;
    r = r_try;
  }
  r = Residual(model, ws, z, flexion);  // leave ws at the final state
  result.converged = converged(r);
  for (int i = 0; i < kNq; ++i) {
    if (IsRotation(i)) {
      result.max_moment_residual_N_m =
          std::max(result.max_moment_residual_N_m,
                   std::abs(r[i]) * model.solver.settle_moment_tolerance_N_m);
    } else {
      result.max_force_residual_N = std::max(
          result.max_force_residual_N, std::abs(r[i]) * model.solver.settle_force_tolerance_N);
    }
  }
  std::ostringstream msg;
  msg << (result.converged ? "settled" : "not settled") << " after " << result.iterations
      << " Newton iterations: residuals " << result.max_force_residual_N << " N, "
      << result.max_moment_residual_N_m << " N m; quadriceps " << ws.quadriceps_force_N << " N";
  result.message = msg.str();
  return result;
}

}  // namespace genu
