// (body kinematics, quadriceps_force) => fibre_length, fibre_force, fibre_wrap_angle,
//                                         wrench[kMuscleForce], wrench_quadriceps_unit
//
// Each fibre carries a fixed share of its group's force (MODEL.md §5.2):
//   quadriceps    F_Q from the controller (engine/controller.cc)
//   hamstrings    F_H = sum_i HFC_i flexion^i (flexion in degrees)
//   gastrocnemius F_G = sum_i GFC_i flexion^i
// or, in a time-driven activity that tabulates them, F_H(t) and F_G(t) of the trial's clock
// (Model::timed, docs/activities.md).
// along its path (engine/muscle_path.h: a straight line, or its geodesic over a wrap cylinder).
// Group forces are clamped at zero: muscles only pull.
#include <algorithm>

#include "engine/forward.h"
#include "engine/muscle_path.h"

namespace genu {

void ComputeMuscles(const Model& model, Workspace& ws) {
  ws.wrench[kMuscleForce].Clear();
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
    ws.fibre_force_N[i] = force;
    // A pull of the given size on body b at point r, into the fibre's force system and, for
    // the quadriceps, per newton of F_Q into wrench_quadriceps_unit (qacc is linear in F_Q).
    const bool quadriceps = m.group == MuscleGroup::kQuadriceps;
    auto pull = [&](int body, const Eigen::Vector3d& unit_dir, const Eigen::Vector3d& r) {
      ws.wrench[kMuscleForce].AddPointForce(body, force * unit_dir, r, ws.body);
      if (quadriceps) ws.wrench_quadriceps_unit.AddPointForce(body, m.share * unit_dir, r, ws.body);
    };

    ws.fibre_length_m[i] = FibrePath(model, ws, m, pull, &ws.fibre_wrap_angle_rad[i]);
  }
}

}  // namespace genu
