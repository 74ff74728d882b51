#include "engine/integrator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

#include "engine/forward.h"

namespace genu {
namespace {

// Accepted steps before the Jacobian is refreshed regardless of step failures.
constexpr int kJacobianReuseSteps = 50;

// The active coordinates, in order: x = (q[index[0..n)], u[index[0..n)]).
struct Layout {
  int n = 0;
  std::array<int, kNq> index{};
  explicit Layout(const Model& model) {
    for (int i = 0; i < kNq; ++i) {
      if (model.active[i]) index[n++] = i;
    }
  }
  // The first twelve coordinates active, the turning parts held.
  bool KneeOnly() const {
    if (n != kNqKnee) return false;
    for (int k = 0; k < n; ++k) {
      if (index[k] != k) return false;
    }
    return true;
  }
};

template <typename StateVector>
StateVector Pack(const Layout& a, const Workspace& ws) {
  StateVector x;
  x.resize(2 * a.n);
  for (int k = 0; k < a.n; ++k) {
    x[k] = ws.q[a.index[k]];
    x[a.n + k] = ws.u[a.index[k]];
  }
  return x;
}

template <typename StateVector>
bool HoldsState(const Layout& a, const Workspace& ws, const StateVector& x) {
  for (int k = 0; k < a.n; ++k) {
    if (ws.q[a.index[k]] != x[k] || ws.u[a.index[k]] != x[a.n + k]) return false;
  }
  return true;
}

// dx/dt at (t, x); leaves ws holding that state's stages.
template <typename StateVector>
StateVector Derivative(const Model& model, Workspace& ws, double t,
                       const std::type_identity_t<StateVector>& x, IntegratorStats& stats) {
  const Layout a(model);
  ws.time_s = t;
  for (int k = 0; k < a.n; ++k) {
    ws.q[a.index[k]] = x[k];
    ws.u[a.index[k]] = x[a.n + k];
  }
  Forward(model, ws);
  ++stats.rhs_evaluations;
  StateVector f;
  f.resize(2 * a.n);
  for (int k = 0; k < a.n; ++k) {
    f[k] = ws.u[a.index[k]];
    f[a.n + k] = ws.qacc[a.index[k]];
  }
  return f;
}

// The RMS of the scaled error over the active states.
template <typename StateVector>
double ErrorNorm(const Model& model, const std::type_identity_t<StateVector>& err,
                 const StateVector& x0, const StateVector& x1) {
  const SolverSettings& s = model.solver;
  const int n = static_cast<int>(err.size()) / 2;
  double sum = 0.0;
  for (int i = 0; i < 2 * n; ++i) {
    const double atol = i < n ? s.absolute_tolerance : s.absolute_tolerance_speed;
    const double scale = atol + s.relative_tolerance * std::max(std::abs(x0[i]), std::abs(x1[i]));
    const double e = err[i] / scale;
    sum += e * e;
  }
  return std::sqrt(sum / (2 * n));
}

template <typename StateVector>
bool Finite(const StateVector& v) {
  return v.allFinite();
}

// One Dormand-Prince 5(4) attempt; returns the error norm and the new state and derivative.
template <typename StateVector>
double DormandPrinceStep(const Model& model, Workspace& ws, double t, double h,
                         const StateVector& x, const StateVector& k1, StateVector& x_new,
                         StateVector& k7, IntegratorStats& stats) {
  const StateVector k2 = Derivative<StateVector>(model, ws, t + h / 5, x + h * (k1 / 5), stats);
  const StateVector k3 = Derivative<StateVector>(model, ws, t + 3 * h / 10,
                                                 x + h * (3.0 / 40 * k1 + 9.0 / 40 * k2), stats);
  const StateVector k4 = Derivative<StateVector>(
      model, ws, t + 4 * h / 5, x + h * (44.0 / 45 * k1 - 56.0 / 15 * k2 + 32.0 / 9 * k3), stats);
  const StateVector k5 = Derivative<StateVector>(
      model, ws, t + 8 * h / 9,
      x + h * (19372.0 / 6561 * k1 - 25360.0 / 2187 * k2 + 64448.0 / 6561 * k3 - 212.0 / 729 * k4),
      stats);
  const StateVector k6 =
      Derivative<StateVector>(model, ws, t + h,
                              x + h * (9017.0 / 3168 * k1 - 355.0 / 33 * k2 + 46732.0 / 5247 * k3 +
                                       49.0 / 176 * k4 - 5103.0 / 18656 * k5),
                              stats);
  x_new = x + h * (35.0 / 384 * k1 + 500.0 / 1113 * k3 + 125.0 / 192 * k4 - 2187.0 / 6784 * k5 +
                   11.0 / 84 * k6);
  k7 = Derivative<StateVector>(model, ws, t + h, x_new, stats);
  const StateVector err =
      h * ((35.0 / 384 - 5179.0 / 57600) * k1 + (500.0 / 1113 - 7571.0 / 16695) * k3 +
           (125.0 / 192 - 393.0 / 640) * k4 + (-2187.0 / 6784 + 92097.0 / 339200) * k5 +
           (11.0 / 84 - 187.0 / 2100) * k6 - 1.0 / 40 * k7);
  if (!Finite(x_new) || !Finite(k7)) return std::numeric_limits<double>::infinity();
  return ErrorNorm<StateVector>(model, err, x, x_new);
}

// Forward-difference Jacobian of dx/dt over the active states; the q-rows are exact
// (d q_dot / d u = I).
template <typename StateVector, typename StateMatrix>
void ComputeJacobian(const Model& model, Workspace& ws, double t, const StateVector& x,
                     const StateVector& f, IntegratorState& state,
                     IntegratorCarry<StateVector, StateMatrix>& carry, IntegratorStats& stats) {
  const int n = static_cast<int>(x.size()) / 2;
  carry.jacobian.setZero(2 * n, 2 * n);
  carry.jacobian.topRightCorner(n, n).setIdentity();
  for (int j = 0; j < 2 * n; ++j) {
    StateVector xp = x;
    const double dx = 1e-7 * std::max(1.0, std::abs(x[j])) * (j < n ? 0.1 : 1.0);
    xp[j] += dx;
    const StateVector fp = Derivative<StateVector>(model, ws, t, xp, stats);
    carry.jacobian.col(j).tail(n) = (fp.tail(n) - f.tail(n)) / dx;
  }
  state.have_jacobian = true;
  state.steps_with_jacobian = 0;
  state.w_h = 0.0;
  ++stats.jacobians;
}

// One ROS2 attempt with W = I - gamma h J.
template <typename StateVector, typename StateMatrix>
double Rosenbrock2Step(const Model& model, Workspace& ws, double t, double h, const StateVector& x,
                       const StateVector& f0, IntegratorState& state,
                       IntegratorCarry<StateVector, StateMatrix>& carry, StateVector& x_new,
                       StateVector& f_new, IntegratorStats& stats) {
  constexpr double kGamma = 1.0 + 0.70710678118654752440;
  if (state.w_h != h) {
    carry.w_factor.compute(StateMatrix::Identity(x.size(), x.size()) - kGamma * h * carry.jacobian);
    state.w_h = h;
  }
  const StateVector k1 = carry.w_factor.solve(f0);
  const StateVector f1 = Derivative<StateVector>(model, ws, t + h, x + h * k1, stats);
  const StateVector k2 = carry.w_factor.solve(f1 - 2.0 * k1);
  x_new = x + h * (1.5 * k1 + 0.5 * k2);
  if (!Finite(x_new)) return std::numeric_limits<double>::infinity();
  f_new = Derivative<StateVector>(model, ws, t + h, x_new, stats);
  if (!Finite(f_new)) return std::numeric_limits<double>::infinity();
  return ErrorNorm<StateVector>(model, 0.5 * h * (k1 + k2), x, x_new);
}

// Integrate over the carry's storage (Layout::KneeOnly: the fixed-size knee's, else the
// active set's).
template <typename StateVector, typename StateMatrix>
StepStatus IntegrateWith(const Model& model, const Layout& layout, Workspace& ws, double t_end,
                         IntegratorState& state, IntegratorCarry<StateVector, StateMatrix>& carry,
                         IntegratorStats& stats) {
  const SolverSettings& s = model.solver;
  const bool explicit_method = s.integrator == IntegratorKind::kDormandPrince45;
  const double order = explicit_method ? 5.0 : 2.0;  // of the error estimate
  double t = ws.time_s;
  StateVector x = Pack<StateVector>(layout, ws);
  if (!state.have_derivative) {
    carry.f = Derivative<StateVector>(model, ws, t, x, stats);
    state.have_derivative = true;
  }
  if (!Finite(carry.f)) return StepStatus::kNonFinite;
  while (t < t_end) {
    double h = std::min({state.h, s.max_step_s, t_end - t});
    const bool last = h >= t_end - t;
    if (!explicit_method && !state.have_jacobian) {
      ComputeJacobian(model, ws, t, x, carry.f, state, carry, stats);
    }
    StateVector x_new, f_new;
    const double err =
        explicit_method
            ? DormandPrinceStep(model, ws, t, h, x, carry.f, x_new, f_new, stats)
            : Rosenbrock2Step(model, ws, t, h, x, carry.f, state, carry, x_new, f_new, stats);
    // Next step size from the error (standard controller with safety factor 0.9).
    const double factor =
        err == 0.0 ? 5.0 : std::clamp(0.9 * std::pow(err, -1.0 / order), 0.2, 5.0);
    if (err <= 1.0) {
      t = last ? t_end : t + h;
      x = x_new;
      carry.f = f_new;
      ++stats.steps;
      state.consecutive_rejections = 0;
      if (!explicit_method && ++state.steps_with_jacobian >= kJacobianReuseSteps) {
        state.have_jacobian = false;
      }
      // Keep the proposal when the period end cut this step short.
      if (!last || factor < 1.0) state.h = h * factor;
    } else {
      ++stats.rejected;
      state.h = h * std::min(factor, 0.5);
      // A W-method stays second order with an old Jacobian; a second failure in a row asks
      // for a fresh one (the old one may no longer stabilise the stiff contact modes).
      if (!explicit_method && ++state.consecutive_rejections >= 2) state.have_jacobian = false;
      if (state.h < 1e-12) return StepStatus::kStepTooSmall;
      if (!std::isfinite(err) && state.h < 1e-10) return StepStatus::kNonFinite;
    }
  }
  // Leave ws holding the final state's stages.
  if (ws.time_s != t || !HoldsState(layout, ws, x)) {
    carry.f = Derivative<StateVector>(model, ws, t, x, stats);
  }
  return StepStatus::kOk;
}

}  // namespace

void AddToCarriedAcceleration(const Model& model, const VectorQ& qacc_per_unit, double units,
                              IntegratorState& state) {
  const Layout a(model);
  if (a.KneeOnly()) {
    state.knee.f.tail<kNqKnee>() += qacc_per_unit.head<kNqKnee>() * units;
    return;
  }
  for (int k = 0; k < a.n; ++k) state.active.f[a.n + k] += qacc_per_unit[a.index[k]] * units;
}

StepStatus Integrate(const Model& model, Workspace& ws, double t_end, IntegratorState& state,
                     IntegratorStats& stats) {
  const Layout layout(model);
  if (layout.KneeOnly()) return IntegrateWith(model, layout, ws, t_end, state, state.knee, stats);
  return IntegrateWith(model, layout, ws, t_end, state, state.active, stats);
}

}  // namespace genu
