// `genu simulate [CONFIG.toml] [--set PATH=VALUE ...] [-o FILE.h5]`: one run.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "calibrate/solvers.h"
#include "cli/commands.h"
#include "cli/run_config.h"
#include "engine/simulate.h"
#include "infra/parallel.h"
#include "model/model_builder.h"
#include "results/run_file.h"
#include "sweep/sweep_file.h"

namespace genu::cli {
namespace {

struct SimulateOptions {
  ConfigOptions config;
  std::string output = "genu_run.h5";
  bool quiet = false;
};

// Why `output` may not be written (empty when it may): it is one of the configuration files, a
// folder, a file that is not a genu result file, or in a folder that cannot be written.
std::string OutputProblem(const std::string& output, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const std::string& input : inputs) {
    if (fs::equivalent(output, input, ec)) {
      return "is the configuration file " + input + " (the run would overwrite its input)";
    }
  }
  if (fs::is_directory(output)) return "is a directory";
  if (fs::exists(output) && fs::file_size(output, ec) > 0 && !IsResultFile(output)) {
    return std::string("exists and is ") +
           (IsSweepFile(output) ? "a genu sweep file" : "not a genu result file") +
           ": choose another output or remove it";
  }
  fs::path folder = fs::path(output).parent_path();
  if (folder.empty()) folder = ".";
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    return "cannot write the output file (its folder " + folder.string() +
           " is missing or not writable)";
  }
  return "";
}

int RunSimulate(const SimulateOptions& o) {
  const std::string start = UtcNow();
  Config config;
  Model model;
  try {
    config = o.config.Resolve();
    model = BuildModel(config);
  } catch (const std::exception& e) {
    PrintBadInput("simulate", e);
    return kExitBadInput;
  }
  // Refuse an output that would destroy an input or another kind of file, or that cannot be
  // written, before spending time on the run.
  if (const std::string problem = OutputProblem(o.output, o.config.files); !problem.empty()) {
    std::cerr << "genu simulate: bad input: -o " << o.output << ": " << problem << "\n";
    return kExitBadInput;
  }
  const bool tty = isatty(fileno(stderr)) && !o.quiet;
  auto progress = [&](double fraction) {
    if (tty) std::fprintf(stderr, "\r  simulating %5.1f %%", 100.0 * fraction);
  };
  const SimulationResult result = Simulate(model, progress);
  if (tty) std::fprintf(stderr, "\r%40s\r", "");
  Provenance provenance = CurrentProvenance(
      start, {{"oneTBB", TbbVersion()}, {"Ceres", CeresVersion()}, {"NLopt", NloptVersion()}});
  provenance.wall_time_s = result.wall_time_s;
  try {
    WriteSingleRun(o.output, result, config, provenance);
  } catch (const std::exception& e) {
    std::cerr << "genu simulate: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (model.solver.settle && !result.settle.converged) {
    // Not quiet-able: every result of the run carries the start's imbalance.
    std::cerr << "genu simulate: warning: the start did not settle (" << result.settle.message
              << "); the first moments of the run carry that imbalance (MODEL.md §8). The "
              << "outcomes settle_force_residual_N and settle_moment_residual_N_m record it.\n";
  }
  if (!o.quiet) {
    std::cout << "genu simulate: " << RunStatusName(result.status)
              << (result.reason.empty() ? "" : " (" + result.reason + ")") << " in "
              << result.wall_time_s << " s; " << result.settle.message << "\n";
    for (const Outcome& oc : result.outcomes) {
      std::printf("  %-44s %12.4g %s\n", oc.name.c_str(), oc.value, oc.units.c_str());
    }
    std::cout << "results written to " << o.output << "\n";
  }
  return result.status == RunStatus::kCompleted ? kExitOk : kExitAbnormal;
}

}  // namespace

void RegisterSimulate(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "Run one simulation (the embedded default: reference subject, PCR implant, deep knee "
      "bend) and write its channels, outcomes, configuration and provenance to HDF5. Exit 0 "
      "when it completed, 1 when it ended abnormally (status and reason are in the file), 2 on "
      "bad input");
  options->config.Add(sub, /*file_required=*/false);
  sub->add_option("-o,--output", options->output, "Result file (HDF5)")->capture_default_str();
  sub->add_flag("-q,--quiet", options->quiet, "Print nothing but errors");
  sub->callback([options] { SetExitCode(RunSimulate(*options)); });
}

}  // namespace genu::cli
