// `genu import-osim MODEL.osim -o OUT_DIR`: a genu subject, implant and run file from an OpenSim 4
// knee model (import/osim.h); what genu does not represent is listed on stderr and in
// OUT_DIR/import_report.txt.
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/run_config.h"
#include "import/osim.h"

namespace genu::cli {
namespace {

struct ImportOsimOptions {
  std::string model, out_dir;
  double height_m = 0.0;
  bool match_wrapped_strain = false;
  bool parametric_implant = false;
};

int ImportOsimCommand(const ImportOsimOptions& o) {
  OsimImport imported;
  try {
    OsimImportOptions options;
    options.height_m = o.height_m;
    options.match_wrapped_strain = o.match_wrapped_strain;
    options.parametric_implant = o.parametric_implant;
    imported = ImportOsim(o.model, options);
  } catch (const std::exception& e) {
    PrintBadInput("import-osim", e);
    return kExitBadInput;
  }
  try {
    WriteOsimImport(imported, o.out_dir);
  } catch (const std::exception& e) {
    std::cerr << "genu import-osim: " << e.what() << "\n";
    return kExitBadInput;
  }
  for (const std::string& line : imported.unsupported) {
    std::cerr << "genu import-osim: not represented: " << line << "\n";
  }
  const std::filesystem::path dir(o.out_dir);
  std::cout << "genu import-osim: " << imported.model_name << ": " << imported.ligaments.size()
            << " ligament bundles, " << imported.meshes.size() << " meshes, "
            << imported.unsupported.size() << " elements not represented or approximated\n";
  std::cout << "  " << (dir / "subject.toml").string() << "\n";
  if (!imported.implant_toml.empty()) std::cout << "  " << (dir / "implant.toml").string() << "\n";
  std::cout << "  " << (dir / "run.toml").string() << "  (genu simulate "
            << (dir / "run.toml").string() << ")\n  " << (dir / "import_report.txt").string()
            << "\n";
  return kExitOk;
}

}  // namespace

void RegisterImportOsim(CLI::App& app) {
  auto o = std::make_shared<ImportOsimOptions>();
  CLI::App* cmd = app.add_subcommand(
      "import-osim",
      "Build a genu subject, implant and run file from an OpenSim 4 knee model (OpenSim JAM "
      "family): bodies, joint frames at the default pose, Blankevoort ligaments, the knee's "
      "muscles and wrap cylinder, Smith2018 contact meshes; lists what it does not represent");
  cmd->add_option("model", o->model, "the .osim file")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", o->out_dir,
                  "directory for subject.toml, implant.toml, run.toml, import_report.txt, "
                  "meshes/")
      ->required();
  cmd->add_option("--height-m", o->height_m,
                  "subject height (m); default: estimated from the thigh and shank lengths")
      ->check(CLI::Range(1.0, 2.5));
  cmd->add_flag("--match-wrapped-strain", o->match_wrapped_strain,
                "bundles whose path touches a wrap object at the default pose keep that path's "
                "strain (default: its slack length on the straight line)");
  cmd->add_flag("--parametric-implant", o->parametric_implant,
                "import a model without its contact meshes (or whose mesh files are missing) on "
                "genu's default parametric implant instead of refusing it");
  cmd->footer(
      "Example:\n  genu import-osim ../shared/data/gc6-dm/DM.osim -o dm/ && genu check "
      "dm/run.toml\nExit codes: 0 success, 2 bad input (the message names the file, the element "
      "and the rule).");
  cmd->callback([o] { SetExitCode(ImportOsimCommand(*o)); });
}

}  // namespace genu::cli
