// (body kinematics, quadriceps_force) => fibre_length, fibre_force, fibre_wrap_angle,
//                                         wrench_muscle
//
// Each fibre carries a fixed share of its group's force (MODEL.md §5.2):
//   quadriceps    F_Q from the controller (engine/controller.cc)
//   hamstrings    F_H = sum_i HFC_i flexion^i (flexion in degrees)
//   gastrocnemius F_G = sum_i GFC_i flexion^i
// or, in a time-driven activity that tabulates them, F_H(t) and F_G(t) of the trial's clock
// (Model::timed, docs/activities.md).
// along the straight line from its insertion towards its origin, or, for a fibre with a wrap
// cylinder, along its geodesic over the cylinder (engine/wrapping.h, MODEL.md §5.3): then the
// insertion and the origin are pulled towards their tangent points and the cylinder's body
// receives minus the two segment forces at the tangent points.
// Group forces are clamped at zero: muscles only pull.
#include <algorithm>

#include "engine/forward.h"
#include "engine/kinematics.h"
#include "engine/wrapping.h"

namespace genu {

void ComputeMuscles(const Model& model, Workspace& ws) {
  ws.wrench_muscle.Clear();
  ws.wrench_quadriceps_unit.Clear();
  ws.hamstrings_force_N = std::max(0.0, model.hamstrings_force_N(ws.flexion_deg));
  ws.gastrocnemius_force_N = std::max(0.0, model.gastrocnemius_force_N(ws.flexion_deg));
  if (model.driver == ActivityDriver::kTime) {
    const double t = model.timed.trial_start_s + ws.time_s;
    const TimedMotion& timed = model.timed;
    if (!timed.hamstrings_force_N.empty()) {
      ws.hamstrings_force_N = std::max(0.0, timed.hamstrings_force_N(t));
    }
    if (!timed.gastrocnemius_force_N.empty()) {
      ws.gastrocnemius_force_N = std::max(0.0, timed.gastrocnemius_force_N(t));
    }
  }
  for (size_t i = 0; i < model.muscles.size(); ++i) {
    const MuscleFibre& m = model.muscles[i];
    double group_force = 0.0;
    switch (m.group) {
      case MuscleGroup::kQuadriceps:
        group_force = ws.quadriceps_force_N;
        break;
      case MuscleGroup::kHamstrings:
        group_force = ws.hamstrings_force_N;
        break;
      case MuscleGroup::kGastrocnemius:
        group_force = ws.gastrocnemius_force_N;
        break;
    }
    const double force = m.share * group_force;
    const Eigen::Vector3d r_o = PointPosition(ws, m.origin);
    const Eigen::Vector3d r_i = PointPosition(ws, m.insertion);
    ws.fibre_force_N[i] = force;
    // A pull of the given size on body b at point r, into the fibre's force system and, for
    // the quadriceps, per newton of F_Q into wrench_quadriceps_unit (qacc is linear in F_Q).
    const bool quadriceps = m.group == MuscleGroup::kQuadriceps;
    auto pull = [&](int body, const Eigen::Vector3d& unit_dir, const Eigen::Vector3d& r) {
      ws.wrench_muscle.AddPointForce(body, force * unit_dir, r, ws.body);
      if (quadriceps) ws.wrench_quadriceps_unit.AddPointForce(body, m.share * unit_dir, r, ws.body);
    };

    // Wrapped fibre: the path over the cylinder, computed in the cylinder frame.
    if (m.wrap_cylinder >= 0) {
      const WrapCylinder& cyl = model.wrap_cylinders[m.wrap_cylinder];
      const BodyKinematics& k = ws.body[cyl.body];
      const Eigen::Vector3d p_NoC_N = k.p_NoBo_N + k.R_NB * cyl.p_BoC_B;
      const WrapPath path = WrapOverCylinder(k.R_NB.transpose() * (r_o - p_NoC_N),
                                             k.R_NB.transpose() * (r_i - p_NoC_N), cyl.radius_m);
      ws.fibre_length_m[i] = path.length_m;
      ws.fibre_wrap_angle_rad[i] = path.wrap_angle_rad;
      if (path.wrapped) {
        const Eigen::Vector3d t_i = p_NoC_N + k.R_NB * path.tangent_insertion;
        const Eigen::Vector3d t_o = p_NoC_N + k.R_NB * path.tangent_origin;
        const Eigen::Vector3d u_i = (t_i - r_i).normalized();
        const Eigen::Vector3d u_o = (t_o - r_o).normalized();
        pull(m.insertion.body, u_i, r_i);
        pull(m.origin.body, u_o, r_o);
        pull(cyl.body, -u_i, t_i);
        pull(cyl.body, -u_o, t_o);
        continue;
      }
    } else {
      ws.fibre_wrap_angle_rad[i] = 0.0;
    }

    // Straight line.
    const Eigen::Vector3d d = r_o - r_i;
    const double length = d.norm();
    const Eigen::Vector3d dir = d / length;  // insertion -> origin
    ws.fibre_length_m[i] = length;
    pull(m.insertion.body, dir, r_i);
    pull(m.origin.body, -dir, r_o);
  }
}

}  // namespace genu
