// `genu summarize OUT.h5 [-o DIR]`: outcome table, main effects, Sobol indices and plots of
// outcomes against factors for a sweep file.
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/run_config.h"
#include "sweep/analysis.h"

namespace genu::cli {

void RegisterSummarize(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  auto folder = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "summarize",
      "Summarize a sweep file: the outcome table (CSV), main effects of each factor, Sobol "
      "first-order and total indices for a saltelli design, and PNG/SVG plots of the key "
      "outcomes against each factor");
  sub->add_option("file", *file, "Sweep file written by genu sweep")->required();
  sub->add_option("-o,--output", *folder, "Summary folder (default: FILE without .h5 + _summary)");
  sub->callback([file, folder] {
    std::string dir = *folder;
    if (dir.empty()) {
      dir = file->size() > 3 && file->substr(file->size() - 3) == ".h5"
                ? file->substr(0, file->size() - 3)
                : *file;
      dir += "_summary";
    }
    try {
      std::cout << WriteSweepSummary(*file, dir);
    } catch (const std::exception& e) {
      PrintBadInput("summarize", e);
      SetExitCode(kExitBadInput);
      return;
    }
    std::cout << "\ngenu summarize: written to " << dir << "/ (summary.txt, outcomes.csv, plots)\n";
    SetExitCode(kExitOk);
  });
}

}  // namespace genu::cli
