// (kinematics, force elements' wrenches) => qfrc[source], mass_matrix, qacc ; then the reactions.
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
// The sources are the force elements (engine/force_elements.h). The prescribed bodies (foot,
// tibia, pelvis) enter through their dependence on q. The pelvis and upper body's mass and
// inertia carry the torso weight-shift factor of the activity (MODEL.md §5.5,
// Model::torso_mass).
#pragma once

#include "engine/model.h"
#include "engine/workspace.h"

namespace genu {

// (kinematics, wrenches) => qfrc_gravity, qfrc_bias, qfrc[source], qfrc_quadriceps_unit,
// qfrc_applied, mass_matrix, qacc.
void ComputeDynamics(const Model& model, Workspace& ws);
// (kinematics, wrenches, qacc) => hip, ground and tray reactions.
void ComputeReactions(const Model& model, Workspace& ws);

// Mass of body b at time t as the top-down model assumes it: the pelvis's carries the torso
// weight-shift factor.
double TopDownMassFactor(const Model& model, int b, double t);
// Mass of body b in the equations of motion: loaded from the ground up, the upper body is not
// a weight on the hip but part of the upper chain whose balance the hip closure closes.
double MassFactor(const Model& model, int b, double t);

}  // namespace genu
