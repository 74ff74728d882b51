// `genu import-grand-challenge DIR -o OUT_DIR`: a genu subject, mesh implant and run file from a
// Grand Challenge data set (import/grand_challenge.h), e.g. ../shared/data/gc4-jw; the fits, frames
// and bundles are printed and written to OUT_DIR/import_report.txt.
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/run_config.h"
#include "import/grand_challenge.h"

namespace genu::cli {
namespace {

struct ImportGrandChallengeOptions {
  std::string dir, out_dir;
  GrandChallengeOptions subject;
};

int ImportGrandChallengeCommand(const ImportGrandChallengeOptions& o) {
  GrandChallengeImport imported;
  try {
    imported = ImportGrandChallenge(o.dir, o.subject);
    WriteGrandChallengeImport(imported, o.out_dir);
  } catch (const std::exception& e) {
    PrintBadInput("import-grand-challenge", e);
    return kExitBadInput;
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
  cmd->add_option("-o,--output", o->out_dir,
                  "directory for subject.toml, implant.toml, run.toml, import_report.txt")
      ->required();
  cmd->add_option("--body-mass-kg", o->subject.body_mass_kg, "body mass (default JW's 66.7 kg)")
      ->check(CLI::Range(20.0, 300.0));
  cmd->add_option("--height-m", o->subject.height_m, "height (default JW's 1.68 m)")
      ->check(CLI::Range(1.0, 2.5));
  cmd->footer(
      "Example:\n  genu import-grand-challenge ../shared/data/gc4-jw -o jw/ && genu check "
      "jw/run.toml\nExit codes: 0 success, 2 bad input (the message names the file and the "
      "rule).");
  cmd->callback([o] { SetExitCode(ImportGrandChallengeCommand(*o)); });
}

}  // namespace genu::cli
