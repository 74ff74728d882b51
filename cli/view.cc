// `genu view FILE.h5 [-o DIR] [--compare B.h5] [--overlay CSV:COLUMN[=CHANNEL]] [--serve]`: a
// self-contained static page of a run or a sweep, 3D and plots together (docs/viewer.md).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "cli/commands.h"
#include "cli/run_config.h"
#include "cli/static_server.h"
#include "cli/viewer_assets.h"
#include "infra/quoting.h"
#include "infra/version.h"
#include "model/trial_table.h"
#include "results/run_file.h"
#include "results/view_export.h"
#include "sweep/sweep_file.h"
#include "sweep/sweep_view.h"

namespace genu::cli {
namespace {

struct ViewOptions {
  std::string file;
  std::string folder;  // default: FILE without .h5 + "_view"
  std::vector<std::string> compare, overlay;
  std::string run = "000000";
  bool serve = false, allow_failed = false;
  int port = 8765;
  ViewExportOptions export_options;
};

const char* kHowToBuild =
    "the viewer's assets were not built into this genu (viewer/dist was missing when CMake "
    "ran): run ./setup.sh, or `cd viewer && npm ci && npm run build`, then rebuild genu "
    "(cmake --build build)";

// The run file at `path`, its run `name`, checked to be a completed genu run.
RunRecord ReadViewableRun(const std::string& path, const std::string& name, bool allow_failed) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such file");
  if (!IsResultFile(path)) {
    throw std::runtime_error(path +
                             ": not a genu result file (an HDF5 file whose format attribute is "
                             "genu-results, written by genu simulate) nor a genu sweep file");
  }
  RunRecord run = ReadRun(path, name);
  if (run.status != "completed" && !allow_failed) {
    throw std::runtime_error(path + ": run " + name + " did not complete (status " + run.status +
                             (run.reason.empty() ? "" : ": " + run.reason) +
                             "); --allow-failed shows it up to where it stopped");
  }
  return run;
}

// "FILE.csv:COLUMN[=CHANNEL]": a measured column against its x axis (the table's flexion_deg,
// activity_pct or time_s, the first present), shown with the predicted channel.
std::string OverlayJson(const std::string& spec) {
  const size_t colon = spec.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == spec.size()) {
    throw std::runtime_error("--overlay " + spec +
                             ": must be FILE.csv:COLUMN or FILE.csv:COLUMN=CHANNEL");
  }
  const std::string path = spec.substr(0, colon);
  std::string column = spec.substr(colon + 1), channel;
  if (const size_t eq = column.find('='); eq != std::string::npos) {
    channel = column.substr(eq + 1);
    column = column.substr(0, eq);
  }
  if (channel.empty()) channel = column;
  if (!std::filesystem::exists(path))
    throw std::runtime_error("--overlay " + path + ": no such file");
  const TrialTable table = ReadTrialTable(path, BlankCells::kMissing);
  std::string x_name;
  for (const char* x : {"flexion_deg", "activity_pct", "time_s"}) {
    if (table.HasColumn(x)) {
      x_name = x;
      break;
    }
  }
  if (x_name.empty()) {
    throw std::runtime_error("--overlay " + path +
                             ": needs an x column named flexion_deg, activity_pct or time_s");
  }
  const std::vector<double>& y = table.Column(column, "--overlay " + spec);
  return "{\"file\":" + JsonString(std::filesystem::path(path).filename().string()) +
         ",\"column\":" + JsonString(column) + ",\"channel\":" + JsonString(channel) +
         ",\"x_name\":" + JsonString(x_name) +
         ",\"x\":" + JsonNumbers(table.Column(x_name, "--overlay"), 6) +
         ",\"y\":" + JsonNumbers(y, 6) + "}";
}

// data.js: the JSON as a string literal given to JSON.parse, which browsers read several times
// faster than the same data as an object literal.
std::string DataScript(const std::string& json) {
  std::string out = "window.GENU_VIEW = JSON.parse('";
  out.reserve(json.size() + json.size() / 16 + 64);
  for (char c : json) {
    if (c == '\\' || c == '\'') out += '\\';
    out += c;
  }
  return out + "');\n";
}

