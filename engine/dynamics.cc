// (kinematics, force elements' wrenches) => qfrc[source], mass_matrix, qacc ; then the
// reactions. The equations are in engine/dynamics.h.
#include "engine/dynamics.h"

#include <algorithm>

#include "engine/force_elements.h"

namespace genu {

double TopDownMassFactor(const Model& model, int b, double t) {
  return b == kPelvis ? model.torso_mass.Factor(t) : 1.0;
}

double MassFactor(const Model& model, int b, double t) {
  if (b == kPelvis && model.load == ActivityLoad::kGroundReaction) return 0.0;
  return TopDownMassFactor(model, b, t);
}

double TorsoMassWindows::Factor(double t) const {
  // Smoothstep 3 s^2 - 2 s^3 over the ramp at each edge of every window.
  double out = 1.0;
  for (const auto& w : windows_s) {
    auto step = [&](double edge) {
      if (ramp_s <= 0.0) return t >= edge ? 1.0 : 0.0;
      const double s = std::clamp((t - edge) / ramp_s + 0.5, 0.0, 1.0);
      return s * s * (3.0 - 2.0 * s);
    };
    out += (factor - 1.0) * (step(w[0]) - step(w[1]));
  }
  return out;
}

void ComputeDynamics(const Model& model, Workspace& ws) {
  ws.mass_matrix.setZero();
  ws.qfrc_bias.setZero();
  ws.qfrc_gravity.setZero();
  for (int b = 0; b < kNumBodies; ++b) {
    const BodyKinematics& k = ws.body[b];
    const double f = MassFactor(model, b, ws.time_s);
    const double m = f * model.bodies[b].mass_kg;
    const Eigen::Matrix3d I = f * k.inertia_Bcm_W;
    ws.mass_matrix.noalias() += m * k.J_cm.transpose() * k.J_cm;
    ws.mass_matrix.noalias() += k.J_w.transpose() * I * k.J_w;
    ws.qfrc_bias.noalias() += m * k.J_cm.transpose() * k.a_bias_Bcm_W;
    ws.qfrc_bias.noalias() +=
        k.J_w.transpose() * (I * k.alpha_bias_W + k.w_WB_W.cross(I * k.w_WB_W));
    ws.qfrc_gravity.noalias() += k.J_cm.transpose() * (m * model.gravity_W);
  }
  // Held coordinates (Model::active): identity rows and columns of M and no generalised
  // force, so that their qacc is 0 and the active block is solved alone.
  auto hold = [&](VectorQ& v) {
    for (int i = 0; i < kNq; ++i) {
      if (!model.active[i]) v[i] = 0.0;
    }
  };
  for (int i = 0; i < kNq; ++i) {
    if (model.active[i]) continue;
    ws.mass_matrix.row(i).setZero();
    ws.mass_matrix.col(i).setZero();
    ws.mass_matrix(i, i) = 1.0;
  }
  hold(ws.qfrc_bias);
  hold(ws.qfrc_gravity);
  // The one place where the sources are projected and summed.
  ws.qfrc_applied = ws.qfrc_gravity;
  for (int s = 0; s < kNumForceSources; ++s) {
    ws.qfrc[s] = ProjectWrenches(ws.body, ws.wrench[s]);
    hold(ws.qfrc[s]);
    ws.qfrc_applied += ws.qfrc[s];
  }
  ws.qfrc_quadriceps_unit = ProjectWrenches(ws.body, ws.wrench_quadriceps_unit);
  hold(ws.qfrc_quadriceps_unit);
  ws.mass_factor.compute(model.active, ws.mass_matrix);
  ws.qacc = ws.mass_factor.solve(ws.qfrc_applied - ws.qfrc_bias);
}

void ComputeReactions(const Model& model, Workspace& ws) {
  // Newton-Euler on single bodies with the accelerations now known.
  auto accel_cm = [&](int b) -> Eigen::Vector3d {
    return ApplyJacobian(ws.body[b].J_cm, ws.qacc) + ws.body[b].a_bias_Bcm_W;
  };
  // Every force element's load on body b, but those of the tray's own: the bearing's stop and
  // friction on the insert are part of what the tray exerts on it.
  auto from_elements = [&](int b, int s) { return !(b == kInsert && s == kBearingForce); };
  auto applied_force = [&](int b) -> Eigen::Vector3d {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (int s = 0; s < kNumForceSources; ++s) {
      if (from_elements(b, s)) f += ws.wrench[s].force_N[b];
    }
    return f;
  };
  auto applied_moment = [&](int b) -> Eigen::Vector3d {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (int s = 0; s < kNumForceSources; ++s) {
      if (from_elements(b, s)) m += ws.wrench[s].moment_N_m[b];
    }
    return m;
  };

  // The one unknown load on body b that closes its Newton-Euler equations: force, and moment
  // about the body origin (where the hip joint and the tray act).
  auto missing_load = [&](int b, Eigen::Vector3d& force, Eigen::Vector3d& moment) {
    const BodyKinematics& k = ws.body[b];
    const double f = MassFactor(model, b, ws.time_s);
    const double m = f * model.bodies[b].mass_kg;
    const Eigen::Matrix3d I = f * k.inertia_Bcm_W;
    const Eigen::Vector3d a = accel_cm(b);
    const Eigen::Vector3d alpha = ApplyJacobian(k.J_w, ws.qacc) + k.alpha_bias_W;
    const Eigen::Vector3d r_cm = k.p_WoBcm_W - k.p_WoBo_W;
    force = m * a - m * model.gravity_W - applied_force(b);
    const Eigen::Vector3d inertial = I * alpha + k.w_WB_W.cross(I * k.w_WB_W) + r_cm.cross(m * a);
    moment = inertial - r_cm.cross(m * model.gravity_W) - applied_moment(b);
  };
  // Pelvis: the hip force, and the moment that keeps its prescribed orientation beyond the hip's
  // posture moment.
  missing_load(kPelvis, ws.hip_force_on_pelvis_N, ws.pelvis_holding_moment_N_m);
  // Insert: what the tray exerts on it (with a mobile bearing: the axis's constraint, which has
  // no moment about the axis, plus the bearing's stop and friction).
  missing_load(kInsert, ws.tray_force_on_insert_N, ws.tray_moment_on_insert_N_m);

  // Ground: the whole system's momentum balance (internal forces cancel; the hip spring is
  // external), top-down: with the upper body's assumed weight even when the ground reaction
  // loads the model, as a check of the assumed masses and posture against the measured one.
  ws.ground_force_N = -ws.wrench[kHipSpringForce].force_N[kPelvis];
  for (int b = 0; b < kNumBodies; ++b) {
    const double m = TopDownMassFactor(model, b, ws.time_s) * model.bodies[b].mass_kg;
    ws.ground_force_N += m * accel_cm(b) - m * model.gravity_W;
  }
}

}  // namespace genu
