// The forward dynamics of one state, as stages run in a fixed order (MuJoCo's
// engine_forward.c; Simbody's Position -> Velocity -> Dynamics -> Acceleration):
//   kinematics (engine/kinematics.h) -> the force elements, in their list's order
//   (engine/force_elements.h) -> dynamics (engine/dynamics.h).
// Each stage is a free function over (const Model&, Workspace&) with its contract in its header.
#pragma once

#include "engine/dynamics.h"
#include "engine/force_elements.h"
#include "engine/model.h"
#include "engine/posture.h"
#include "engine/workspace.h"

namespace genu {

// engine/kinematics.cc: (q, u, t) => body poses, velocities, Jacobians, bias accelerations.
void ComputeKinematics(const Model& model, Workspace& ws);

// All stages up to qacc for the state in ws (q, u, time_s, quadriceps_force_N).
void Forward(const Model& model, Workspace& ws);

}  // namespace genu
