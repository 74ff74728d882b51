// (initial pose) => static equilibrium at the initial flexion (MODEL.md §8)
//
// With knee flexion held at its initial value and all speeds zero, finds the quadriceps force
// and the other active coordinates (femur position and orientation on the tibia, patella on
// the femur; the bearing's and the pin's rotations when they move, Model::active) at which
// every generalised force vanishes: |Q| < 5 N on translations and
// < 0.5 N m on rotations (the tolerances are settings). The reference method of the spec
// steps each coordinate against its residual's sign; genu solves all residuals at once with a
// damped Newton iteration on a finite-difference Jacobian, which converges in a few
// iterations from the zero-height placement. Each step is shortened so that no coordinate
// moves more than 5 deg or 2 mm (settle.cc says why).
//
// At a flexed start the search runs first from a placement with the patella carried along the
// groove (Model::q_initial_on_groove), then, if that does not converge, from the zero-height
// placement, whose patella is still in its extension pose on the femur. From that pose a
// loaded, flexed knee can settle into false equilibria (the patella spun by ~50 deg: stair
// ascent of docs/validation.md). For each start, when the joint search does not converge, a
// second search solves in turn for the eleven positions at a held quadriceps force and for the
// force by secant steps on the flexion residual; when that does not converge either, a third
// runs the spec's reference method (each unknown stepped along its residual's sign, its step
// halved on a flip) and Newton from where it ends. The best state of all is kept: one whose
// patella flexes with the knee and neither spins nor tilts by more than 30 deg first (a state
// outside these bounds is a false equilibrium and counts as not settled), then the smallest
// residual.
#pragma once

#include <string>

#include "engine/model.h"
#include "engine/workspace.h"

namespace genu {

struct SettleResult {
  bool converged = false;
  int iterations = 0;             // Newton iterations, of both searches
  bool in_turn = false;           // the state came from the second search (settle.cc)
  bool by_sign = false;           // ... from the third, the reference method's (settle.cc)
  bool patella_plausible = true;  // flexing with the knee, spin and tilt within 30 deg
  bool on_groove = false;         // ... from the start with the patella on the groove (model.h)
  double max_force_residual_N = 0.0;
  double max_moment_residual_N_m = 0.0;
  std::string message;
};

// Works on ws.q and ws.quadriceps_force_N; leaves ws holding the settled state's stages.
SettleResult Settle(const Model& model, Workspace& ws);

}  // namespace genu
