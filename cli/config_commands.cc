// `genu config [CONFIG.toml] [--set ...]` prints the resolved configuration;
// `genu check CONFIG.toml [--set ...]` validates it (building the model) and runs nothing.
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.h"
#include "cli/run_config.h"
#include "engine/ground_reaction.h"
#include "model/implant_mesh.h"
#include "model/model_builder.h"

namespace genu::cli {
namespace {

// The unit a key's name states (its suffix after the last known unit marker).
std::string UnitOf(const std::string& key) {
  static const std::pair<const char*, const char*> suffixes[] = {
      {"_mm", "mm"},
      {"_deg", "deg"},
      {"_kg", "kg"},
      {"_m", "m"},
      {"_s", "s"},
      {"_hz", "Hz"},
      {"_n", "N"},
      {"_mpa", "MPa"},
      {"_n_m", "N m"},
      {"_pct", "%"},
      {"_strain", "1"},
      {"_fraction", "1"},
      {"_n_per_mm", "N/mm"},
      {"_n_s_per_mm", "N s/mm"},
      {"_s_per_m", "s/m"},
      {"_n_per_deg", "N/deg"},
      {"_n_s_per_deg", "N s/deg"},
      {"_n_s2_per_deg", "N s^2/deg"},
      {"_n_per_deg_s", "N/(deg s)"},
      {"_deg_per_unit", "deg per unit of the column"},
      {"_s_per_unit", "s per unit of the time column"}};
  std::string best = "";
  size_t best_len = 0;
  for (const auto& [suffix, unit] : suffixes) {
    const std::string s = suffix;
    if (key.size() >= s.size() && key.compare(key.size() - s.size(), s.size(), s) == 0 &&
        s.size() > best_len) {
      best = unit;
      best_len = s.size();
    }
  }
  return best;
}

int PrintConfig(const ConfigOptions& o) {
  Config config, defaults = Config::Defaults();
  try {
    config = o.Resolve();
    config.ThrowIfProblems();
  } catch (const std::exception& e) {
    PrintBadInput("config", e);
    return kExitBadInput;
  }
  // The TOML itself, each key annotated with its unit and, when changed, its default.
  std::istringstream lines(config.ToToml());
  std::string line, table;
  while (std::getline(lines, line)) {
    if (!line.empty() && line.front() == '[') table = line.substr(1, line.size() - 2);
    const size_t eq = line.find(" = ");
    if (eq == std::string::npos) {
      std::cout << line << "\n";
      continue;
    }
    const std::string key = line.substr(0, eq);
    const std::string path = table.empty() ? key : table + "." + key;
    std::string note = UnitOf(key);
    const ConfigEntry& entry = config.entries().at(path);
    if (!Config::IsEmbeddedSource(entry.source)) {
      // A key of a template other than the default one has no default value to show.
      note += (note.empty() ? "" : ", ") + std::string("set by ") + entry.source +
              (defaults.Has(path) ? ", default " + defaults.Text(path) : std::string());
    }
    std::cout << line << (note.empty() ? "" : "  # " + note) << "\n";
  }
  return kExitOk;
}

int Check(const ConfigOptions& o) {
  std::string mesh_report, grf_report;
  try {
    const Config config = o.Resolve();
    const Model model = BuildModel(config);
    if (!model.ground_reaction.empty()) {
      grf_report = DescribeGroundReaction(model.ground_reaction);
    }
    // A mesh implant's fits and frames (docs/implant_mesh.md), for the user to judge.
    if (config.String("implant.type") == "mesh") {
      mesh_report = DescribeMeshImplant(BuildMeshImplant(MeshImplantParamsFromConfig(config)));
    }
  } catch (const std::exception& e) {
    PrintBadInput("check", e);
    return kExitBadInput;
  }
  std::string what;
  for (const std::string& f : o.files) what += (what.empty() ? "" : " + ") + f;
  std::cout << "genu check: " << (what.empty() ? "the embedded defaults" : what) << " is valid\n";
  if (!mesh_report.empty()) std::cout << "mesh implant (mm, genu axes):\n" << mesh_report;
  if (!grf_report.empty())
    std::cout << "ground reaction (docs/ground_up_loads.md):\n" << grf_report;
  return kExitOk;
}

}  // namespace

void RegisterConfigCommands(CLI::App& app) {
  auto config_options = std::make_shared<ConfigOptions>();
  CLI::App* config = app.add_subcommand(
      "config",
      "Print the fully resolved configuration (embedded defaults, then CONFIG.toml, then "
      "--set): every key with its unit, and the source of every value that differs from the "
      "defaults");
  config_options->Add(config, /*file_required=*/false);
  config->callback([config_options] { SetExitCode(PrintConfig(*config_options)); });

  auto check_options = std::make_shared<ConfigOptions>();
  CLI::App* check = app.add_subcommand(
      "check",
      "Validate a configuration (every key, type, range and combination) without "
      "running it; exit 2 with one line per problem (file, key, value, rule) when it is "
      "invalid");
  check_options->Add(check, /*file_required=*/true);
  check->callback([check_options] { SetExitCode(Check(*check_options)); });
}

}  // namespace genu::cli
