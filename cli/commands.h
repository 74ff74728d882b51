// The subcommands of `genu`, one Register* per file in cli/.
#pragma once

#include <CLI/CLI.hpp>

namespace genu::cli {

void RegisterInfo(CLI::App& app);            // cli/info.cc
void RegisterSimulate(CLI::App& app);        // cli/simulate.cc
void RegisterConfigCommands(CLI::App& app);  // cli/config_commands.cc: config, check
void RegisterOutcomes(CLI::App& app);        // cli/outcomes.cc
void RegisterReport(CLI::App& app);          // cli/report.cc
void RegisterExportGeometry(CLI::App& app);  // cli/export_geometry.cc
void RegisterSweep(CLI::App& app);           // cli/sweep.cc: sweep, merge
void RegisterCalibrate(CLI::App& app);       // cli/calibrate.cc
void RegisterSummarize(CLI::App& app);       // cli/summarize.cc
void RegisterImportOsim(CLI::App& app);      // cli/import_osim.cc
void RegisterInverse(CLI::App& app);         // cli/inverse.cc
void RegisterView(CLI::App& app);            // cli/view.cc

void RegisterImportGrandChallenge(CLI::App& app);  // cli/import_grand_challenge.cc

// The exit code set by the subcommand that ran.
int ExitCode();
void SetExitCode(int code);

}  // namespace genu::cli
