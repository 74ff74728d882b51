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
//
// Posture moments (Model::posture, docs/posture_moments.md): the hip's muscles hold the pelvis
// and the ankle's hold the tibia statically, as couples between the bodies on each side of the
// joint that cancel the static moment about the joint centre of every load on the held side:
//
//   M_hip   = -[ S (r_cm x f m_pelvis g) + M_muscle,pelvis ]                 about the hip
//   M_ankle = -sum_{B above the ankle} [ r_cm,B x m_B g + r_Bo x F_muscle,B + M_muscle,B ]
//             - r_hip x F_hip_spring                                          about the ankle
//
// (r from the joint centre; forces between two bodies of the held side cancel, so ligaments
// and contacts drop out). S keeps the sagittal and axial parts of the upper body's weight moment
// and (f - 1)/f of its frontal part, f the torso-mass factor: in double-leg support (f = 1) the
// other leg's hip force holds the half upper body's frontal moment, in single-leg support (f = 2)
// the abductors hold all of it (Model::torso_mass). The couples are linear in the muscle forces, so
// the quadriceps' share joins qfrc_quadriceps_unit. Their source is qfrc_posture; what is left for
// the prescription to hold (pelvis_holding_moment) is then the upper body's inertia alone.
#include "engine/forward.h"

#include <algorithm>
#include <numbers>

#include "engine/controller.h"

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

// Mass of body b at time t as the top-down model assumes it: the pelvis's carries the torso
// weight-shift factor.
double TopDownMassFactor(const Model& model, int b, double t) {
  return b == kPelvis ? model.torso_mass.Factor(t) : 1.0;
}

// Mass of body b in the equations of motion: loaded from the ground up, the upper body is not
// a weight on the hip but part of the upper chain whose balance the hip closure closes.
double MassFactor(const Model& model, int b, double t) {
  if (b == kPelvis && model.load == ActivityLoad::kGroundReaction) return 0.0;
  return TopDownMassFactor(model, b, t);
}

// The hip closure of the ground-up loading (docs/ground_up_loads.md): the wrench on the femur
// at the hip centre that makes the thigh (femur and patella, with the massless pelvis whose
// muscle loads the hip posture moment passes on) carry at the knee what bottom-up Newton-Euler
// gives, W_knee (the thigh side's wrench on the shank side):
//   F_H = sum_{femur, patella} m (a_cm - g) + F_knee
//   M_H = sum [ I alpha + w x I w + (r_cm - r_hip) x m (a_cm - g) ] + M_knee
//         + (r_knee - r_hip) x F_knee                                   (about the hip centre)
// The thigh's accelerations are those of the tracked motion: its bias accelerations plus the
// flexion column times the desired flexion acceleration, so the closure does not depend on
// qacc and the mass matrix is untouched. The model's knee then carries W_knee plus the
// difference between its thigh's actual and tracked momentum rates.
void ComputeHipClosure(const Model& model, Workspace& ws) {
  ws.ground_reaction = model.ground_reaction.At(model.timed.trial_start_s + ws.time_s);
  ws.knee_load_ground_up = KneeLoadFromGround(model, ws, ws.ground_reaction);
  const KneeLoad& knee = ws.knee_load_ground_up;
  const double accel =
      DesiredFlexion(model, ws.time_s).accel_deg_per_s2 * (std::numbers::pi / 180.0);
  const Eigen::Vector3d& p_hip = ws.body[kPelvis].p_NoBo_N;
  Eigen::Vector3d F = knee.force_N;
  Eigen::Vector3d M = knee.moment_N_m + (knee.p_knee_N - p_hip).cross(knee.force_N);
  for (int b : {kFemur, kPatella}) {
    const BodyKinematics& k = ws.body[b];
    const double m = model.bodies[b].mass_kg;
    const Eigen::Vector3d a = k.J_cm.col(kKneeFlexion) * accel + k.a_bias_Bcm_N;
    const Eigen::Vector3d alpha = k.J_w.col(kKneeFlexion) * accel + k.alpha_bias_N;
    const Eigen::Vector3d dp = m * (a - model.gravity_N);
    F += dp;
    M += k.inertia_Bcm_N * alpha + k.w_NB_N.cross(k.inertia_Bcm_N * k.w_NB_N) +
         (k.p_NoBcm_N - p_hip).cross(dp);
  }
  ws.hip_closure_force_N = F;
  ws.hip_closure_moment_N_m = M;
  // On the femur: F at the hip centre, i.e. F and M + (r_hip - r_femur origin) x F about the
  // femur's origin.
  BodyWrenches w;
  w.Clear();
  w.force_N[kFemur] = F;
  w.moment_N[kFemur] = M + (p_hip - ws.body[kFemur].p_NoBo_N).cross(F);
  ws.qfrc_hip_closure = Project(ws.body, w);
}

// The contralateral hip spring's force on the pelvis at its origin (the hip centre), N.
Eigen::Vector3d HipSpringForce(const Model& model, const BodyKinematics& pelvis) {
  const HipSpring& h = model.hip_spring;
  const double z = pelvis.p_NoBo_N.z() - h.z0_m, zdot = pelvis.v_NBo_N.z();
  return Eigen::Vector3d(0.0, 0.0, -(h.stiffness_N_per_m * z + h.damping_N_s_per_m * zdot));
}

