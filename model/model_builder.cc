#include "model/model_builder.h"

#include "engine/small_matrix.h"
#include "model/build_steps.h"
#include "model/implant_parametric.h"

namespace genu {
namespace build {
namespace {

void ReadSolver(const Config& c, Model& m) {
  SolverSettings& s = m.solver;
  const std::string integrator = c.String("solver.integrator");
  if (integrator == "rosenbrock2") {
    s.integrator = IntegratorKind::kRosenbrock2;
  } else if (integrator == "dormand_prince45") {
    s.integrator = IntegratorKind::kDormandPrince45;
  } else {
    c.Problem("solver.integrator", "valid integrators are rosenbrock2, dormand_prince45");
  }
  s.relative_tolerance = c.Number("solver.relative_tolerance");
  s.absolute_tolerance = c.Number("solver.absolute_tolerance");
  s.absolute_tolerance_speed = c.Number("solver.absolute_tolerance_speed");
  s.max_step_s = c.Number("solver.max_step_s");
  s.output_interval_s = c.Number("solver.output_interval_s");
  s.settle = c.Bool("solver.settle");
  s.settle_force_tolerance_N = c.Number("solver.settle_force_tolerance_N");
  s.settle_moment_tolerance_N_m = c.Number("solver.settle_moment_tolerance_N_m");
  s.max_penetration_m = c.Number("solver.guards.max_penetration_mm") * kMetresPerMm;
  s.max_flexion_error_deg = c.Number("solver.guards.max_flexion_error_deg");
  s.max_wall_time_s = c.Number("solver.guards.max_wall_time_s");
}

}  // namespace

int ParseBody(const Config& c, const std::string& path) {
  const std::string name = c.String(path);
  for (int b = 0; b < kNumBodies; ++b) {
    if (name == BodyName(b)) return b;
  }
  std::string valid;
  for (int b = 0; b < kNumBodies; ++b) valid += std::string(b ? ", " : "") + BodyName(b);
  c.Problem(path, "unknown body (valid: " + valid + ")");
  return kTibia;
}

MuscleGroup ParseMuscleGroup(const Config& c, const std::string& path) {
  const std::string group = c.String(path);
  if (group == "quadriceps") return MuscleGroup::kQuadriceps;
  if (group == "hamstrings") return MuscleGroup::kHamstrings;
  if (group == "gastrocnemius") return MuscleGroup::kGastrocnemius;
  c.Problem(path, "valid groups are quadriceps, hamstrings, gastrocnemius");
  return MuscleGroup::kQuadriceps;
}

Polynomial ParsePolynomial(const Config& c, const std::string& path) {
  Polynomial p{c.Numbers(path)};
  if (p.c.empty()) {
    c.Problem(path, "needs at least one coefficient");
    p.c = {0.0};
  }
  return p;
}

Eigen::Matrix3d ToEigen(const Mat3<double>& R) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out(i, j) = R.m[i][j];
  }
  return out;
}

}  // namespace build

Model BuildModel(const Config& c, SharedParts* shared) {
  using namespace build;
  Model m;
  try {
    ReadSegments(c, m);
    ReadSoftTissue(c, m);
    const ReferencePoseSpec reference_pose = ReadReferencePose(c);
    ReadActivity(c, m);
    ReadSolver(c, m);
    const PlacementParams placement = ReadPlacement(c);
    const BearingParams bearing = ReadBearing(c, m);
    // Geometry and placement need valid values: stop here with every problem found so far.
    c.ThrowIfProblems();
    ImplantGeometry geometry;
    BuildImplant(c, placement, m, geometry, shared);
    SetInsertInertia(bearing, m);
    m.q_extension = PlaceComponents(placement, geometry, m, 0.0, nullptr);
    m.q_initial =
        PlaceComponents(placement, geometry, m, m.flexion.start_deg * kRadPerDeg, nullptr);
    m.q_initial_on_groove =
        PlaceComponents(placement, geometry, m, m.flexion.start_deg * kRadPerDeg, &m.q_extension);
    m.q_reference = reference_pose.placed ? m.q_extension : reference_pose.q;
    if (c.Has("activity.trunk") && c.String("activity.trunk") == "balanced") {
      if (m.driver == ActivityDriver::kFlexion) {
        SetBalancedTrunk(c, m);
      } else {
        SetBalancedTimedTrunk(c, m);
      }
    }
    SetSlackLengths(m);
    SetActivityReferences(m);
    SetBearingReferences(m);
  } catch (const ConfigError& e) {
    if (!c.collecting()) throw;
    c.Report(e.what());  // the problems thrown above, or one found beyond the value checks
  }
  c.ThrowIfProblems();
  return m;
}

}  // namespace genu
