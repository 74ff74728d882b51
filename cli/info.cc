// `genu info`: version, commit, build flags, dependency versions and the subcommands.
#include <iomanip>
#include <iostream>

#include "calibrate/solvers.h"
#include "cli/commands.h"
#include "infra/h5.h"
#include "infra/parallel.h"
#include "infra/version.h"
#include "model/embedded.h"

namespace genu::cli {
namespace {

int exit_code = 0;

void PrintInfo(const CLI::App& root) {
  std::cout << "genu " << Version() << " (commit " << GitCommit() << ")\n";
  std::cout << "build: " << BuildFlags() << "\n\ndependencies:\n";
  DependencyVersions deps = EngineDependencyVersions();
  deps.push_back({"HDF5", h5::LibraryVersion()});
  deps.push_back({"oneTBB", TbbVersion()});
  deps.push_back({"Ceres", CeresVersion()});
  deps.push_back({"NLopt", NloptVersion()});
  deps.push_back({"CLI11", CLI11_VERSION});
  for (const auto& [name, version] : deps) {
    std::cout << "  " << std::left << std::setw(10) << name << " " << version << "\n";
  }
  std::cout << "\nembedded data files:\n";
  for (const EmbeddedFile& f : EmbeddedFiles()) std::cout << "  " << f.name << "\n";
  std::cout << "\nsubcommands:\n";
  for (const CLI::App* sub : root.get_subcommands([](const CLI::App*) { return true; })) {
    std::cout << "  " << std::left << std::setw(16) << sub->get_name() << " "
              << sub->get_description() << "\n";
  }
}

}  // namespace

int ExitCode() { return exit_code; }
void SetExitCode(int code) { exit_code = code; }

void RegisterInfo(CLI::App& app) {
  CLI::App* info = app.add_subcommand(
      "info", "Print the version, build flags, dependency versions and subcommands");
  info->callback([&app] { PrintInfo(app); });
}

}  // namespace genu::cli