std::string Label(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

std::string g_serving_folder;
void PrintUrl(int port) {
  std::cout << "genu view: serving " << g_serving_folder << "/ at http://127.0.0.1:" << port
            << "/index.html (Ctrl-C stops)" << std::endl;
}

int RunView(ViewOptions o) {
  if (ViewerAssets().empty()) {
    std::cerr << "genu view: " << kHowToBuild << "\n";
    return kExitBadInput;
  }
  if (o.folder.empty()) {
    o.folder = (o.file.size() > 3 && o.file.ends_with(".h5") ? o.file.substr(0, o.file.size() - 3)
                                                             : o.file) +
               "_view";
  }
  std::ostringstream data;
  try {
    if (o.export_options.max_samples < 2) {
      throw std::runtime_error("--max-samples " + std::to_string(o.export_options.max_samples) +
                               ": must be at least 2");
    }
    data << "{\"format\":\"genu-view-1\",\"genu_version\":" << JsonString(Version());
    if (std::filesystem::exists(o.file) && IsSweepFile(o.file)) {
      if (!o.compare.empty()) {
        throw std::runtime_error("--compare " + o.compare[0] + ": " + o.file +
                                 " is a sweep file; compare its variants on its page, or "
                                 "compare run files");
      }
      std::ostringstream sweep;
      const SweepViewSummary s = WriteSweepView(o.file, Label(o.file), sweep);
      data << ",\"runs\":[],\"sweep\":" << sweep.str();
      std::cout << "genu view: sweep " << Label(o.file) << ": " << s.variants << " variants, "
                << s.channels << " channels\n";
    } else {
      std::vector<std::string> files = {o.file};
      files.insert(files.end(), o.compare.begin(), o.compare.end());
      data << ",\"runs\":[";
      for (size_t f = 0; f < files.size(); ++f) {
        const RunRecord run = ReadViewableRun(files[f], o.run, o.allow_failed);
        if (f) data << ",";
        const ViewExportSummary s = WriteRunView(run, Label(files[f]), o.export_options, data);
        std::cout << "genu view: " << files[f] << ": " << s.samples << " samples, " << s.triangles
                  << " triangles, " << s.patch_points << " contact points\n";
      }
      data << "],\"sweep\":null";
    }
    data << ",\"overlays\":[";
    for (size_t k = 0; k < o.overlay.size(); ++k)
      data << (k ? "," : "") << OverlayJson(o.overlay[k]);
    data << "]}";
  } catch (const std::exception& e) {
    PrintBadInput("view", e);
    return kExitBadInput;
  }

  // The page: the embedded assets and the data, in one folder.
  std::error_code ec;
  std::filesystem::create_directories(o.folder, ec);
  if (!std::filesystem::is_directory(o.folder)) {
    std::cerr << "genu view: bad input: -o " << o.folder << ": cannot create the folder\n";
    return kExitBadInput;
  }
  auto write = [&](const std::string& name, const std::string& text) {
    const std::filesystem::path p = std::filesystem::path(o.folder) / name;
    std::ofstream out(p, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + p.string());
    return text.size();
  };
  size_t bytes = 0;
  try {
    for (const ViewerAsset& a : ViewerAssets()) bytes += write(a.name, a.text);
    bytes += write("data.js", DataScript(data.str()));
  } catch (const std::exception& e) {
    PrintBadInput("view", e);
    return kExitBadInput;
  }
  std::cout << "genu view: written " << o.folder << "/index.html (" << (bytes + 512) / 1024
            << " KiB in " << ViewerAssets().size() + 1 << " files; opens from the file system)\n";
  if (!o.serve) return kExitOk;
  g_serving_folder = o.folder;
  try {
    ServeFolder(o.folder, o.port, PrintUrl);
  } catch (const std::exception& e) {
    PrintBadInput("view", e);
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace

void RegisterView(CLI::App& app) {
  auto o = std::make_shared<ViewOptions>();
  CLI::App* sub = app.add_subcommand(
      "view",
      "Write a self-contained browser page of a run or a sweep (3D of the posed implant, "
      "ligaments, quadriceps and contact patches over time; plots of any channel; a sweep's "
      "variants, outcome table and main effects), optionally serving it on 127.0.0.1");
  sub->add_option("file", o->file, "Result file (genu simulate) or sweep file (genu sweep)")
      ->required();
  sub->add_option("-o,--output", o->folder, "Page folder (default: FILE without .h5 + _view)");
  sub->add_option("--compare", o->compare, "Another run file shown side by side (repeatable)");
  sub->add_option("--overlay", o->overlay,
                  "Measured data: FILE.csv:COLUMN[=CHANNEL], against the CSV's flexion_deg, "
                  "activity_pct or time_s column, with CHANNEL (default COLUMN) predicted "
                  "(repeatable)");
  sub->add_option("--run", o->run, "Run inside the file")->capture_default_str();
  sub->add_flag("--allow-failed", o->allow_failed,
                "Show a run that ended abnormally, up to where it stopped");
  sub->add_option("--max-samples", o->export_options.max_samples,
                  "Most samples written per run (more are thinned by a stride)")
      ->capture_default_str();
  sub->add_flag("--serve", o->serve, "Serve the page on 127.0.0.1 after writing it (blocks)");
  sub->add_option("--port", o->port, "Port of --serve (0: any free port)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  sub->footer(
      "Examples:\n"
      "  genu view out/default_dkb.h5                   -> out/default_dkb_view/index.html\n"
      "  genu view a.h5 --compare b.h5 -o ab_view       two runs side by side\n"
      "  genu view run.h5 --overlay knee.csv:tf_total_force_N   predicted against measured\n"
      "  genu view placement.h5 --serve --port 8000     a sweep, served on 127.0.0.1:8000\n"
      "Exit codes: 0 written (or served until Ctrl-C), 2 bad input or no viewer assets.");
  sub->callback([o] { SetExitCode(RunView(*o)); });
}

}  // namespace genu::cli
