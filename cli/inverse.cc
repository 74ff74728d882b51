// `genu inverse RESULT.h5 [-o out.csv]` and `genu inverse RUN.toml [--set ...] [-o out.csv]`:
// the sagittal inverse solution of MODEL.md §9 (engine/inverse.h, docs/inverse.md) as CSV, at
// every sample of a forward run (from its sagittal_* channels), or at every output time of a
// run file's activity (the pose settled at the activity's flexion, docs/inverse.md).
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>

#include "cli/commands.h"
#include "cli/run_config.h"
#include "engine/controller.h"
#include "engine/forward.h"
#include "engine/ground_reaction.h"
#include "engine/inverse.h"
#include "engine/settle.h"
#include "model/model_builder.h"
#include "results/run_file.h"

namespace genu::cli {
namespace {

struct InverseOptions {
  std::string input;
  std::string output;              // empty: stdout
  std::string run;                 // empty: the file's first run
  std::vector<std::string> sets;   // --set overrides of a run file
  std::string knee_load = "auto";  // auto, forward, ground_up
  bool no_thigh_weight = false;
};

bool EndsWith(const std::string& s, const std::string& end) {
  return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

// Forward channels copied beside the inverse columns when the file has them: the forward run's
// own forces, for comparison, and the knee's 3D external load.
bool CopiedChannel(const std::string& name) {
  static const char* kForward[] = {"quadriceps_force_N", "patellofemoral_force_N",
                                   "tf_total_force_N"};
  for (const char* f : kForward) {
    if (name == f) return true;
  }
  return name.rfind("knee_external_", 0) == 0;
}

std::string Number(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// The columns every path writes, then the path's own.
const char* kInverseColumns =
    "time_s,activity_pct,flexion_deg,quadriceps_force_N,patellar_ligament_force_N,"
    "patellofemoral_force_N,tibiofemoral_force_N,tibiofemoral_force_x_N,tibiofemoral_force_y_N,"
    "hip_force_N,hip_force_x_N,hip_force_y_N,patellar_ligament_arm_mm,extensor_moment_N_m,valid";

void WriteInverseRow(std::ostream& out, double t, double activity_pct, double flexion_deg,
                     const SagittalInverseResult& r) {
  const double row[] = {t,
                        activity_pct,
                        flexion_deg,
                        r.quadriceps_force_N,
                        r.patellar_ligament_force_N,
                        r.patellofemoral_force_magnitude_N,
                        r.tibiofemoral_force_magnitude_N,
                        r.tibiofemoral_force_N.x(),
                        r.tibiofemoral_force_N.y(),
                        r.hip_force_magnitude_N,
                        r.hip_force_N.x(),
                        r.hip_force_N.y(),
                        1e3 * r.patellar_ligament_arm_m,
                        r.extensor_moment_N_m,
                        r.valid ? 1.0 : 0.0};
  for (size_t k = 0; k < std::size(row); ++k) out << (k ? "," : "") << Number(row[k]);
}

// The output file, when -o names one (standard output otherwise); false, with the message,
// when it cannot be written.
bool OpenOutput(const InverseOptions& o, std::ofstream& file) {
  if (o.output.empty()) return true;
  file.open(o.output);
  if (file) return true;
  std::cerr << "genu inverse: bad input: cannot write the output file " << o.output << "\n";
  return false;
}

int RunInverseOnResult(const InverseOptions& o) {
  auto bad = [&](const std::string& what) {
    std::cerr << "genu inverse: bad input: " << o.input << ": " << what << "\n";
    return kExitBadInput;
  };
  struct stat st;
  if (stat(o.input.c_str(), &st) != 0) return bad("no such file");
  RunRecord run;
  try {
    const std::vector<std::string> runs = ListRuns(o.input);
    if (runs.empty()) return bad("the result file holds no run");
    std::string name = o.run.empty() ? runs.front() : o.run;
    bool found = false;
    for (const std::string& r : runs) found = found || r == name;
    if (!found) {
      std::string valid;
      for (const std::string& r : runs) valid += (valid.empty() ? "" : ", ") + r;
      return bad("--run " + name + ": no such run; the runs are " + valid);
    }
    run = ReadRun(o.input, name);
  } catch (const std::exception& e) {
    return bad(std::string("not a genu result file (") + e.what() + ")");
  }
  std::vector<SagittalInverseInput> inputs;
  try {
    inputs = SagittalInputsFromChannels(run.channels, !o.no_thigh_weight);
  } catch (const std::exception& e) {
    return bad("run " + run.name + ": " + e.what());
  }
  // The knee's load: the forward model's own, or bottom-up from a measured ground reaction.
  const char* kGroundUp[] = {"sagittal_external_ground_up_force_x_N",
                             "sagittal_external_ground_up_force_y_N",
                             "sagittal_external_ground_up_moment_N_m"};
  const bool has_ground_up =
      run.Find(kGroundUp[0]) && run.Find(kGroundUp[1]) && run.Find(kGroundUp[2]);
  if (o.knee_load == "ground_up" && !has_ground_up) {
    return bad("run " + run.name +
               ": --knee-load ground_up needs a measured ground reaction: "
               "the run has no channel " +
               kGroundUp[0]);
  }
  if (o.knee_load == "ground_up" || (o.knee_load == "auto" && has_ground_up)) {
    for (const char* name : kGroundUp) {
      if (run.Find(name)->values.size() != inputs.size()) {
        return bad("run " + run.name + ": channel " + name +
                   " has another length than the inverse's input");
      }
    }
    for (size_t i = 0; i < inputs.size(); ++i) {
      inputs[i].external_force_N =
          Eigen::Vector2d(run.Find(kGroundUp[0])->values[i], run.Find(kGroundUp[1])->values[i]);
      inputs[i].external_moment_N_m = run.Find(kGroundUp[2])->values[i];
    }
  }
  const Channel* time = run.Find("time_s");
  const Channel* activity = run.Find("activity_pct");
  const Channel* flexion = run.Find("flexion_deg");
  for (const auto& [c, name] : {std::pair{time, "time_s"}, std::pair{activity, "activity_pct"},
                                std::pair{flexion, "flexion_deg"}}) {
    if (!c || c->values.size() != inputs.size()) {
      return bad("run " + run.name + ": channel " + name +
                 (c ? " has another length than the inverse's input" : " is missing"));
    }
  }
  std::vector<const Channel*> copied;
  for (const Channel& c : run.channels) {
    if (CopiedChannel(c.name) && c.values.size() == inputs.size()) copied.push_back(&c);
  }

  std::ofstream file;
  if (!OpenOutput(o, file)) return kExitBadInput;
  std::ostream& out = o.output.empty() ? std::cout : file;
  out << kInverseColumns;
  for (const Channel* c : copied) out << ",forward_" << c->name;
  out << "\n";
  int invalid = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    const SagittalInverseResult r = SolveSagittalInverse(inputs[i]);
    invalid += r.valid ? 0 : 1;
    WriteInverseRow(out, time->values[i], activity->values[i], flexion->values[i], r);
    for (const Channel* c : copied) out << "," << Number(c->values[i]);
    out << "\n";
  }
  if (!o.output.empty()) {
    std::cerr << "genu inverse: " << inputs.size() << " samples of run " << run.name << " of "
              << o.input << " written to " << o.output;
    if (invalid) std::cerr << " (" << invalid << " with a vanishing moment arm: nan)";
    std::cerr << "\n";
  }
  return kExitOk;
}

// A run file: the activity's pose at every output time (the femur at the activity's flexion,
// the rest settled: engine/settle.h), the knee's load (the forward model's own, top-down, at
// that static state), and the §9 solve.
int RunInverseOnRunFile(const InverseOptions& o) {
  Model model;
  try {
    ConfigOptions config;
    config.files = {o.input};
    config.sets = o.sets;
    model = BuildModel(config.Resolve());
  } catch (const std::exception& e) {
    PrintBadInput("inverse", e);
    return kExitBadInput;
  }
  if (o.knee_load == "ground_up" && model.ground_reaction.empty()) {
    std::cerr << "genu inverse: bad input: " << o.input
              << ": --knee-load ground_up needs a measured ground reaction "
                 "(activity.ground_reaction.csv)\n";
    return kExitBadInput;
  }
  std::ofstream file;
  if (!OpenOutput(o, file)) return kExitBadInput;
  std::ostream& out = o.output.empty() ? std::cout : file;
  out << kInverseColumns
      << ",settled,settle_force_residual_N,settle_moment_residual_N_m,knee_external_force_x_N,"
         "knee_external_force_y_N,knee_external_force_z_N,knee_external_flexion_moment_N_m,"
         "knee_external_adduction_moment_N_m,knee_external_rotation_moment_N_m\n";
  // The first pose settles as a forward run's start does; every later one from the pose before
  // (the placement's start on the groove is for the first only).
  Model continued = model;
  continued.q_initial_on_groove = continued.q_initial;
  Workspace ws(model);
  ws.q = model.q_initial;
  ws.u.setZero();
  ws.quadriceps_force_N = model.initial_quadriceps_force_N;
  const double duration = model.flexion.duration_s, dt = model.solver.output_interval_s;
  const long samples = std::lround(std::floor(duration / dt + 1e-9)) + 1;
  int unsettled = 0;
  for (long k = 0; k < samples; ++k) {
    const double t = std::min(k * dt, duration);
    ws.time_s = t;
    ws.q[kKneeFlexion] = DesiredFlexion(model, t).flexion_deg * std::numbers::pi / 180.0;
    ws.u.setZero();
    SettleResult settle = Settle(k == 0 ? model : continued, ws);
    if (!settle.converged && k > 0) {
      // Once more from the start's placement at this flexion; the better of the two is kept.
      const VectorQ q_before = ws.q;
      const double force_before = ws.quadriceps_force_N;
      ws.q = model.q_initial;
      ws.q[kKneeFlexion] = q_before[kKneeFlexion];
      ws.quadriceps_force_N = model.initial_quadriceps_force_N;
      const SettleResult again = Settle(continued, ws);
      const bool better = again.converged || (again.patella_plausible && !settle.patella_plausible);
      if (better) {
        settle = again;
      } else {
        ws.q = q_before;
        ws.quadriceps_force_N = force_before;
      }
    }
    unsettled += settle.converged ? 0 : 1;
    Forward(model, ws);
    const bool ground_up =
        o.knee_load == "ground_up" || (o.knee_load == "auto" && !model.ground_reaction.empty());
    const KneeLoad knee =
        ground_up
            ? KneeLoadFromGround(model, ws, model.ground_reaction.At(model.timed.trial_start_s + t))
            : KneeLoadFromForces(ws);
    SagittalInverseInput in = SagittalInputFromState(model, ws, knee);
    in.include_thigh_weight = !o.no_thigh_weight;
    const SagittalInverseResult r = SolveSagittalInverse(in);
    WriteInverseRow(out, t, 100.0 * t / duration, ws.flexion_deg, r);
    const double extra[] = {settle.converged ? 1.0 : 0.0,     settle.max_force_residual_N,
                            settle.max_moment_residual_N_m,   knee.external_force_T_N.x(),
                            knee.external_force_T_N.y(),      knee.external_force_T_N.z(),
                            knee.external_flexion_moment_N_m, knee.external_adduction_moment_N_m,
                            knee.external_rotation_moment_N_m};
    for (double v : extra) out << "," << Number(v);
    out << "\n";
  }
  if (!o.output.empty()) {
    std::cerr << "genu inverse: " << samples << " poses of " << o.input << " written to "
              << o.output;
    if (unsettled) std::cerr << " (" << unsettled << " not settled: see the settled column)";
    std::cerr << "\n";
  }
  return kExitOk;
}

int RunInverse(const InverseOptions& o) {
  return EndsWith(o.input, ".toml") ? RunInverseOnRunFile(o) : RunInverseOnResult(o);
}

}  // namespace

void RegisterInverse(CLI::App& app) {
  auto options = std::make_shared<InverseOptions>();
  CLI::App* sub = app.add_subcommand(
      "inverse",
      "The sagittal-plane quasi-static inverse solution (MODEL.md §9, docs/inverse.md): from a "
      "forward run's result file, the quadriceps, patellar ligament, patellofemoral, "
      "tibiofemoral and hip forces that the knee's load needs at every sample, as CSV (the "
      "forward run's own forces beside them). Exit 0 on success, 2 on bad input");
  sub->add_option("input", options->input,
                  "Result file of genu simulate (HDF5), or a run file (.toml) whose activity is "
                  "posed and solved at every output time")
      ->required();
  sub->add_option("--set", options->sets,
                  "Override one value of a run file by its dotted path (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub->add_option("-o,--output", options->output, "CSV file to write (default: standard output)");
  sub->add_option("--run", options->run, "Run of the result file (default: its first)");
  sub->add_option("--knee-load", options->knee_load,
                  "The knee's load: forward (what the forward model's knee carries), ground_up "
                  "(bottom-up from the measured ground reaction through foot and shank), or auto "
                  "(ground_up when the run has a ground reaction)")
      ->check(CLI::IsMember({"auto", "forward", "ground_up"}))
      ->capture_default_str();
  sub->add_flag("--no-thigh-weight", options->no_thigh_weight,
                "Leave the femur's and patella's weight out of the hip force");
  sub->footer(
      "Example:\n  genu simulate -o run.h5 && genu inverse run.h5 -o inverse.csv\n"
      "Columns: time_s, activity_pct, flexion_deg, then the inverse's forces (N), the patellar "
      "ligament's arm about the tibiofemoral contact (mm), the extensor moment (N m), valid (0 "
      "where a moment arm vanishes), and forward_* copies of the run's own force channels.");
  sub->callback([options] { SetExitCode(RunInverse(*options)); });
}

}  // namespace genu::cli
