// (q, u, t, quadriceps_force) => every stage up to qacc, in the order of engine/forward.h.
#include "engine/forward.h"

namespace genu {

void Forward(const Model& model, Workspace& ws) {
  ComputeKinematics(model, ws);
  ComputeForceElements(model, ws);
  ComputeDynamics(model, ws);
}

}  // namespace genu
