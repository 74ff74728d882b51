// `genu import-grand-challenge DIR -o OUT_DIR`: a genu subject, mesh implant and run file from a
// Grand Challenge data set (import/grand_challenge.h), e.g. ../shared/data/gc4-jw; the fits, frames
// and bundles are printed and written to OUT_DIR/import_report.txt.
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.h"
#include "cli/run_config.h"
#include "import/grand_challenge.h"

namespace genu::cli {
namespace {

struct ImportGrandChallengeOptions {
  std::string dir, out_dir, subject_file;
  bool relative_paths = false;
  double patellar_ligament_mm = 50.0;
  GrandChallengeOptions subject;
};

// The command line that writes the same files, for their headers.
std::string Command(const ImportGrandChallengeOptions& o) {
  std::ostringstream c;
  c << "genu import-grand-challenge " << o.dir;
  if (!o.subject_file.empty()) c << " --subject-file " << o.subject_file;
  if (!o.out_dir.empty()) c << " -o " << o.out_dir;
  if (o.relative_paths) c << " --relative-paths";
  const GrandChallengeOptions defaults;
  if (o.subject.body_mass_kg != defaults.body_mass_kg) {
    c << " --body-mass-kg " << o.subject.body_mass_kg;
  }
  if (o.subject.height_m != defaults.height_m) c << " --height-m " << o.subject.height_m;
  if (o.subject.name != defaults.name) c << " --name " << o.subject.name;
  if (o.patellar_ligament_mm != 1e3 * defaults.patellar_ligament_length_m) {
    c << " --patellar-ligament-mm " << o.patellar_ligament_mm;
  }
  return c.str();
}

int ImportGrandChallengeCommand(ImportGrandChallengeOptions o) {
  if (o.out_dir.empty() == o.subject_file.empty()) {
    std::cerr << "genu import-grand-challenge: bad input: give either -o OUT_DIR or "
                 "--subject-file FILE\n";
    return kExitBadInput;
  }
  o.subject.patellar_ligament_length_m = 1e-3 * o.patellar_ligament_mm;
  o.subject.command = Command(o);
  if (o.relative_paths) {
    o.subject.paths_relative_to =
        o.subject_file.empty() ? o.out_dir
                               : std::filesystem::path(o.subject_file).parent_path().string();
    if (o.subject.paths_relative_to.empty()) o.subject.paths_relative_to = ".";
  }
  GrandChallengeImport imported;
  try {
    imported = ImportGrandChallenge(o.dir, o.subject);
    if (o.subject_file.empty()) {
      WriteGrandChallengeImport(imported, o.out_dir);
    } else {
      WriteGrandChallengeSubjectFile(imported, o.subject_file);
    }
  } catch (const std::exception& e) {
    PrintBadInput("import-grand-challenge", e);
    return kExitBadInput;
  }
  if (!o.subject_file.empty()) {
    std::cout << imported.report << "genu import-grand-challenge: " << imported.bundles.size()
              << " ligament bundles from the landmarks\n  " << o.subject_file
              << "  (subject and implant)\n";
    return kExitOk;
  }
  const std::filesystem::path dir(o.out_dir);
  std::cout << imported.report << "genu import-grand-challenge: " << imported.bundles.size()
            << " ligament bundles from the landmarks\n  " << (dir / "subject.toml").string()
            << "\n  " << (dir / "implant.toml").string() << "\n  " << (dir / "run.toml").string()
            << "  (genu simulate " << (dir / "run.toml").string() << ")\n  "
            << (dir / "import_report.txt").string() << "\n";
  return kExitOk;
}

}  // namespace

void RegisterImportGrandChallenge(CLI::App& app) {
  auto o = std::make_shared<ImportGrandChallengeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "import-grand-challenge",
      "Build a genu subject, mesh implant and run file from a Grand Challenge data set (subject "
      "JW, 4th competition): the implant's STL surfaces, the ligament landmarks converted from the "
      "CT frame, the rest from the reference subject scaled by height");
  cmd->add_option("dir", o->dir, "the data set's folder (implant/, landmarks/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  CLI::Option* out =
      cmd->add_option("-o,--output", o->out_dir,
                      "directory for subject.toml, implant.toml, run.toml, import_report.txt");
  cmd->add_option("--subject-file", o->subject_file,
                  "instead of -o: write only this file, the subject and implant in one "
                  "configuration (what run.toml holds), e.g. to include from run files")
      ->excludes(out);
  cmd->add_flag("--relative-paths", o->relative_paths,
                "write the data set's STL paths relative to the written files' folder instead "
                "of absolute, so the files work wherever the data sit at the same place "
                "relative to them");
  cmd->add_option("--body-mass-kg", o->subject.body_mass_kg, "body mass (default JW's 66.7 kg)")
      ->check(CLI::Range(20.0, 300.0));
  cmd->add_option("--height-m", o->subject.height_m, "height (default JW's 1.68 m)")
      ->check(CLI::Range(1.0, 2.5));
  cmd->add_option("--name", o->subject.name, "the subject's name (default \"jw\")");
  cmd->add_option("--patellar-ligament-mm", o->patellar_ligament_mm,
                  "the patellar ligament's length at the reference pose, which places the "
                  "patella (default JW's 50 mm)")
      ->check(CLI::Range(20.0, 80.0));
  cmd->footer(
      "Example:\n  genu import-grand-challenge ../shared/data/gc4-jw -o jw/ && genu check "
      "jw/run.toml\n  genu import-grand-challenge ../shared/data/gc4-jw --subject-file "
      "data/validation/jw_subject.toml --relative-paths\nExit codes: 0 success, 2 bad input (the "
      "message names the file and the "
      "rule).");
  cmd->callback([o] { SetExitCode(ImportGrandChallengeCommand(*o)); });
}

}  // namespace genu::cli
