// (state at t, quadriceps force held) => state at t_end
//
// The equations of motion as a first-order system x = (q, u), dx/dt = (u, qacc(q, u)) over the
// active coordinates,
// integrated over one control period at a time (the quadriceps force is constant within it).
// Two adaptive methods, compared in docs/integrators.md:
//   kDormandPrince45  explicit Runge-Kutta 5(4) (Dormand & Prince 1980), FSAL.
//   kRosenbrock2      linearly implicit ROS2 (Verwer, Spee, Blom & Hundsdorfer, SIAM J Sci
//                     Comput 20:1456, 1999): L-stable, second order for any Jacobian
//                     approximation (a W-method), so the finite-difference Jacobian is
//                     reused over many steps and refreshed only when a step fails.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include "engine/model.h"
#include "engine/workspace.h"

namespace genu {

// The integrated state x = (q_a, u_a): the active coordinates (Model::active) only, in their
// order, and their speeds. The held ones stay in the Workspace at their values and cost
// nothing: no Jacobian columns, no W rows, no share of the error norm. A knee whose active
// coordinates are the first twelve (no turning parts) integrates them in fixed-size storage,
// with the arithmetic of a 12-coordinate model (so its results do not change bit for bit);
// any other active set in storage of the largest size, used up to its own. Nothing is
// allocated.
using StateVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 2 * kNq, 1>;
using StateMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 2 * kNq, 2 * kNq>;
inline constexpr int kNqKnee = kPfTz + 1;  // the knee's twelve coordinates
using KneeStateVector = Eigen::Matrix<double, 2 * kNqKnee, 1>;
using KneeStateMatrix = Eigen::Matrix<double, 2 * kNqKnee, 2 * kNqKnee>;

struct IntegratorStats {
  long steps = 0, rejected = 0, rhs_evaluations = 0, jacobians = 0;
};

// What the integrator carries of the state's derivative and its Jacobian, in one storage.
template <typename Vector, typename Matrix>
struct IntegratorCarry {
  Vector f;  // derivative at the current state (FSAL)
  Matrix jacobian;
  Eigen::PartialPivLU<Matrix> w_factor;
};

// Step-size state carried between calls.
struct IntegratorState {
  double h = 1e-5;  // next step to try, s
  bool have_derivative = false;
  bool have_jacobian = false;
  int steps_with_jacobian = 0, consecutive_rejections = 0;
  double w_h = 0.0;                                        // step the factorised W belongs to
  IntegratorCarry<KneeStateVector, KneeStateMatrix> knee;  // the first twelve active
  IntegratorCarry<StateVector, StateMatrix> active;        // any other active set
  void Invalidate() { have_derivative = have_jacobian = false; }
};

enum class StepStatus { kOk, kNonFinite, kStepTooSmall };

// Adds a change of the accelerations, qacc_per_unit * units (VectorQ, every coordinate; the
// held ones ignored), to the derivative the integrator carries (the quadriceps force changed
// by `units` newtons at a control update).
void AddToCarriedAcceleration(const Model& model, const VectorQ& qacc_per_unit, double units,
                              IntegratorState& state);

// Advances ws from ws.time_s to t_end. On return ws holds the stages of the final state.
StepStatus Integrate(const Model& model, Workspace& ws, double t_end, IntegratorState& state,
                     IntegratorStats& stats);

}  // namespace genu
