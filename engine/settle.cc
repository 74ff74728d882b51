#include "engine/settle.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <vector>

#include "engine/forward.h"

namespace genu {
namespace {

bool IsRotation(int i) {
  return i == kKneeFlexion || i == kKneeAdduction || i == kKneeRotation || i == kPfFlexion ||
         i == kPfTilt || i == kPfSpin || i == kBearingRotation || i == kPinRotation;
}

// The unknowns: N coordinates in fixed-size vectors. A knee whose active coordinates are the
// first twelve (no turning parts) solves for exactly those (N = 12), with the arithmetic of a
// 12-coordinate model; any other active set solves over all 14, a held coordinate's residual
// 0 and its Jacobian column a unit one, so that its step is 0.
template <int N>
struct Unknowns {
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  std::array<bool, N> held{};
  explicit Unknowns(const Model& model) {
    for (int k = 0; k < N; ++k) held[k] = !model.active[k];
  }
  static Vector Gather(const VectorQ& q) { return q.template head<N>(); }
  // The coordinates of z, the others from `base`.
  static VectorQ Scatter(const Vector& z, VectorQ base) {
    base.template head<N>() = z;
    return base;
  }
};

// Unknowns z: z[0] = quadriceps force (N), z[i] = q[i] for i >= 1 (flexion is held).
// Residuals: the generalised forces, scaled by their tolerances.
template <int N>
typename Unknowns<N>::Vector Residual(const Model& model, Workspace& ws, const Unknowns<N>& a,
                                      const typename Unknowns<N>::Vector& z, double flexion) {
  ws.q.template head<N>() = z;
  ws.q[kKneeFlexion] = flexion;
  ws.u.setZero();
  ws.quadriceps_force_N = z[0];
  Forward(model, ws);
  typename Unknowns<N>::Vector r = (ws.qfrc_applied - ws.qfrc_bias).template head<N>();
  for (int i = 0; i < N; ++i) {
    r[i] = a.held[i] ? 0.0
                     : r[i] / (IsRotation(i) ? model.solver.settle_moment_tolerance_N_m
                                             : model.solver.settle_force_tolerance_N);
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
template <typename Vector>
Vector Bounded(const Vector& step) {
  double scale = 1.0;
  for (int i = 0; i < step.size(); ++i) {
    if (std::abs(step[i]) * scale > StepLimit(i)) scale = StepLimit(i) / std::abs(step[i]);
  }
  return scale * step;
}

template <typename Vector>
bool Converged(const Vector& r) {
  return r.allFinite() && r.cwiseAbs().maxCoeff() < 1.0;
}

// Damped Newton at a held flexion (rad) from z (z[0] = F_Q), for at most max_iterations
// iterations; z and r (its scaled residual) end at the best state found. With
// hold_quadriceps, F_Q stays at z[0] and the flexion residual is left out (the eleven
// positions are solved for that F_Q). Returns the iterations taken.
template <int N>
int Solve(const Model& model, Workspace& ws, const Unknowns<N>& a, double flexion,
          bool hold_quadriceps, int max_iterations, typename Unknowns<N>::Vector& z,
          typename Unknowns<N>::Vector& r) {
  using Vector = typename Unknowns<N>::Vector;
  using Matrix = typename Unknowns<N>::Matrix;
  auto effective = [&](Vector v) {
    if (hold_quadriceps) v[0] = 0.0;
    return v;
  };
  r = Residual(model, ws, a, z, flexion);
  int iterations = 0;
  for (; iterations < max_iterations && !Converged(effective(r)); ++iterations) {
    Matrix J;
    for (int j = 0; j < N; ++j) {
      if (a.held[j]) {
        J.col(j) = Vector::Unit(j);
        continue;
      }
      Vector zp = z;
      const double h = j == 0 ? 1e-3 : (IsRotation(j) ? 1e-7 : 1e-8);
      zp[j] += h;
      J.col(j) = (Residual(model, ws, a, zp, flexion) - r) / h;
    }
    const Vector re = effective(r);
    if (hold_quadriceps) {
      J.row(0).setZero();
      J.col(0).setZero();
      J(0, 0) = 1.0;
    }
    // Newton step first, then Levenberg-Marquardt steps of growing damping when the residual
    // does not fall (contact makes the residual only piecewise smooth).
    const Matrix JtJ = J.transpose() * J;
    const Vector Jtr = J.transpose() * re;
    Vector z_try, r_try;
    bool improved = false;
    double lambda = 0.0;
    for (int k = 0; k < 24 && !improved; ++k) {
      const Vector step = Bounded(
          lambda == 0.0
              ? Vector(J.fullPivLu().solve(-re))
              : Vector((JtJ + lambda * Matrix(JtJ.diagonal().asDiagonal())).ldlt().solve(-Jtr)));
      // A short backtracking line search along each candidate direction.
      double alpha = 1.0;
      for (int b = 0; b < 4 && !improved; ++b, alpha *= 0.5) {
        z_try = z + alpha * step;
        z_try[0] = std::max(0.0, z_try[0]);
        r_try = Residual(model, ws, a, z_try, flexion);
        improved = r_try.allFinite() && effective(r_try).norm() < re.norm();
      }
      lambda = lambda == 0.0 ? 1e-3 : lambda * 10.0;
    }
    if (!improved) break;
    z = z_try;
    r = r_try;
  }
  return iterations;
}

// The quadriceps force and the positions solved in turn: the positions for a held F_Q, then
// a secant step of F_Q on the flexion residual, until both vanish. Slower than the joint
// solve, but each position solve is a well-posed equilibrium of loaded components, while the
// joint solve can stall far from equilibrium when it starts with an unloaded quadriceps.
template <int N>
int SolveInTurn(const Model& model, Workspace& ws, const Unknowns<N>& a, double flexion,
                typename Unknowns<N>::Vector& z, typename Unknowns<N>::Vector& r) {
  int iterations = Solve(model, ws, a, flexion, true, 50, z, r);
  // First F_Q step from an assumed 30 mm effective extensor arm (docs/deep_knee_bend.md §6).
  double f_prev = z[0], r_prev = r[0];
  z[0] = std::max(0.0, z[0] + r[0] * model.solver.settle_moment_tolerance_N_m / 0.03);
  for (int k = 0; k < 30; ++k) {
    iterations += Solve(model, ws, a, flexion, true, 50, z, r);
    if (Converged(r)) break;
    const double slope = (r[0] - r_prev) / (z[0] - f_prev);
    f_prev = z[0];
    r_prev = r[0];
    if (!std::isfinite(slope) || slope >= 0.0) break;  // F_Q no longer extends the knee
    z[0] = std::max(0.0, z[0] - r[0] / slope);
  }
  return iterations;
}

// MODEL.md §8's reference method: every unknown steps along the sign of its residual (F_Q up
// while the knee's flexion residual flexes it, a position toward the force on it), its step
// halved when that sign flips and grown by half when it holds (a per-unknown adaptive step,
// so that an unknown far from its equilibrium travels while one near it closes in). One
// right-hand side per iteration, and no Jacobian: it does not stall where the Jacobian is
// singular or the residual steps, as where a component floats in a clearance (a hinge's
// housing and box walls, with no ligament about it) and a Newton step is either unbounded or
// reversed by the contact it meets. It ends where Newton can take over: z and r at the state
// of the smallest residual met. Returns the iterations taken.
// The quadriceps force the sign search may reach, body weights: twice the largest a knee
// carries in the activities (deep flexion, 5-8 BW). An equilibrium beyond it balances the
// quadriceps against stretched ligaments (a false one), and the search stops short of it.
constexpr double kMaxQuadricepsBW = 15.0;

template <int N>
int RelaxBySign(const Model& model, Workspace& ws, const Unknowns<N>& a, double flexion,
                int max_iterations, typename Unknowns<N>::Vector& z,
                typename Unknowns<N>::Vector& r) {
  using Vector = typename Unknowns<N>::Vector;
  constexpr double deg = std::numbers::pi / 180.0;
  // First and largest steps: F_Q 10 / 200 N; rotations 0.2 / 2 deg; translations 0.1 / 1 mm.
  auto first_step = [](int i) { return i == 0 ? 10.0 : (IsRotation(i) ? 0.2 * deg : 1e-4); };
  auto largest_step = [](int i) { return i == 0 ? 200.0 : (IsRotation(i) ? 2.0 * deg : 1e-3); };
  Vector step, sign_prev = Vector::Zero();
  for (int i = 0; i < N; ++i) step[i] = first_step(i);
  Vector zc = z;
  Vector rc = Residual(model, ws, a, zc, flexion);
  r = rc;
  int iterations = 0;
  for (; iterations < max_iterations && !Converged(rc); ++iterations) {
    for (int i = 0; i < N; ++i) {
      if (a.held[i]) continue;
      const double sign = rc[i] > 0.0 ? 1.0 : (rc[i] < 0.0 ? -1.0 : 0.0);
      if (sign * sign_prev[i] < 0.0) {
        step[i] *= 0.5;
        sign_prev[i] = 0.0;  // no move this iteration: the next sign decides
        continue;
      }
      if (sign * sign_prev[i] > 0.0) step[i] = std::min(1.5 * step[i], largest_step(i));
      zc[i] += sign * step[i];
      sign_prev[i] = sign;
    }
    zc[0] = std::clamp(zc[0], 0.0, kMaxQuadricepsBW * model.body_weight_N);
    rc = Residual(model, ws, a, zc, flexion);
    if (!rc.allFinite()) break;
    if (rc.norm() < r.norm()) {
      z = zc;
      r = rc;
    }
  }
  return iterations;
}

// A settled patella that a knee can hold: it flexes with the knee (pf_flexion runs opposite to
// knee flexion, about -0.7 of it in a bend, docs/frames.md), and neither spins nor tilts by more
// than 30 deg. The searches can end in equilibria outside these bounds (a patella turned
// upside down, or spun off the groove) which balance every residual but are no knee's.
bool PatellaPlausible(const VectorQ& q, double flexion) {
  constexpr double deg = std::numbers::pi / 180.0;
  const double pf = q[kPfFlexion];
  return pf <= 10.0 * deg && pf >= -(std::abs(flexion) + 20.0 * deg) &&
         std::abs(q[kPfSpin]) <= 30.0 * deg && std::abs(q[kPfTilt]) <= 30.0 * deg;
}

// Settle over N unknowns (Unknowns); fills every field of result but the message.
template <int N>
void SettleOver(const Model& model, Workspace& ws, SettleResult& result) {
  using Vector = typename Unknowns<N>::Vector;
  const Unknowns<N> a(model);
  const VectorQ held = ws.q;  // the held coordinates keep their values
  const double flexion = ws.q[kKneeFlexion];
  // Starts: at a flexed start, the placement with the patella carried along the groove
  // (engine/model.h) first, then the state given (the zero-height placement).
  std::vector<Vector> starts;
  if (model.q_initial_on_groove != model.q_initial) {
    starts.push_back(a.Gather(model.q_initial_on_groove));
  }
  starts.push_back(a.Gather(ws.q));
  // The best state: a plausible patella first (PatellaPlausible), then the smaller residual.
  Vector z, r;
  bool first = true, plausible = false;
  for (size_t s = 0; s < starts.size() && (first || !Converged(r) || !plausible); ++s) {
    Vector zs = starts[s], rs;
    zs[0] = ws.quadriceps_force_N;
    const Vector z_start = zs;
    result.iterations += Solve(model, ws, a, flexion, false, 100, zs, rs);
    bool in_turn = false, by_sign = false;
    if (!Converged(rs)) {
      Vector zt = z_start, rt;
      result.iterations += SolveInTurn(model, ws, a, flexion, zt, rt);
      if (rt.norm() < rs.norm()) {
        zs = zt;
        rs = rt;
        in_turn = true;
      }
    }
    if (!Converged(rs)) {
      // The reference method from the start, then Newton from where it ends.
      Vector zr = z_start, rr;
      result.iterations += RelaxBySign(model, ws, a, flexion, 4000, zr, rr);
      if (!Converged(rr)) result.iterations += Solve(model, ws, a, flexion, false, 50, zr, rr);
      // Taken only when it settles: where it does not either, the Newton searches' best state
      // stands (a measured heel strike's, docs/validation.md), as before this search existed.
      if (Converged(rr)) {
        zs = zr;
        rs = rr;
        in_turn = false;
        by_sign = true;
      }
    }
    const bool plausible_s = PatellaPlausible(a.Scatter(zs, held), flexion);
    if (first || (plausible_s && !plausible) ||
        (plausible_s == plausible && rs.norm() < r.norm())) {
      z = zs;
      r = rs;
      plausible = plausible_s;
      result.in_turn = in_turn;
      result.by_sign = by_sign;
      result.on_groove = starts.size() > 1 && s == 0;
    }
    first = false;
  }
  r = Residual(model, ws, a, z, flexion);  // leave ws at the final state
  result.patella_plausible = plausible;
  result.converged = Converged(r) && plausible;
  // The largest residuals; a non-finite one (a degenerate state) is reported as NaN, not lost
  // to std::max.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < N; ++i) {
    double& largest = IsRotation(i) ? result.max_moment_residual_N_m : result.max_force_residual_N;
    const double tolerance = IsRotation(i) ? model.solver.settle_moment_tolerance_N_m
                                           : model.solver.settle_force_tolerance_N;
    const double v = std::abs(r[i]) * tolerance;
    largest = std::isfinite(v) && std::isfinite(largest) ? std::max(largest, v) : nan;
  }
}

}  // namespace

SettleResult Settle(const Model& model, Workspace& ws) {
  SettleResult result;
  bool knee_only = true;  // the first twelve coordinates active, the turning parts held
  for (int i = 0; i < kNq; ++i) knee_only = knee_only && model.active[i] == (i < kPfTz + 1);
  if (knee_only) {
    SettleOver<kPfTz + 1>(model, ws, result);
  } else {
    SettleOver<kNq>(model, ws, result);
  }
  const bool plausible = result.patella_plausible;
  std::ostringstream msg;
  msg << (result.converged ? "settled" : "not settled") << " after " << result.iterations
      << " Newton iterations";
  if (!plausible) msg << " (the patella's pose is implausible)";
  if (result.on_groove) msg << " (from the patella carried along the groove)";
  if (result.in_turn) msg << " (quadriceps force and positions in turn)";
  if (result.by_sign) msg << " (stepping by the residuals' signs, then Newton)";
  msg << ": residuals " << result.max_force_residual_N << " N, " << result.max_moment_residual_N_m
      << " N m; quadriceps " << ws.quadriceps_force_N << " N";
  result.message = msg.str();
  return result;
}

}  // namespace genu
