// `genu export-geometry FILE.h5 --time T -o DIR`: the components as STL at time T.
#include <cmath>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/run_config.h"
#include "results/geometry_export.h"

namespace genu::cli {
namespace {

struct ExportOptions {
  std::string file;
  double time_s = 0.0;
  std::string folder = "geometry";
  std::string run = "000000";
};

int RunExport(const ExportOptions& o) {
  if (!std::isfinite(o.time_s)) {
    std::cerr << "genu export-geometry: bad input: --time " << o.time_s
              << ": must be a finite time in seconds\n";
    return kExitBadInput;
  }
  try {
    const RunRecord run = ReadRun(o.file, o.run);
    double t = 0.0;
    const std::vector<ExportedPart> parts = ExportGeometry(run, o.time_s, o.folder, &t);
    std::cout << "genu export-geometry: pose at t = " << t << " s\n";
    for (const ExportedPart& p : parts) {
      std::cout << "  " << o.folder << "/" << p.file << " (" << p.triangles << " triangles)\n";
    }
    std::cout << "  " << o.folder << "/transforms.json\n";
  } catch (const std::exception& e) {
    PrintBadInput("export-geometry", e);
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace

void RegisterExportGeometry(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* sub = app.add_subcommand(
      "export-geometry",
      "Write the implant components as binary STL (ground frame, mm) in their pose at a time of "
      "a run, with each body's transform in transforms.json, for CAD tools");
  sub->add_option("file", o->file, "Result file written by genu simulate")->required();
  sub->add_option("--time", o->time_s, "Time (s); the nearest recorded sample is used")->required();
  sub->add_option("-o,--output", o->folder, "Output folder")->capture_default_str();
  sub->add_option("--run", o->run, "Run inside the file")->capture_default_str();
  sub->callback([o] { SetExitCode(RunExport(*o)); });
}

}  // namespace genu::cli
