// `genu view` as a user runs it: its help, the page it writes, and bad input (a missing file, a
// file that is not genu's, a run that did not complete, a malformed overlay), each exit 2 with
// the file and the problem named. The page in a browser: tests/cli/view_browser_test.mjs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli/command.h"

namespace {

using genu::test::CommandResult;
using genu::test::ExpectBadInput;
using genu::test::Genu;

// Per process: ctest runs each case as its own process, and they may run at once.
const std::string kDir = "/tmp/genu_view_test_" + std::to_string(getpid());

// A short bend (0 -> 10 deg in 0.6 s), written once.
const std::string& ShortRun() {
  static const std::string path = [] {
    std::filesystem::create_directories(kDir);
    const std::string p = kDir + "/short.h5";
    const CommandResult r = Genu("simulate -q -o " + p +
                                 " --set activity.end_flexion_deg=10 --set activity.duration_s=0.6 "
                                 "--set activity.blend_s=0.2");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return p;
  }();
  return path;
}

bool AssetsBuilt() { return Genu("view " + ShortRun() + " -o " + kDir + "/probe").exit_code == 0; }

TEST(CliView, HelpNamesTheOptions) {
  const CommandResult r = Genu("view --help");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* s : {"Usage:", "--compare", "--overlay", "--serve", "--port", "-o,--output"}) {
    EXPECT_NE(r.output.find(s), std::string::npos) << s << " missing from:\n" << r.output;
  }
}

TEST(CliView, WritesAStaticPageWithItsDataAsAScript) {
  const std::string dir = kDir + "/page";
  std::filesystem::remove_all(dir);
  const CommandResult r = Genu("view " + ShortRun() + " -o " + dir);
  if (r.output.find("were not built") != std::string::npos) GTEST_SKIP() << r.output;
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"index.html", "viewer.js", "viewer.css", "data.js"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  }
  std::ifstream data(dir + "/data.js");
  std::string head(64, '\0');
  data.read(head.data(), 64);
  EXPECT_EQ(head.rfind("window.GENU_VIEW = JSON.parse('{\"format\":\"genu-view-1\"", 0), 0u)
      << head;
  // The page loads its data by a script element, never fetch() (blocked from file://).
  std::stringstream page;
  page << std::ifstream(dir + "/index.html").rdbuf();
  EXPECT_NE(page.str().find("<script src=\"data.js\">"), std::string::npos);
  // The same input writes the same page.
  const CommandResult again = Genu("view " + ShortRun() + " -o " + dir + "_again");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  std::stringstream a, b;
  a << std::ifstream(dir + "/data.js").rdbuf();
  b << std::ifstream(dir + "_again/data.js").rdbuf();
  EXPECT_TRUE(a.str() == b.str()) << "data.js differs between two runs of genu view";
}

TEST(CliViewBadInput, MissingFileIsNamed) {
  ExpectBadInput("view /tmp/genu_view_test_no_such.h5",
                 {"/tmp/genu_view_test_no_such.h5", "no such file"});
}

TEST(CliViewBadInput, AFileThatIsNotGenusIsNamed) {
  if (!AssetsBuilt()) GTEST_SKIP() << "viewer assets not built";
  const std::string foreign = kDir + "/foreign.h5";
  { std::ofstream(foreign) << "not an HDF5 file\n"; }
  ExpectBadInput("view " + foreign, {foreign, "not a genu result file"});
}

TEST(CliViewBadInput, ARunThatDidNotCompleteIsNamedWithItsStatus) {
  if (!AssetsBuilt()) GTEST_SKIP() << "viewer assets not built";
  const std::string failed = kDir + "/failed.h5";
  const CommandResult s =
      Genu("simulate -q -o " + failed + " --set solver.guards.max_wall_time_s=0.1");
  ASSERT_EQ(s.exit_code, 1) << s.output;
  ExpectBadInput("view " + failed + " -o " + kDir + "/failed_view",
                 {failed, "did not complete", "wall_time", "--allow-failed"});
  const CommandResult allowed =
      Genu("view " + failed + " --allow-failed -o " + kDir + "/failed_view");
  EXPECT_EQ(allowed.exit_code, 0) << allowed.output;
}

TEST(CliViewBadInput, AnOverlayColumnThatIsNotThereListsTheColumns) {
  if (!AssetsBuilt()) GTEST_SKIP() << "viewer assets not built";
  const std::string csv = kDir + "/measured.csv";
  { std::ofstream(csv) << "flexion_deg,tf_total_force_N\n0,100\n10,900\n"; }
  ExpectBadInput("view " + ShortRun() + " --overlay " + csv + ":tf_lateral -o " + kDir + "/ov",
                 {csv, "tf_lateral", "tf_total_force_N"});
  ExpectBadInput("view " + ShortRun() + " --overlay " + csv + " -o " + kDir + "/ov",
                 {"--overlay", "FILE.csv:COLUMN"});
  const std::string no_x = kDir + "/no_x.csv";
  { std::ofstream(no_x) << "angle,force\n0,100\n1,200\n"; }
  ExpectBadInput("view " + ShortRun() + " --overlay " + no_x + ":force -o " + kDir + "/ov",
                 {no_x, "flexion_deg, activity_pct or time_s"});
  const CommandResult good =
      Genu("view " + ShortRun() + " --overlay " + csv + ":tf_total_force_N -o " + kDir + "/ov");
  EXPECT_EQ(good.exit_code, 0) << good.output;
}

TEST(CliViewBadInput, AMissingCompareFileIsNamed) {
  if (!AssetsBuilt()) GTEST_SKIP() << "viewer assets not built";
  ExpectBadInput("view " + ShortRun() + " --compare /tmp/genu_view_test_none.h5 -o " + kDir + "/c",
                 {"/tmp/genu_view_test_none.h5", "no such file"});
}

}  // namespace
