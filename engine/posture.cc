// (kinematics, wrench[kMuscleForce], wrench[kHipSpringForce]) => hip_moment_N_m, ankle_moment_N_m,
// wrench[kPostureForce]; the quadriceps' share into wrench_quadriceps_unit. The law is in
// engine/posture.h.
#include "engine/posture.h"

#include "engine/dynamics.h"
#include "engine/force_elements.h"

namespace genu {
namespace {

// The static posture moments of the header for muscle force system `muscle`; gravity and the
// hip spring enter with weight `loads` (1 for the whole, 0 for a muscle group's share alone).
void PostureMomentsOf(const Model& model, const Workspace& ws, const BodyWrenches& muscle,
                      double loads, Eigen::Vector3d& hip_N_m, Eigen::Vector3d& ankle_N_m) {
  hip_N_m.setZero();
  ankle_N_m.setZero();
  const Eigen::Vector3d& p_hip = ws.body[kPelvis].p_WoBo_W;  // the pelvis origin is the hip
  const Eigen::Vector3d& p_ankle = ws.body[kFoot].p_WoBo_W;  // the foot origin is the ankle
  if (model.posture.hip) {
    const BodyKinematics& k = ws.body[kPelvis];
    const double f = TopDownMassFactor(model, kPelvis, ws.time_s);
    const double m = MassFactor(model, kPelvis, ws.time_s) * model.bodies[kPelvis].mass_kg;
    Eigen::Vector3d gravity = (k.p_WoBcm_W - p_hip).cross(loads * m * model.gravity_W);
    // Frontal plane (about ground X): in double-leg support the other hip's force balances the
    // upper body's share, in single-leg support (factor 2) the abductors carry all of it.
    gravity.x() *= (f - 1.0) / f;
    hip_N_m = -(gravity + muscle.moment_N_m[kPelvis] +
                (k.p_WoBo_W - p_hip).cross(muscle.force_N[kPelvis]));
  }
  if (model.posture.ankle) {
    for (int b : {kTibia, kInsert, kFemur, kPatella, kPelvis, kPin}) {
      const BodyKinematics& k = ws.body[b];
      const double m = MassFactor(model, b, ws.time_s) * model.bodies[b].mass_kg;
      ankle_N_m -= (k.p_WoBcm_W - p_ankle).cross(loads * m * model.gravity_W) +
                   muscle.moment_N_m[b] + (k.p_WoBo_W - p_ankle).cross(muscle.force_N[b]);
    }
    ankle_N_m -= (p_hip - p_ankle).cross(loads * ws.wrench[kHipSpringForce].force_N[kPelvis]);
  }
}

// Adds the posture couples to a force system: +hip on the pelvis, -hip on the femur, +ankle on
// the tibia, -ankle on the foot.
void AddPostureCouples(const Eigen::Vector3d& hip_N_m, const Eigen::Vector3d& ankle_N_m,
                       BodyWrenches& w) {
  w.moment_N_m[kPelvis] += hip_N_m;
  w.moment_N_m[kFemur] -= hip_N_m;
  w.moment_N_m[kTibia] += ankle_N_m;
  w.moment_N_m[kFoot] -= ankle_N_m;
}

}  // namespace

void ComputePostureMoments(const Model& model, Workspace& ws) {
  PostureMomentsOf(model, ws, ws.wrench[kMuscleForce], 1.0, ws.hip_moment_N_m, ws.ankle_moment_N_m);
  BodyWrenches& w = ws.wrench[kPostureForce];
  w.Clear();
  AddPostureCouples(ws.hip_moment_N_m, ws.ankle_moment_N_m, w);
  if (model.posture.hip || model.posture.ankle) {
    Eigen::Vector3d hip_unit, ankle_unit;
    PostureMomentsOf(model, ws, ws.wrench_quadriceps_unit, 0.0, hip_unit, ankle_unit);
    AddPostureCouples(hip_unit, ankle_unit, ws.wrench_quadriceps_unit);
  }
}

VectorQ PostureWeightsForce(const Model& model, const Workspace& ws) {
  static const BodyWrenches kNoMuscles = [] {
    BodyWrenches w;
    w.Clear();
    return w;
  }();
  Eigen::Vector3d hip_N_m, ankle_N_m;
  PostureMomentsOf(model, ws, kNoMuscles, 1.0, hip_N_m, ankle_N_m);
  BodyWrenches w;
  w.Clear();
  AddPostureCouples(hip_N_m, ankle_N_m, w);
  return ProjectWrenches(ws.body, w);
}

}  // namespace genu
