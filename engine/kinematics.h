// (q, u, t) => body poses, velocities, Jacobians and bias accelerations
//
// The chain of MODEL.md §3: ground -> foot (rotates about the foot-ground point by the
// prescribed foot angles) -> tibia (leans about the ankle centre) -> tray (fixed at the
// surgical placement, part of the tibia) -> insert and hinge pin (each turned about the tray's
// SI axis by its coordinate, kBearingRotation and kPinRotation, or held); tibia -> femur (6
// free coordinates, Grood-Suntay: the clinical angles are tibiofemoral, not relative to a
// turning insert) -> patella (6 free coordinates); pelvis at the femur's hip centre with its
// orientation prescribed in ground.
// The prescribed angles are functions of knee flexion (flexion-driven activities, so the
// prescribed bodies depend on q) or of time (time-driven activities: splines of a measured
// trial, the foot pivoting about the heel and then the forefoot, Model::timed). Derivatives
// are exact (engine/jet.h): the time splines are C2, so the bias accelerations are defined.
#pragma once

#include "engine/forward.h"
#include "engine/model.h"
#include "engine/small_matrix.h"
#include "engine/workspace.h"

namespace genu {

// Poses of every body in ground for coordinates q at time t, on any scalar (double or Jet).
template <typename S>
void BodyPoses(const Model& model, const S* q, S t, std::array<Mat3<S>, kNumBodies>& R_WB,
               std::array<Vec3<S>, kNumBodies>& p_WoBo_W);

// The tray's pose in ground (the insert's when the bearing has not turned).
Eigen::Matrix3d TrayRotation(const Model& model, const Workspace& ws);  // R_WTray
Eigen::Vector3d TrayOrigin(const Model& model, const Workspace& ws);    // p_WoTrayo_W, m

// Position and velocity in ground of a point fixed in a body.
Eigen::Vector3d PointPosition(const Workspace& ws, const Attachment& a);
Eigen::Vector3d PointVelocity(const Workspace& ws, const Attachment& a);

}  // namespace genu
