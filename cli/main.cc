// genu: the command-line tool. Each subcommand lives in its own file under cli/ and registers
// itself here; exit codes are 0 success, 1 simulation ended abnormally, 2 bad input.
#include <CLI/CLI.hpp>

#include <iostream>

#include "cli/commands.h"
#include "infra/version.h"

int main(int argc, char** argv) {
  CLI::App app{
      "genu: forward-dynamics simulation of the implanted knee (total knee "
      "arthroplasty) across design variants"};
  app.set_version_flag(
      "--version", std::string("genu ") + genu::Version() + " (commit " + genu::GitCommit() + ")");
  app.require_subcommand(1);
  app.footer(
      "Examples:\n"
      "  genu simulate                            the default deep knee bend -> genu_run.h5\n"
      "  genu simulate knee.toml --set implant.placement.tibial_slope_deg=3 -o knee.h5\n"
      "  genu config --set solver.integrator=dormand_prince45   every key, unit and source\n"
      "  genu report a.h5 b.h5 -o report/         plots of several runs overlaid\n"
      "  genu sweep data/sweeps/pcr_placement.toml -o placement.h5   a design-space sweep\n"
      "  genu inverse genu_run.h5 -o inverse.csv  the sagittal inverse solution of a run\n"
      "  genu view genu_run.h5                    a browser page of the run, 3D and plots\n"
      "Exit codes: 0 success, 1 the simulation ended abnormally (reason in the file), 2 bad "
      "input.\nDocumentation: README.md and docs/ in the source tree.");
  genu::cli::RegisterSimulate(app);
  genu::cli::RegisterConfigCommands(app);
  genu::cli::RegisterOutcomes(app);
  genu::cli::RegisterReport(app);
  genu::cli::RegisterExportGeometry(app);
  genu::cli::RegisterSweep(app);
  genu::cli::RegisterCalibrate(app);
  genu::cli::RegisterSummarize(app);
  genu::cli::RegisterInverse(app);
  genu::cli::RegisterView(app);
  genu::cli::RegisterImportOsim(app);
  genu::cli::RegisterImportGrandChallenge(app);
  genu::cli::RegisterInfo(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  return genu::cli::ExitCode();
}
