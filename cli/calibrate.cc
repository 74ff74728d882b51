// `genu calibrate CALIB.toml -o CALIB.h5 [--threads N]`: fits configuration parameters to
// measured series (docs/calibration.md), writing the result file and, next to it, the override
// TOML of the calibrated values.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "calibrate/calibration.h"
#include "cli/commands.h"
#include "cli/run_config.h"

namespace genu::cli {
namespace {

struct CalibrateOptions {
  std::string spec, output = "CALIB.h5";
  int threads = 0;
};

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
  CalibSpec spec;
  CalibResult result;
  try {
    spec = LoadCalibSpec(c.spec);
    result = RunCalibration(spec, c.threads);
  } catch (const ConfigError& e) {
    PrintBadInput("calibrate", e);
    return kExitBadInput;
  }
  try {
    WriteCalibFile(c.output, spec, result);
    std::ofstream out(override_path);
    out << OverrideToml(spec, result);
    if (!out) throw std::runtime_error("cannot write " + override_path);
  } catch (const std::exception& e) {
    std::cerr << "genu calibrate: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::cout << "genu calibrate: " << CalibSolverName(spec.solver) << ", " << result.history.size()
            << " simulations, cost " << result.cost << "\n";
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
                  "Worker threads for the simulations of a Jacobian (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->footer(
      "Examples:\n"
      "  genu calibrate calib.toml -o knee_calib.h5   (values in knee_calib.toml)\n"
      "Exit codes: 0 fitted, 1 the run at the optimum ended abnormally, 2 bad input.");
  cmd->callback([o] { SetExitCode(RunCalibrateCommand(*o)); });
}

}  // namespace genu::cli
