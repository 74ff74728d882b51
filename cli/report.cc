// `genu report FILE.h5 [FILE.h5 ...] -o DIR`: plots, CSV and an index.html for the runs.
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/run_config.h"
#include "results/report.h"

namespace genu::cli {
namespace {

struct ReportOptions {
  std::vector<std::string> files;
  std::string folder = "report";
  std::string x;  // "", "flexion" or "pct"
};

int RunReport(const ReportOptions& o) {
  std::vector<RunRecord> runs;
  std::vector<std::string> labels;
  try {
    for (const std::string& file : o.files) {
      for (const std::string& name : ListRuns(file)) {
        runs.push_back(ReadRun(file, name));
        labels.push_back(std::filesystem::path(file).stem().string() +
                         (name == "000000" ? "" : "/" + name));
      }
    }
  } catch (const std::exception& e) {
    PrintBadInput("report", e);
    return kExitBadInput;
  }
  try {
    const ReportX x = o.x == "flexion" ? ReportX::kFlexion
                      : o.x == "pct"   ? ReportX::kActivityPct
                                       : ReportX::kAuto;
    WriteReport(runs, labels, o.folder, x);
  } catch (const std::exception& e) {
    std::cerr << "genu report: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::cout << "genu report: " << runs.size() << " run(s) -> " << o.folder << "/index.html\n";
  return kExitOk;
}

}  // namespace

void RegisterReport(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* sub = app.add_subcommand(
      "report",
      "Write plots (PNG and SVG) of condylar AP translation, axial rotation, tibiofemoral, "
      "patellofemoral, quadriceps and ligament forces against flexion or activity %, several runs "
      "overlaid, "
      "with CSV of every channel and an index.html (needs gnuplot)");
  sub->add_option("files", o->files, "Result files written by genu simulate")->required();
  sub->add_option("-o,--output", o->folder, "Report folder")->capture_default_str();
  sub->add_option("--x", o->x,
                  "The plots' x-axis: flexion (knee flexion, deg) or pct (activity %); by default "
                  "flexion when every run's flexion is monotone, activity % otherwise (stance "
                  "phases, squat to rise)")
      ->check(CLI::IsMember({"flexion", "pct"}));
  sub->callback([o] { SetExitCode(RunReport(*o)); });
}

}  // namespace genu::cli
