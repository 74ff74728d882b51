// `genu calibrate` end to end: a tiny fit writes the result file and the override TOML next
// to it, with a progress line on stderr unless -q; bad input is exit code 2 with one line per
// problem naming file, key, value and rule.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "model/config.h"
#include "tests/calibrate/fixture.h"

namespace genu {
namespace {

struct CommandResult {
  int exit_code = -1;
  std::string output;
};

CommandResult Genu(const std::string& args) {
  CommandResult r;
  FILE* pipe = popen((std::string(GENU_BINARY) + " " + args + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) r.output += buffer;
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::filesystem::path TempDir() { return calib_test::ScratchDir("genu_calibrate_cli"); }

TEST(CalibrateCli, WritesResultAndOverrideToml) {
  const std::filesystem::path dir = TempDir();
  {
    // A few BOBYQA evaluations: the point is the files, not the fit.
    std::ofstream out(dir / "spec.toml");
    out << calib_test::SpecText("bobyqa", 30.0, 20.0, 4);
  }
  const CommandResult r = Genu("calibrate " + (dir / "spec.toml").string() + " -o " +
                               (dir / "fit.h5").string() + " --threads 1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("target mcl_anterior"), std::string::npos) << r.output;
  // The progress line: evaluations, the best cost and its parameters, the time.
  EXPECT_NE(r.output.find("genu calibrate: 1 evaluations (0 replayed), best cost "),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "fit.h5.journal"));
  EXPECT_TRUE(std::filesystem::exists(dir / "fit.h5"));
  ASSERT_TRUE(std::filesystem::exists(dir / "fit.toml"));
  Config layered = Config::Defaults();
  layered.MergeFile((dir / "fit.toml").string());
  EXPECT_GE(layered.Number(calib_test::kMclAnterior), 5.0);
  EXPECT_LE(layered.Number(calib_test::kMclAnterior), 80.0);
  EXPECT_EQ(layered.Number("activity.end_flexion_deg"), 6.0);
  // Quiet: no progress line.
  const CommandResult quiet = Genu("calibrate " + (dir / "spec.toml").string() + " -o " +
                                   (dir / "quiet.h5").string() + " --threads 1 -q");
  EXPECT_EQ(quiet.exit_code, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("best cost"), std::string::npos) << quiet.output;
}

TEST(CalibrateCli, BadInputIsExitTwoWithEveryProblem) {
  const std::filesystem::path dir = TempDir();
  {
    std::ofstream out(dir / "bad.toml");
    out << "[calibrate]\nsolver = \"simplex\"\n";
  }
  const CommandResult r =
      Genu("calibrate " + (dir / "bad.toml").string() + " -o " + (dir / "bad_fit.h5").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("genu calibrate: bad input: " + (dir / "bad.toml").string() +
                          ": calibrate.solver: \"simplex\""),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("calibrate.parameters: at least one parameter"), std::string::npos)
      << r.output;
  // The override file may not overwrite the specification.
  {
    std::ofstream out(dir / "calib.toml");
    out << calib_test::SpecText("bobyqa", 30.0, 20.0, 4);
  }
  const CommandResult overwrite =
      Genu("calibrate " + (dir / "calib.toml").string() + " -o " + (dir / "calib.h5").string());
  EXPECT_EQ(overwrite.exit_code, 2) << overwrite.output;
  EXPECT_NE(overwrite.output.find("would overwrite the specification"), std::string::npos)
      << overwrite.output;
}

}  // namespace
}  // namespace genu
