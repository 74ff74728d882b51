#include "engine/controller.h"

#include "engine/inverse.h"
#include "engine/units.h"

#include <algorithm>
#include <numbers>

namespace genu {

FlexionProfile::Sample FlexionProfile::operator()(double t) const {
  if (turn_around) {
    // Two ramps of half the duration each: down to the turn-around, back up to return_deg.
    const FlexionProfile down{start_deg, end_deg, 0.5 * duration_s, blend_s};
    if (t <= down.duration_s) return down(t);
    const FlexionProfile up{end_deg, return_deg, down.duration_s, blend_s};
    return up(t - down.duration_s);
  }
  // Constant rate r between two blends of length T_b in which the rate follows the quintic
  // smoothstep 10 s^3 - 15 s^4 + 6 s^5; each blend covers r T_b / 2.
  const double span = end_deg - start_deg;
  const double tb = std::min(blend_s, 0.5 * duration_s);
  const double r = span / (duration_s - tb);
  auto blend = [&](double tau, double& x, double& v, double& a) {
    // Distance, rate and acceleration after tau (0..1) of a blend that speeds up.
    const double t2 = tau * tau, t3 = t2 * tau, t4 = t3 * tau;
    x = r * tb * (2.5 * t4 - 3.0 * t4 * tau + t4 * t2);
    v = r * (10.0 * t3 - 15.0 * t4 + 6.0 * t4 * tau);
    a = tb > 0.0 ? r / tb * (30.0 * t2 - 60.0 * t3 + 30.0 * t4) : 0.0;
  };
  double x = 0.0, v = 0.0, a = 0.0;
  if (t <= 0.0) {
    return {start_deg, 0.0, 0.0};
  } else if (t >= duration_s) {
    return {end_deg, 0.0, 0.0};
  } else if (t < tb) {
    blend(t / tb, x, v, a);
    return {start_deg + x, v, a};
  } else if (t <= duration_s - tb) {
    return {start_deg + 0.5 * r * tb + r * (t - tb), r, 0.0};
  }
  blend((duration_s - t) / tb, x, v, a);
  return {end_deg - x, v, -a};
}

FlexionProfile::Sample DesiredFlexion(const Model& model, double t) {
  if (model.driver == ActivityDriver::kTime) {
    const CubicSpline::Sample s =
        model.timed.desired_flexion_deg.Evaluate(model.timed.trial_start_s + t);
    return {s.value, s.rate, s.accel};
  }
  return model.flexion(t);
}

void UpdateController(const Model& model, Workspace& ws) {
  const ControllerGains& g = model.controller;
  Workspace::Controller& c = ws.controller;
  const bool first = !c.started;
  const FlexionProfile::Sample desired = DesiredFlexion(model, ws.time_s);
  const double e_p = ws.flexion_deg - desired.flexion_deg;
  const double e_v = ws.u[kKneeFlexion] * kDegPerRad - desired.rate_deg_per_s;
  c.e_d = c.started ? (e_p - c.e_p) / g.period_s : 0.0;
  c.e_i += e_p * g.period_s;
  if (g.acceleration_from_rates) {
    // The period's mean acceleration error: its increments telescope (header).
    c.e_acc = c.started ? (e_v - c.e_v) / g.period_s : 0.0;
  } else {
    // qacc * 180 / pi rather than * kDegPerRad: the same rounding as the results on record.
    c.e_acc = ws.qacc[kKneeFlexion] * 180.0 / std::numbers::pi - desired.accel_deg_per_s2;
  }
  c.e_p = e_p;
  c.e_v = e_v;
  c.started = true;
  const double f_add = g.kp_N_per_deg * c.e_p + g.ki_N_per_deg_s * c.e_i +
                       g.kd_N_s_per_deg * c.e_d + g.kacc_N_s2_per_deg * c.e_acc;
  if (!g.feedforward) {
    ws.quadriceps_force_N = std::max(0.0, ws.quadriceps_force_N + f_add);
    return;
  }
  // Feed-forward: the inverse solution's F_Q for the ground-up knee load of this state (held
  // when the geometry gives no moment arm), clamped at zero and low-passed (first order, time
  // constant feedforward_time_constant_s); the PID's part starts where the settled force leaves
  // it (bumpless) and never winds below what zeroes the total.
  const SagittalInverseResult inverse =
      SolveSagittalInverse(SagittalInputFromState(model, ws, ws.knee_load_ground_up));
  const double raw =
      inverse.valid ? std::max(0.0, inverse.quadriceps_force_N) : (first ? 0.0 : c.feedforward_N);
  const double blend = g.period_s / (g.feedforward_time_constant_s + g.period_s);
  const double ff = first ? raw : c.feedforward_N + blend * (raw - c.feedforward_N);
  if (first) c.pid_N = ws.quadriceps_force_N - ff;
  c.feedforward_N = ff;
  c.pid_N = std::max(c.pid_N + f_add, -ff);
  ws.quadriceps_force_N = ff + c.pid_N;
}

}  // namespace genu
