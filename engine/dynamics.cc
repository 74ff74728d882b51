// (kinematics, wrenches) => qfrc_*, mass_matrix, qacc ; then the reactions.
//
// Kane's equations F_r + F_r* = 0 for every generalised speed r (MODEL.md §4), with partial
// velocities J_cm (of each body's centre of mass), J_o (of its origin) and J_w (of its
// angular velocity) from engine/kinematics.cc:
//
//   M qacc = qfrc_applied - qfrc_bias
//   M            = sum_B m_B J_cm^T J_cm + J_w^T I_B J_w
//   qfrc_bias    = sum_B m_B J_cm^T a_bias_cm + J_w^T (I_B alpha_bias + w x I_B w)
//   qfrc_applied = sum_B J_cm^T m_B g + sum_sources sum_B J_o^T F_B + J_w^T M_Bo
//
// The prescribed bodies (foot, tibia, pelvis) enter through their dependence on q. The pelvis
// and upper body's mass and inertia carry the torso weight-shift factor of the activity
// (MODEL.md §5.5, Model::torso_mass); the contralateral hip spring acts on the pelvis at the hip
// centre (Model::hip_spring) and has its own source, qfrc_hip_spring.
#include "engine/forward.h"

#include <algorithm>

namespace genu {
namespace {

VectorQ Project(const std::array<BodyKinematics, kNumBodies>& kin, const BodyWrenches& w) {
  VectorQ out = VectorQ::Zero();
  for (int b = 0; b < kNumBodies; ++b) {
    out.noalias() += kin[b].J_o.transpose() * w.force_N[b];
    out.noalias() += kin[b].J_w.transpose() * w.moment_N[b];
  }
  return out;
}

// Mass of body b at time t: the pelvis's carries the torso weight-shift factor.
double MassFactor(const Model& model, int b, double t) {
  return b == kPelvis ? model.torso_mass.Factor(t) : 1.0;
}

// The contralateral hip spring's force on the pelvis at its origin (the hip centre), N.
Eigen::Vector3d HipSpringForce(const Model& model, const BodyKinematics& pelvis) {
  const HipSpring& h = model.hip_spring;
  const double z = pelvis.p_NoBo_N.z() - h.z0_m, zdot = pelvis.v_NBo_N.z();
  return Eigen::Vector3d(0.0, 0.0, -(h.stiffness_N_per_m * z + h.damping_N_s_per_m * zdot));
}

}  // namespace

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
    const Eigen::Matrix3d I = f * k.inertia_Bcm_N;
    ws.mass_matrix.noalias() += m * k.J_cm.transpose() * k.J_cm;
    ws.mass_matrix.noalias() += k.J_w.transpose() * I * k.J_w;
    ws.qfrc_bias.noalias() += m * k.J_cm.transpose() * k.a_bias_Bcm_N;
    ws.qfrc_bias.noalias() +=
        k.J_w.transpose() * (I * k.alpha_bias_N + k.w_NB_N.cross(I * k.w_NB_N));
    ws.qfrc_gravity.noalias() += k.J_cm.transpose() * (m * model.gravity_N);
  }
  ws.qfrc_ligament = Project(ws.body, ws.wrench_ligament);
  ws.qfrc_muscle = Project(ws.body, ws.wrench_muscle);
  ws.qfrc_quadriceps_unit = Project(ws.body, ws.wrench_quadriceps_unit);
  ws.qfrc_contact = Project(ws.body, ws.wrench_contact);
  ws.hip_spring_force_N = HipSpringForce(model, ws.body[kPelvis]);
  ws.qfrc_hip_spring.noalias() = ws.body[kPelvis].J_o.transpose() * ws.hip_spring_force_N;
  // The one place where the sources are summed.
  ws.qfrc_applied =
      ws.qfrc_gravity + ws.qfrc_ligament + ws.qfrc_muscle + ws.qfrc_contact + ws.qfrc_hip_spring;
  ws.mass_factor.compute(ws.mass_matrix);
  ws.qacc = ws.mass_factor.solve(ws.qfrc_applied - ws.qfrc_bias);
}

void ComputeReactions(const Model& model, Workspace& ws) {
  // Newton-Euler on single bodies with the accelerations now known.
  auto accel_cm = [&](int b) -> Eigen::Vector3d {
    return ws.body[b].J_cm * ws.qacc + ws.body[b].a_bias_Bcm_N;
  };
  auto applied_force = [&](int b) -> Eigen::Vector3d {
    return ws.wrench_ligament.force_N[b] + ws.wrench_muscle.force_N[b] +
           ws.wrench_contact.force_N[b] +
           (b == kPelvis ? ws.hip_spring_force_N : Eigen::Vector3d::Zero());
  };
  auto applied_moment = [&](int b) -> Eigen::Vector3d {
    return ws.wrench_ligament.moment_N[b] + ws.wrench_muscle.moment_N[b] +
           ws.wrench_contact.moment_N[b];
  };

  // The one unknown load on body b that closes its Newton-Euler equations: force, and moment
  // about the body origin (where the hip joint and the tray act).
  auto missing_load = [&](int b, Eigen::Vector3d& force, Eigen::Vector3d& moment) {
    const BodyKinematics& k = ws.body[b];
    const double f = MassFactor(model, b, ws.time_s);
    const double m = f * model.bodies[b].mass_kg;
    const Eigen::Matrix3d I = f * k.inertia_Bcm_N;
    const Eigen::Vector3d a = accel_cm(b);
    const Eigen::Vector3d alpha = k.J_w * ws.qacc + k.alpha_bias_N;
    const Eigen::Vector3d r_cm = k.p_NoBcm_N - k.p_NoBo_N;
    force = m * a - m * model.gravity_N - applied_force(b);
    const Eigen::Vector3d inertial = I * alpha + k.w_NB_N.cross(I * k.w_NB_N) + r_cm.cross(m * a);
    moment = inertial - r_cm.cross(m * model.gravity_N) - applied_moment(b);
  };
  // Pelvis: the hip force, and the moment that keeps its prescribed orientation.
  missing_load(kPelvis, ws.hip_force_on_pelvis_N, ws.pelvis_holding_moment_N);
  // Insert: what the tray exerts on it.
  missing_load(kInsert, ws.tray_force_on_insert_N, ws.tray_moment_on_insert_N);

  // Ground: the whole system's momentum balance (internal forces cancel; the hip spring is
  // external).
  ws.ground_force_N = -ws.hip_spring_force_N;
  for (int b = 0; b < kNumBodies; ++b) {
    const double m = MassFactor(model, b, ws.time_s) * model.bodies[b].mass_kg;
    ws.ground_force_N += m * accel_cm(b) - m * model.gravity_N;
  }
}

void Forward(const Model& model, Workspace& ws) {
  ComputeKinematics(model, ws);
  ComputeLigaments(model, ws);
  ComputeMuscles(model, ws);
  ComputeContacts(model, ws);
  ComputeDynamics(model, ws);
}

}  // namespace genu
