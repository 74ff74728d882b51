// The force elements: every source of generalised force besides gravity and inertia, as one
// list run in a fixed order (MODEL.md §5).
//
// Each element is a stage over (const Model&, Workspace&) that writes, from the kinematics,
// its force system on the bodies into ws.wrench[its source] (force at and moment about each
// body's origin, ground axes) and whatever it reports of itself (bundle tensions, fibre forces,
// contact patches, ...). It writes nothing else: ComputeDynamics projects every wrench by one
// loop into ws.qfrc[source] and sums them, with gravity, in one place, and the reactions read
// the same wrenches, so no consumer can miss a source.
//
// Adding an element: its file (its law in the header comment and the stage function), its
// data in Model and the builder that reads it, and here one ForceSource entry, one declaration
// and one line of kForceElements.
#pragma once

#include <array>

namespace genu {

struct Model;
struct Workspace;

// The sources, in the order they run and are summed.
enum ForceSource : int {
  kLigamentForce = 0,
  kMuscleForce,
  kContactForce,
  kMlSpringForce,
  kBearingForce,
  kHipSpringForce,
  kPostureForce,
  kHipClosureForce,
  kNumForceSources
};

// engine/ligaments.cc: (body kinematics) => bundle_length, bundle_force, wrench[kLigamentForce].
void ComputeLigaments(const Model& model, Workspace& ws);
// engine/muscles.cc: (body kinematics, quadriceps_force) => fibre_force, wrench[kMuscleForce],
// wrench_quadriceps_unit.
void ComputeMuscles(const Model& model, Workspace& ws);
// engine/articular_contact.cc: (body kinematics) => contact results, wrench[kContactForce].
void ComputeContacts(const Model& model, Workspace& ws);
// engine/ml_spring.cc: (femur and insert kinematics) => ml_spring_force_N,
// wrench[kMlSpringForce] (zero unless the implant has an ML spring).
void ComputeMlSpring(const Model& model, Workspace& ws);
// engine/bearing.cc: (kinematics, the wrenches on the insert before it) => bearing and pin
// torques, wrench[kBearingForce] (zero unless the bearing or the pin turns).
void ComputeBearing(const Model& model, Workspace& ws);
// engine/hip_spring.cc: (pelvis kinematics) => wrench[kHipSpringForce].
void ComputeHipSpring(const Model& model, Workspace& ws);
// engine/posture.cc: (kinematics, wrench[kMuscleForce], wrench[kHipSpringForce]) =>
// hip_moment_N_m, ankle_moment_N_m, wrench[kPostureForce]; the quadriceps' share of the couples
// into wrench_quadriceps_unit.
void ComputePostureMoments(const Model& model, Workspace& ws);
// engine/hip_closure.cc: (kinematics, measured ground reaction) => hip_closure_force_N,
// hip_closure_moment_N_m, wrench[kHipClosureForce] (zero unless loaded from the ground up).
void ComputeHipClosure(const Model& model, Workspace& ws);

struct ForceElement {
  ForceSource source;
  const char* name;  // for messages and docs
  void (*compute)(const Model& model, Workspace& ws);
};

// The elements in the order they run: an element may read the wrenches of those before it
// (the bearing's friction acts under the contact's and the ML spring's load on the insert; the
// posture moments hold the muscles' and the hip spring's loads).
inline constexpr std::array<ForceElement, kNumForceSources> kForceElements = {{
    {kLigamentForce, "ligaments", ComputeLigaments},
    {kMuscleForce, "muscles", ComputeMuscles},
    {kContactForce, "articular contact", ComputeContacts},
    {kMlSpringForce, "ML spring", ComputeMlSpring},
    {kBearingForce, "bearing stop and friction", ComputeBearing},
    {kHipSpringForce, "contralateral hip spring", ComputeHipSpring},
    {kPostureForce, "posture moments", ComputePostureMoments},
    {kHipClosureForce, "hip closure", ComputeHipClosure},
}};

// Each element sits at its source's index, so that the list and the enum cannot disagree.
constexpr bool ElementsInSourceOrder() {
  for (int i = 0; i < kNumForceSources; ++i) {
    if (kForceElements[i].source != i) return false;
  }
  return true;
}
static_assert(ElementsInSourceOrder(), "kForceElements must list the sources in ForceSource order");

// Runs every element (after the kinematics).
inline void ComputeForceElements(const Model& model, Workspace& ws) {
  for (const ForceElement& e : kForceElements) e.compute(model, ws);
}

}  // namespace genu
