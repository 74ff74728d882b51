#include "engine/ground_reaction.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "engine/kinematics.h"
#include "engine/model.h"
#include "engine/workspace.h"

namespace genu {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// The wrench on the shank (force, moment about the knee; ground axes) and the external load
// on the tibia's axes that it gives (signs in the header).
void SetExternal(const Eigen::Matrix3d& R_WT, const Eigen::Vector3d& force,
                 const Eigen::Vector3d& moment, KneeLoad& out) {
  out.force_N = force;
  out.moment_N_m = moment;
  const Eigen::Vector3d M_ext_T = -(R_WT.transpose() * moment);
  out.external_force_T_N = -(R_WT.transpose() * force);
  out.external_flexion_moment_N_m = -M_ext_T.z();
  out.external_adduction_moment_N_m = M_ext_T.x();
  out.external_rotation_moment_N_m = M_ext_T.y();
}

}  // namespace

GroundReaction::Sample GroundReaction::At(double trial_t) const {
  Sample s;
  if (empty()) return s;
  for (int i = 0; i < 3; ++i) {
    s.force_N[i] = force_N[i](trial_t);
    s.moment_N_m[i] = moment_N_m[i](trial_t);
  }
  s.contact = s.force_N.y() >= contact_threshold_N;
  if (!s.contact) {
    s.cop_W.setConstant(kNan);
    return s;
  }
  // The point c on the support plane (W's Y = h) with M = c x F + T e_y:
  //   M_z = c_x F_y - c_y F_x  =>  c_x = (M_z + h F_x) / F_y,
  //   M_x = c_y F_z - c_z F_y  =>  c_z = (h F_z - M_x) / F_y,
  //   T   = M_y - (c_z F_x - c_x F_z).
  const Eigen::Vector3d& F = s.force_N;
  const Eigen::Vector3d& M = s.moment_N_m;
  const double h = support_height_m;
  s.cop_W = Eigen::Vector3d((M.z() + h * F.x()) / F.y(), h, (h * F.z() - M.x()) / F.y());
  s.free_moment_N_m = M.y() - (s.cop_W.z() * F.x() - s.cop_W.x() * F.z());
  return s;
}

std::string DescribeGroundReaction(const GroundReaction& g) {
  const LabRegistration& r = g.registration;
  std::ostringstream out;
  out.precision(4);
  out << "  plates loading the operated foot:";
  for (const std::string& p : g.plates) out << " " << p;
  // W's X (the foot's axis) in the laboratory: the first row of R_WL.
  const double yaw = std::atan2(r.R_WL(0, 1), r.R_WL(0, 0)) * 180.0 / 3.14159265358979323846;
  out << "\n  registration " << r.method << " over " << r.frames
      << " contact frames: the foot's axis at " << yaw
      << " deg from the laboratory's +X (about +Z), laboratory origin at (" << 1e3 * r.p_WoLo_W.x()
      << ", " << 1e3 * r.p_WoLo_W.y() << ", " << 1e3 * r.p_WoLo_W.z()
      << ") mm in ground; residual RMS " << 1e3 * r.residual_rms_m << " mm, max "
      << 1e3 * r.residual_max_m << " mm\n";
  return out.str();
}

KneeLoad KneeLoadFromGround(const Model& model, const Workspace& ws,
                            const GroundReaction::Sample& g) {
  KneeLoad out;
  const BodyKinematics& tibia = ws.body[kTibia];
  out.p_knee_W = tibia.p_WoBo_W;
  Eigen::Vector3d force = -g.force_N;
  // Moment of the ground's wrench about the knee: M_O + (O - knee) x F.
  Eigen::Vector3d moment = -(g.moment_N_m - out.p_knee_W.cross(g.force_N));
  for (int b : {kFoot, kToes, kTibia, kInsert, kPin}) {
    const BodyKinematics& k = ws.body[b];
    const double m = model.bodies[b].mass_kg;
    Eigen::Vector3d a = k.a_bias_Bcm_W, alpha = k.alpha_bias_W;
    if (model.driver == ActivityDriver::kFlexion) {  // time-driven: J = 0 below the knee
      a += ApplyJacobian(k.J_cm, ws.qacc);
      alpha += ApplyJacobian(k.J_w, ws.qacc);
    }
    const Eigen::Vector3d dp = m * (a - model.gravity_W);
    force += dp;
    moment += k.inertia_Bcm_W * alpha + k.w_WB_W.cross(k.inertia_Bcm_W * k.w_WB_W) +
              (k.p_WoBcm_W - out.p_knee_W).cross(dp);
  }
  SetExternal(tibia.R_WB, force, moment, out);
  return out;
}

KneeLoad KneeLoadFromForces(const Workspace& ws) {
  KneeLoad out;
  const BodyKinematics& tibia = ws.body[kTibia];
  out.p_knee_W = tibia.p_WoBo_W;
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  for (int b : {kFoot, kToes, kTibia, kInsert, kPin}) {
    // The sources that cross the knee; the others do not act on the shank (the hip spring, the
    // hip closure) or act within it (the ankle's posture couple, between foot and tibia; the
    // bearing's, between tray and insert or pin).
    for (const ForceSource s : {kLigamentForce, kMuscleForce, kContactForce, kMlSpringForce}) {
      const BodyWrenches& w = ws.wrench[s];
      force += w.force_N[b];
      moment += w.moment_N_m[b] + (ws.body[b].p_WoBo_W - out.p_knee_W).cross(w.force_N[b]);
    }
  }
  SetExternal(tibia.R_WB, force, moment, out);
  return out;
}

}  // namespace genu
