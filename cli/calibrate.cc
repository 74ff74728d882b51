// `genu calibrate CALIB.toml -o CALIB.h5 [--threads N] [--restart] [-q]`: fits configuration
// parameters to measured series (docs/calibration.md), writing the result file and, next to
// it, the override TOML of the calibrated values. Every evaluation is journaled as it
// finishes (CALIB.h5.journal), so the same command after an interruption or a kill goes on
// from where the run stopped.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "calibrate/calibration.h"
#include "cli/commands.h"
#include "cli/run_config.h"

namespace genu::cli {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void OnCalibrateStopSignal(int) {
  g_stop = true;
  // A second signal ends the process at once; the journal is still consistent.
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

struct CalibrateOptions {
  std::string spec, output = "CALIB.h5";
  int threads = 0;
  bool restart = false, quiet = false;
};

// One line on stderr: evaluations (replayed ones from an earlier run), the best cost so far
// and its parameters, the time; redrawn in place on a terminal, every 10 s otherwise.
void PrintProgress(const CalibProgress& p, bool tty, double& last_line_s) {
  if (!tty && p.elapsed_s - last_line_s < 10.0) return;
  last_line_s = p.elapsed_s;
  std::string values;
  for (double v : p.best_values) {
    char number[32];
    std::snprintf(number, sizeof number, "%s%.6g", values.empty() ? "" : ", ", v);
    values += number;
  }
  std::fprintf(stderr,
               "%sgenu calibrate: %d evaluations (%d replayed), best cost %.6g at [%s], %.0f s%s",
               tty ? "\r" : "", p.evaluations, p.replayed, p.best_cost, values.c_str(), p.elapsed_s,
               tty ? " " : "\n");
  std::fflush(stderr);
}

int RunCalibrateCommand(const CalibrateOptions& c) {
  const std::filesystem::path output(c.output);
  const std::string override_path =
      (output.parent_path() / (output.stem().string() + ".toml")).string();
  std::error_code ec;
  if (std::filesystem::equivalent(override_path, c.spec, ec)) {
    std::cerr << "genu calibrate: bad input: -o " << c.output << ": the override file "
              << override_path << " would overwrite the specification; choose another name\n";
    return kExitBadInput;
  }
  const bool tty = !c.quiet && isatty(fileno(stderr));
  double last_line = -1e9;
  CalibOptions options;
  options.threads = c.threads;
  options.journal = c.output + ".journal";
  options.restart = c.restart;
  options.stop = &g_stop;
  if (!c.quiet) {
    options.progress = [&](const CalibProgress& p) { PrintProgress(p, tty, last_line); };
  }
  std::signal(SIGINT, OnCalibrateStopSignal);
  std::signal(SIGTERM, OnCalibrateStopSignal);
  CalibSpec spec;
  CalibResult result;
  try {
    spec = LoadCalibSpec(c.spec);
    result = RunCalibration(spec, options);
  } catch (const ConfigError& e) {
    PrintBadInput("calibrate", e);
    return kExitBadInput;
  } catch (const CalibInterrupted&) {
    if (tty) std::fprintf(stderr, "\n");
    std::cout << "genu calibrate: interrupted; the finished evaluations are in " << options.journal
              << "; run the same command again to resume\n";
    return kExitInterrupted;
  } catch (const std::exception& e) {
    std::cerr << "genu calibrate: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (tty) std::fprintf(stderr, "\n");
  // The result files appear complete or not at all; the journal goes once both are in place.
  try {
    WriteCalibFile(c.output, spec, result);
    WriteTextFile(override_path, OverrideToml(spec, result));
    std::filesystem::remove(options.journal);
  } catch (const std::exception& e) {
    std::cerr << "genu calibrate: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (result.replayable > 0) {
    std::cout << "genu calibrate: resumed: " << result.replayable
              << " evaluations of an earlier run replayed from " << options.journal << "\n";
  }
  std::cout << "genu calibrate: " << CalibSolverName(spec.solver) << ", " << result.history.size()
            << " evaluations, cost " << result.cost;
  if (result.prior_cost > 0.0) std::cout << " (of it the priors' " << result.prior_cost << ")";
  std::cout << "\n";
  for (size_t j = 0; j < spec.parameters.size(); ++j) {
    std::cout << "  " << spec.parameters[j].path << " = " << result.values[j] << " +- "
              << result.standard_error[j] << "\n";
  }
  for (const TargetFit& t : result.targets) {
    std::cout << "  target " << t.name << " (" << t.channel << "): RMS error " << t.rms_error << " "
              << t.units << ", peak " << t.peak_error << " " << t.units << "\n";
  }
  for (const std::string& w : result.warnings) std::cout << "  warning: " << w << "\n";
  std::cout << "results written to " << c.output << "; calibrated values in " << override_path
            << "\n";
  return result.status_code == 0 ? kExitOk : kExitAbnormal;
}

}  // namespace

void RegisterCalibrate(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Fit configuration parameters (ligament, muscle, controller values) to measured series "
      "over activity % with Ceres or NLopt; writes the iteration history, the fit, standard "
      "errors and correlations to HDF5 and the calibrated values to a TOML next to it "
      "(docs/calibration.md)");
  cmd->add_option("spec", o->spec, "Calibration specification (TOML)")->required();
  cmd->add_option("-o,--output", o->output,
                  "Result file (default CALIB.h5); the calibrated values go to the same name "
                  "with .toml");
  cmd->add_option("--threads", o->threads,
                  "Worker threads for the starts and the simulations of a Jacobian (default: all "
                  "cores); the result is the same for any number")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--restart", o->restart,
                "Discard the journal (OUT.h5.journal) of an interrupted run of another "
                "calibration instead of refusing it");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress display");
  cmd->footer(
      "Examples:\n"
      "  genu calibrate calib.toml -o knee_calib.h5   (values in knee_calib.toml)\n"
      "  the same command again after Ctrl-C or a kill goes on from where it stopped\n"
      "Exit codes: 0 fitted, 1 the run at the optimum ended abnormally, 2 bad input, 130 "
      "interrupted (resumable).");
  cmd->callback([o] { SetExitCode(RunCalibrateCommand(*o)); });
}

}  // namespace genu::cli
