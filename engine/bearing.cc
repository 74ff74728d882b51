// (kinematics, the wrenches of the elements before it) => bearing torques, wrench[kBearingForce]
//
// The mobile bearing's stop and friction (insert on tray) and the hinge pin's stop (pin on
// tray), as couples about the tray's SI axis: +tau n on the turning body, -tau n on the tibia,
// which carries the tray. The laws are in engine/bearing.h. Nothing acts on a held coordinate.
#include "engine/bearing.h"

#include <algorithm>

#include "engine/force_elements.h"
#include "engine/kinematics.h"
#include "engine/workspace.h"

namespace genu {

void ComputeBearing(const Model& model, Workspace& ws) {
  BodyWrenches& w = ws.wrench[kBearingForce];
  w.Clear();
  ws.bearing_stop_torque_N_m = ws.bearing_friction_torque_N_m = 0.0;
  ws.bearing_normal_force_N = ws.pin_stop_torque_N_m = 0.0;
  const bool bearing = model.active[kBearingRotation], pin = model.active[kPinRotation];
  if (!bearing && !pin) return;
  const Eigen::Vector3d n = TrayRotation(model, ws).col(1);  // the tray's SI axis, ground
  if (bearing) {
    // The femur's push on the insert, from the elements before this one.
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (int s = 0; s < kBearingForce; ++s) f += ws.wrench[s].force_N[kInsert];
    const double omega = ws.u[kBearingRotation];
    ws.bearing_normal_force_N = std::max(0.0, -f.dot(n));
    ws.bearing_stop_torque_N_m = StopTorque(model.bearing.stop, ws.q[kBearingRotation], omega);
    ws.bearing_friction_torque_N_m =
        FrictionTorque(model.bearing, ws.bearing_normal_force_N, omega);
    const double tau = ws.bearing_stop_torque_N_m + ws.bearing_friction_torque_N_m;
    w.moment_N_m[kInsert] += tau * n;
    w.moment_N_m[kTibia] -= tau * n;
  }
  if (pin) {
    ws.pin_stop_torque_N_m = StopTorque(model.pin.stop, ws.q[kPinRotation], ws.u[kPinRotation]);
    w.moment_N_m[kPin] += ws.pin_stop_torque_N_m * n;
    w.moment_N_m[kTibia] -= ws.pin_stop_torque_N_m * n;
  }
}

}  // namespace genu
