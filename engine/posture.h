// The posture moments (Model::posture, docs/posture_moments.md): the hip's muscles hold the
// pelvis and the ankle's hold the tibia statically, as couples between the bodies on each side
// of the joint that cancel the static moment about the joint centre of every load on the held
// side:
//
//   M_hip   = -[ S (r_cm x f m_pelvis g) + M_muscle,pelvis ]                 about the hip
//   M_ankle = -sum_{B above the ankle} [ r_cm,B x m_B g + r_Bo x F_muscle,B + M_muscle,B ]
//             - r_hip x F_hip_spring                                          about the ankle
//
// (r from the joint centre; forces between two bodies of the held side cancel, so ligaments
// and contacts drop out). S keeps the sagittal and axial parts of the upper body's weight moment
// and (f - 1)/f of its frontal part, f the torso-mass factor: in double-leg support (f = 1) the
// other leg's hip force holds the half upper body's frontal moment, in single-leg support (f = 2)
// the abductors hold all of it (Model::torso_mass). The couples act +M_hip on the pelvis, -M_hip
// on the femur, +M_ankle on the tibia and -M_ankle on the foot. They are linear in the muscle
// forces, so the quadriceps' share joins wrench_quadriceps_unit. What is left for the
// prescription to hold (pelvis_holding_moment) is then the upper body's inertia alone.
#pragma once

#include "engine/model.h"
#include "engine/workspace.h"

namespace genu {

// The posture moments' share that holds the weights (and the hip spring), without the muscles'
// pull, as a generalised force (for output: with qfrc_gravity, the load of the body's weight on
// each coordinate). Needs the kinematics and the hip spring's wrench.
VectorQ PostureWeightsForce(const Model& model, const Workspace& ws);

}  // namespace genu
