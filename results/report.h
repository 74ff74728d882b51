// (result files) => a report folder: CSV of every channel per run, plots of the standard
// curves (PNG and SVG, several runs overlaid with a legend) and an index.html showing them.
//
// Plotting goes through gnuplot (Debian's gnuplot-nox): one dependency-free program that
// writes both PNG (pngcairo) and SVG from the same script, so the figures are identical in
// both formats and the script (plots.gp, kept in the folder) can be edited and rerun.
#pragma once

#include <string>
#include <vector>

#include "results/run_file.h"

namespace genu {

struct ReportPlot {
  std::string file;  // base name, e.g. "condylar_ap"
  std::string title;
  std::string x_channel;
  std::vector<std::string> y_channels;
  std::string y_label;
};

// The x-axis of the standard plots: knee flexion, or activity % for the activities whose
// flexion is not monotone (stance phases, squat to rise), where a curve over flexion folds.
enum class ReportX { kAuto, kFlexion, kActivityPct };

// kAuto: flexion when every run's flexion channel is monotone (it never turns back by more
// than 0.5 deg), activity % otherwise.
ReportX ChooseReportX(const std::vector<RunRecord>& runs, ReportX requested);

// The standard plots (MODEL.md §10) against x: LAP and MAP, axial rotation, tibiofemoral
// (lateral, medial, total), patellofemoral and quadriceps forces, ligaments; the flexion
// tracking is always against activity %.
std::vector<ReportPlot> StandardPlots(const RunRecord& run, ReportX x = ReportX::kFlexion);

// Writes the report; throws std::runtime_error naming what failed (folder, gnuplot).
// labels name the runs in legends (one per run).
void WriteReport(const std::vector<RunRecord>& runs, const std::vector<std::string>& labels,
                 const std::string& folder, ReportX x = ReportX::kAuto);

}  // namespace genu
