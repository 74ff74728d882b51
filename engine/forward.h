// The forward dynamics of one state, as stages run in a fixed order (MuJoCo's
// engine_forward.c; Simbody's Position -> Velocity -> Dynamics -> Acceleration).
// Each stage is a free function over (const Model&, Workspace&), in its own file.
#pragma once

#include "engine/model.h"
#include "engine/workspace.h"

namespace genu {

// engine/kinematics.cc: (q, u, t) => body poses, velocities, Jacobians, bias accelerations.
void ComputeKinematics(const Model& model, Workspace& ws);
// engine/ligaments.cc: (body kinematics) => bundle_length, bundle_force, wrench_ligament.
void ComputeLigaments(const Model& model, Workspace& ws);
// engine/muscles.cc: (body kinematics, quadriceps_force) => fibre_force, wrench_muscle.
void ComputeMuscles(const Model& model, Workspace& ws);
// engine/articular_contact.cc: (body kinematics) => contact results, wrench_contact.
void ComputeContacts(const Model& model, Workspace& ws);
// engine/dynamics.cc: (kinematics, wrenches) => qfrc_*, mass_matrix, qacc.
void ComputeDynamics(const Model& model, Workspace& ws);
// engine/dynamics.cc: (kinematics, wrenches, qacc) => hip, ground and tray reactions.
void ComputeReactions(const Model& model, Workspace& ws);
// engine/dynamics.cc: the posture moments' share that holds the weights (and the hip spring),
// without the muscles' pull, as a generalised force (for output: with qfrc_gravity, the load of
// the body's weight on each coordinate). Needs the kinematics and hip_spring_force_N.
VectorQ PostureWeightsForce(const Model& model, const Workspace& ws);

// All stages up to qacc for the state in ws (q, u, time_s, quadriceps_force_N).
void Forward(const Model& model, Workspace& ws);

}  // namespace genu