// The static posture moments of the header for muscle force system `muscle`; gravity and the
// hip spring enter with weight `loads` (1 for the whole, 0 for a muscle group's share alone).
void PostureMomentsOf(const Model& model, const Workspace& ws, const BodyWrenches& muscle,
                      double loads, Eigen::Vector3d& hip_N_m, Eigen::Vector3d& ankle_N_m) {
  hip_N_m.setZero();
  ankle_N_m.setZero();
  const Eigen::Vector3d& p_hip = ws.body[kPelvis].p_NoBo_N;  // the pelvis origin is the hip
  const Eigen::Vector3d& p_ankle = ws.body[kFoot].p_NoBo_N;  // the foot origin is the ankle
  if (model.posture.hip) {
    const BodyKinematics& k = ws.body[kPelvis];
    const double f = TopDownMassFactor(model, kPelvis, ws.time_s);
    const double m = MassFactor(model, kPelvis, ws.time_s) * model.bodies[kPelvis].mass_kg;
    Eigen::Vector3d gravity = (k.p_NoBcm_N - p_hip).cross(loads * m * model.gravity_N);
    // Frontal plane (about ground X): in double-leg support the other hip's force balances the
    // upper body's share, in single-leg support (factor 2) the abductors carry all of it.
    gravity.x() *= (f - 1.0) / f;
    hip_N_m =
        -(gravity + muscle.moment_N[kPelvis] + (k.p_NoBo_N - p_hip).cross(muscle.force_N[kPelvis]));
  }
  if (model.posture.ankle) {
    for (int b : {kTibia, kInsert, kFemur, kPatella, kPelvis}) {
      const BodyKinematics& k = ws.body[b];
      const double m = MassFactor(model, b, ws.time_s) * model.bodies[b].mass_kg;
      ankle_N_m -= (k.p_NoBcm_N - p_ankle).cross(loads * m * model.gravity_N) + muscle.moment_N[b] +
                   (k.p_NoBo_N - p_ankle).cross(muscle.force_N[b]);
    }
    ankle_N_m -= (p_hip - p_ankle).cross(loads * ws.hip_spring_force_N);
  }
}

// Adds the posture couples to a force system: +hip on the pelvis, -hip on the femur, +ankle on
// the tibia, -ankle on the foot.
void AddPostureCouples(const Eigen::Vector3d& hip_N_m, const Eigen::Vector3d& ankle_N_m,
                       BodyWrenches& w) {
  w.moment_N[kPelvis] += hip_N_m;
  w.moment_N[kFemur] -= hip_N_m;
  w.moment_N[kTibia] += ankle_N_m;
  w.moment_N[kFoot] -= ankle_N_m;
}

// Generalised force of the posture couples alone.
VectorQ ProjectPosture(const Workspace& ws, const Eigen::Vector3d& hip_N_m,
                       const Eigen::Vector3d& ankle_N_m) {
  BodyWrenches w;
  w.Clear();
  AddPostureCouples(hip_N_m, ankle_N_m, w);
  return Project(ws.body, w);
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
  {
    BodyWrenches w;
    w.Clear();
    w.force_N[kPelvis] = ws.hip_spring_force_N;
    ws.qfrc_hip_spring = Project(ws.body, w);
  }
  PostureMomentsOf(model, ws, ws.wrench_muscle, 1.0, ws.hip_moment_N_m, ws.ankle_moment_N_m);
  ws.qfrc_posture = ProjectPosture(ws, ws.hip_moment_N_m, ws.ankle_moment_N_m);
  if (model.posture.hip || model.posture.ankle) {
    // The quadriceps' share of the couples joins its unit force system, projected once.
    Eigen::Vector3d hip_unit, ankle_unit;
    PostureMomentsOf(model, ws, ws.wrench_quadriceps_unit, 0.0, hip_unit, ankle_unit);
    BodyWrenches unit = ws.wrench_quadriceps_unit;
    AddPostureCouples(hip_unit, ankle_unit, unit);
    ws.qfrc_quadriceps_unit = Project(ws.body, unit);
  }
  ws.qfrc_hip_closure.setZero();
  if (model.load == ActivityLoad::kGroundReaction) ComputeHipClosure(model, ws);
  // The one place where the sources are summed.
  ws.qfrc_applied = ws.qfrc_gravity + ws.qfrc_ligament + ws.qfrc_muscle + ws.qfrc_contact +
                    ws.qfrc_hip_spring + ws.qfrc_posture + ws.qfrc_hip_closure;
  ws.mass_factor.compute(ws.mass_matrix);
  ws.qacc = ws.mass_factor.solve(ws.qfrc_applied - ws.qfrc_bias);
}

VectorQ PostureWeightsForce(const Model& model, const Workspace& ws) {
  static const BodyWrenches kNoMuscles = [] {
    BodyWrenches w;
    w.Clear();
    return w;
  }();
  Eigen::Vector3d hip_N_m, ankle_N_m;
  PostureMomentsOf(model, ws, kNoMuscles, 1.0, hip_N_m, ankle_N_m);
  return ProjectPosture(ws, hip_N_m, ankle_N_m);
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
           ws.wrench_contact.moment_N[b] +
           (b == kPelvis ? ws.hip_moment_N_m : Eigen::Vector3d::Zero());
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
  // Pelvis: the hip force, and the moment that keeps its prescribed orientation beyond the hip's
  // posture moment.
  missing_load(kPelvis, ws.hip_force_on_pelvis_N, ws.pelvis_holding_moment_N);
  // Insert: what the tray exerts on it.
  missing_load(kInsert, ws.tray_force_on_insert_N, ws.tray_moment_on_insert_N);

  // Ground: the whole system's momentum balance (internal forces cancel; the hip spring is
  // external), top-down: with the upper body's assumed weight even when the ground reaction
  // loads the model, as a check of the assumed masses and posture against the measured one.
  ws.ground_force_N = -ws.hip_spring_force_N;
  for (int b = 0; b < kNumBodies; ++b) {
    const double m = TopDownMassFactor(model, b, ws.time_s) * model.bodies[b].mass_kg;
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
