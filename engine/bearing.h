// The laws of the mobile bearing and the hinge pin about the tray's SI axis (MODEL.md §3, §6),
// used by the bearing stage (engine/bearing.cc). Angles in rad, torques in N m, about the
// tray's +Y axis, on the turning body (insert or pin) from the tray; the tray (part of the
// tibia) receives minus the same.
//
// Rotational stop, a one-sided linear spring and damper beyond +-theta_stop:
//   tau_stop = 0                                                     |theta| <= theta_stop
//   tau_stop = -k_stop (|theta| - theta_stop) sign(theta) - c_stop omega   |theta| > theta_stop
// (k_stop N m/rad, c_stop N m s/rad; theta_stop = inf, the default, is no stop). Under a
// constant torque tau beyond the stop the insert comes to rest at theta_stop + tau / k_stop.
//
// Friction between tray and insert, a Coulomb torque regularised by tanh:
//   tau_friction = -mu N r_eff tanh(omega / omega_0)
// with mu the tray-insert friction coefficient (polished CoCr or titanium on UHMWPE: 0.02-0.1),
// r_eff the effective radius of the bearing's contact (m; 2/3 R for a uniformly loaded disc of
// radius R), omega the insert's rate relative to the tray (rad/s) and omega_0 the rate below
// which the friction is viscous (rad/s). N is the insert's compressive load on the tray along
// the tray's SI axis, N = max(0, -F . n_SI), F the sum of the loads on the insert from the force
// elements that run before the bearing (articular contact and the ML spring: the femur's push
// on the insert). The insert's own weight and inertia (0.05 % of body mass) are left out of N:
// with them N would depend on the accelerations the friction helps to decide, a circular
// coupling. The pin has a stop and no friction.
#pragma once

#include <cmath>

#include "engine/model.h"

namespace genu {

inline double StopTorque(const RotationalStop& stop, double theta_rad, double omega_rad_per_s) {
  const double excess = std::abs(theta_rad) - stop.angle_rad;
  if (!(excess > 0.0)) return 0.0;
  const double sign = theta_rad > 0.0 ? 1.0 : -1.0;
  return -stop.stiffness_N_m_per_rad * excess * sign - stop.damping_N_m_s_per_rad * omega_rad_per_s;
}

inline double FrictionTorque(const MobileBearing& bearing, double normal_force_N,
                             double omega_rad_per_s) {
  return -bearing.friction_coefficient * normal_force_N * bearing.friction_radius_m *
         std::tanh(omega_rad_per_s / bearing.friction_rate_rad_per_s);
}

}  // namespace genu
