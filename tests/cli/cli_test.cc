// Runs the genu binary as a user would and checks its output and exit codes.
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>

#include "results/run_file.h"
#include "tests/cli/command.h"
#include "tests/shared_data.h"
#include "tests/short_bend.h"

#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using genu::test::CommandResult;
using genu::test::ExpectBadInput;
using genu::test::Genu;
using genu::test::Shell;

// `genu outcomes FILE` without its wall-time lines (the one outcome that is a measurement).
std::string OutcomesWithoutWallTime(const std::string& file) {
  const CommandResult o = Genu("outcomes " + file);
  EXPECT_EQ(o.exit_code, 0) << o.output;
  std::istringstream in(o.output);
  std::string line, kept;
  while (std::getline(in, line)) {
    if (line.find("wall_time") == std::string::npos) kept += line + "\n";
  }
  return kept;
}

// A short bend (0 -> 10 deg in 0.6 s) for the tests that need a result file.
const std::string kShortRun =
    " --set activity.end_flexion_deg=10 --set activity.duration_s=0.6 --set activity.blend_s=0.2";

TEST(Cli, VersionPrintsVersionAndCommit) {
  const CommandResult r = Genu("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("genu 0.1.0 (commit "), std::string::npos) << r.output;
}

TEST(Cli, InfoListsDependenciesAndSubcommands) {
  const CommandResult r = Genu("info");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* s : {"Eigen", "HDF5", "oneTBB", "Ceres", "NLopt", "toml++", "CLI11", "info"}) {
    EXPECT_NE(r.output.find(s), std::string::npos) << s << " missing from:\n" << r.output;
  }
}

TEST(Cli, EverySubcommandHasHelp) {
  const CommandResult root = Genu("--help");
  EXPECT_EQ(root.exit_code, 0);
  EXPECT_NE(root.output.find("Exit codes"), std::string::npos) << root.output;
  for (const char* sub :
       {"simulate", "config", "check", "outcomes", "report", "export-geometry", "import-osim",
        "import-grand-challenge", "sweep", "merge", "summarize", "inverse", "view", "info"}) {
    EXPECT_NE(root.output.find(sub), std::string::npos) << sub;
    const CommandResult r = Genu(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.output.find("Usage:"), std::string::npos) << sub << ":\n" << r.output;
  }
}

TEST(Cli, UnknownSubcommandIsBadInput) {
  const CommandResult r = Genu("frobnicate");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace

namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/genu_cli_test_" + name;
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return path;
}

TEST(CliBadInput, MalformedTomlNamesFileAndLine) {
  ExpectBadInput("check " + WriteTemp("malformed.toml", "[implant\nx = 1\n"),
                 {"malformed.toml:1", "malformed TOML"});
}

// Every problem in one pass: a placement key (read before the geometry is built) and an
// activity key, each with its value and rule.
TEST(CliBadInput, CheckListsAWrongSlopeAndAWrongHipMomentTogether) {
  ExpectBadInput(
      "check " + WriteTemp("empty_check.toml", "") +
          " --set implant.placement.tibial_slope_deg=45 --set 'activity.hip_moment=\"bogus\"'",
      {"implant.placement.tibial_slope_deg = 45", "activity.hip_moment = 'bogus'"});
}

// One key explained: its value and source, its unit, the range the builder checks and the sign
// convention its data file states.
TEST(Cli, ConfigExplainsAKeysUnitRangeAndSign) {
  const CommandResult r = Genu("config --explain implant.placement.femoral_rotation_deg");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* s : {"value    0  (set by data/implants/pcr.toml)", "unit     deg",
                        "range    [-20, 20]", "+ = external"}) {
    EXPECT_NE(r.output.find(s), std::string::npos) << s << " missing from:\n" << r.output;
  }
  // The range follows the builder's check, whatever the key's value.
  const CommandResult m =
      Genu("config --explain subject.body_mass_kg --set subject.body_mass_kg=70");
  EXPECT_NE(m.output.find("value    70  (set by --set)"), std::string::npos) << m.output;
  EXPECT_NE(m.output.find("range    [20, 300]"), std::string::npos) << m.output;
  ExpectBadInput("config --explain implant.placement.nope",
                 {"--explain implant.placement.nope", "no such key"});
}

TEST(CliBadInput, UnknownKeyListsValidKeys) {
  ExpectBadInput("check " + WriteTemp("unknown.toml", "[implant.femur]\ndistal_radius = 40\n"),
                 {"unknown key implant.femur.distal_radius", "distal_radius_mm"});
}

TEST(CliBadInput, WrongTypeNamesTheExpectedKind) {
  ExpectBadInput(
      "check " + WriteTemp("type.toml", "[implant.femur]\ndistal_radius_mm = \"large\"\n"),
      {"implant.femur.distal_radius_mm", "expected a number"});
}

TEST(CliBadInput, NegativeStiffnessNamesTheRule) {
  ExpectBadInput(
      "check --set subject.ligaments.mcl_deep.stiffness_N_per_mm=-5 " + WriteTemp("empty.toml", ""),
      {"subject.ligaments.mcl_deep.stiffness_N_per_mm", "-5", "must lie in"});
}

TEST(CliBadInput, NonFiniteNumberIsRefused) {
  ExpectBadInput(
      "check --set implant.placement.tibial_slope_deg=nan " + WriteTemp("empty.toml", ""),
      {"implant.placement.tibial_slope_deg", "finite"});
}

TEST(CliBadInput, UnknownBodyListsTheBodies) {
  ExpectBadInput(
      "check --set subject.ligaments.lcl.origin_body=fibula " + WriteTemp("empty.toml", ""),
      {"subject.ligaments.lcl.origin_body", "fibula", "valid: foot, tibia"});
}

TEST(CliBadInput, UnsupportedImplantFamilyIsRefused) {
  ExpectBadInput("check --set implant.type=xyz " + WriteTemp("empty.toml", ""),
                 {"implant.type = \"xyz\": unknown type", "pcr", "ps", "medial_pivot", "mesh"});
}

TEST(CliBadInput, CamPostSettingOnAPcrImplantIsRefused) {
  ExpectBadInput(
      "check " + WriteTemp("campost.toml", "[implant.cam_post]\npost_height_mm = 12.0\n"),
      {"campost.toml", "unknown key implant.cam_post.post_height_mm",
       "valid keys in implant for implant.type = 'pcr'", "placement"});
}

TEST(CliBadInput, EveryProblemOfAFileIsReportedOnItsOwnLine) {
  const std::string file = WriteTemp("several.toml",
                                     "[implant.femur]\ndistal_radius = 40\n"
                                     "[implant.placement]\ntibial_slope_deg = \"steep\"\n"
                                     "[subject.ligaments.lcl]\nstiffness_N_per_mm = -1.0\n");
  const CommandResult r = Genu("check " + file + " --set solver.integrator=euler");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("genu check: bad input: " + file + ": unknown key"), std::string::npos)
      << r.output;
  for (const char* m :
       {"unknown key implant.femur.distal_radius", "implant.placement.tibial_slope_deg",
        "subject.ligaments.lcl.stiffness_N_per_mm = -1: must lie in", "solver.integrator"}) {
    EXPECT_NE(r.output.find(m), std::string::npos) << m << " missing:\n" << r.output;
  }
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 4) << r.output;
}

TEST(Cli, ConfigFilesLayerInOrder) {
  const std::string base = WriteTemp("base.toml", "[implant.placement]\ntibial_slope_deg = 3.0\n");
  const std::string over = WriteTemp("over.toml", "[implant.placement]\ntibial_slope_deg = 5.0\n");
  const CommandResult r = Genu("config " + base + " " + over);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tibial_slope_deg = 5  # deg, set by " + over), std::string::npos)
      << r.output;
  const CommandResult c = Genu("check " + base + " " + over);
  EXPECT_EQ(c.exit_code, 0) << c.output;
  EXPECT_NE(c.output.find(base + " + " + over + " is valid"), std::string::npos) << c.output;
}

TEST(Cli, AFileIncludesOthersBeforeItsOwnKeys) {
  const std::string base =
      WriteTemp("included_base.toml", "[implant.placement]\ntibial_slope_deg = 3.0\n");
  const std::string run = WriteTemp("including_run.toml",
                                    "include = [\"genu_cli_test_included_base.toml\"]\n"
                                    "[implant.placement]\ntibial_varus_deg = 1.0\n");
  const CommandResult r = Genu("config " + run);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tibial_slope_deg = 3  # deg, set by " + base), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("tibial_varus_deg = 1  # deg, set by " + run), std::string::npos)
      << r.output;
  EXPECT_EQ(Genu("check " + run).exit_code, 0);
  const std::string missing =
      WriteTemp("including_missing.toml", "include = [\"genu_cli_test_no_such.toml\"]\n");
  ExpectBadInput("check " + missing,
                 {missing + ": include = [\"genu_cli_test_no_such.toml\"]", "no such file"});
}

// Sweeps and calibrations read their base through the same merge, includes and all.
TEST(CliBadInput, ASweepOrCalibrationBaseWithAMissingIncludeIsBadInput) {
  const std::string base = WriteTemp("base_with_missing_include.toml",
                                     "include = [\"genu_cli_test_no_such_base.toml\"]\n");
  const std::string sweep = WriteTemp("sweep_on_include.toml",
                                      "[sweep]\nname = \"t\"\nbase = "
                                      "\"genu_cli_test_base_with_missing_include.toml\"\n"
                                      "design = \"list\"\n"
                                      "[sweep.factors.\"implant.placement.tibial_slope_deg\"]\n"
                                      "values = [3.0]\n");
  const std::string calib = WriteTemp(
      "calib_on_include.toml",
      "[calibrate]\nbase = \"genu_cli_test_base_with_missing_include.toml\"\n"
      "max_evaluations = 1\n[calibrate.parameters.\"implant.placement.tibial_slope_deg\"]\n"
      "lower = 0.0\nupper = 8.0\nstart = 3.0\n[calibrate.targets.tf]\nchannel = "
      "\"tf_total_force_N\"\nactivity_pct = [0.0, 50.0]\nvalues = [1.0, 2.0]\n");
  const std::string rule = base + ": include = [\"genu_cli_test_no_such_base.toml\"]";
  ExpectBadInput("sweep " + sweep + " -o /tmp/genu_cli_test_sweep_on_include.h5",
                 {rule, "no such file"});
  ExpectBadInput("calibrate " + calib + " -o /tmp/genu_cli_test_calib_on_include_fit.h5",
                 {rule, "no such file"});
}

TEST(CliBadInput, UnknownIntegratorListsTheValidOnes) {
  ExpectBadInput("check --set solver.integrator=euler " + WriteTemp("empty.toml", ""),
                 {"solver.integrator", "euler", "rosenbrock2, dormand_prince45"});
}

// A mesh implant whose femoral component file is `femur` (the other files need not exist:
// the femur is read first).
std::string MeshImplantConfig(const std::string& name, const std::string& femur) {
  return WriteTemp(name,
                   "[implant]\ntype = \"mesh\"\n[implant.femur]\nstl_file = \"" + femur +
                       "\"\n[implant.insert]\nlateral_stl_file = \"l.stl\"\n"
                       "medial_stl_file = \"m.stl\"\n[implant.patella]\nstl_file = \"p.stl\"\n");
}

TEST(CliBadInput, MissingStlNamesTheKeyAndTheFile) {
  const std::string config = MeshImplantConfig("missing_stl.toml", "no_such_femur.stl");
  for (const char* command : {"check ", "simulate -o /tmp/genu_cli_test_missing_stl.h5 "}) {
    ExpectBadInput(command + config, {"missing_stl.toml", "implant.femur.stl_file",
                                      "/tmp/no_such_femur.stl", "cannot read"});
  }
}

TEST(CliBadInput, CorruptStlNamesTheKeyAndTheFile) {
  // 84 + 50 n bytes are expected for the n = 2 triangles the header announces; 100 are there.
  std::string bytes(100, '\0');
  bytes[80] = 2;
  const std::string stl = "/tmp/genu_cli_test_corrupt.stl";
  FILE* f = std::fopen(stl.c_str(), "wb");
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  const std::string config = MeshImplantConfig("corrupt_stl.toml", "genu_cli_test_corrupt.stl");
  for (const char* command : {"check ", "simulate -o /tmp/genu_cli_test_corrupt_stl.h5 "}) {
    ExpectBadInput(command + config,
                   {"implant.femur.stl_file", stl, "truncated or corrupt binary STL", "184"});
  }
}

TEST(CliBadInput, MissingConfigFileIsNamed) {
  ExpectBadInput("check /nonexistent/genu.toml", {"/nonexistent/genu.toml", "cannot read"});
}

TEST(CliBadInput, UnwritableOutputIsRefusedBeforeRunning) {
  ExpectBadInput("simulate -o /nonexistent/dir/out.h5", {"/nonexistent/dir/out.h5"});
}

TEST(CliBadInput, MalformedSetIsRefused) {
  ExpectBadInput("check --set implant.placement.tibial_slope_deg " + WriteTemp("empty.toml", ""),
                 {"PATH=VALUE"});
}

TEST(Cli, ConfigPrintsEveryKeyWithUnitsAndOverrides) {
  const CommandResult r = Genu("config --set implant.placement.tibial_slope_deg=4");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tibial_slope_deg = 4  # deg, set by --set, default 6"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("stiffness_N_per_mm = 72.2  # N/mm"), std::string::npos);
  // Compound units: the longest suffix of the key's name that states one.
  EXPECT_NE(r.output.find("kd_N_s_per_deg = 3  # N s/deg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("kacc_N_s2_per_deg = 0.03  # N s^2/deg"), std::string::npos);
  EXPECT_NE(r.output.find("ki_N_per_deg_s = 0  # N/(deg s)"), std::string::npos);
}

TEST(Cli, ConfigPrintsKeysOfANonDefaultTemplate) {
  // activity.start_s exists only in the measured activity's template.
  const CommandResult r = Genu("config " + WriteTemp("measured.toml",
                                                     "[activity]\ntype = \"measured\"\n"
                                                     "start_s = 1.5\n"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("start_s = 1.5  # s, set by /tmp/genu_cli_test_measured.toml\n"),
            std::string::npos)
      << r.output;
}

// A short run written to HDF5, read back by genu and by h5py.
TEST(Cli, ShortSimulationRoundTripsThroughHdf5) {
  const std::string out = "/tmp/genu_cli_test_short.h5";
  const CommandResult r = Genu("simulate -q -o " + out + kShortRun);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const CommandResult o = Genu("outcomes --json " + out);
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("\"status\": \"completed\""), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("\"max_flexion_deg\""), std::string::npos) << o.output;
  if (std::string(GENU_PYTHON).empty()) GTEST_SKIP() << "no python3";
  const std::string script =
      "import sys, h5py\n"
      "f = h5py.File(sys.argv[1], 'r')\n"
      "d = f['runs/000000/channels/flexion_deg']\n"
      "print('units', d.attrs['units'])\n"
      "print('last', repr(float(d[-1])))\n"
      "t = f['runs/000000/outcome_table'][:]\n"
      "names = [n.decode() if isinstance(n, bytes) else n for n in t['name']]\n"
      "print('table', len(t), names[1], float(t['value'][1]))\n";
  const std::string py = WriteTemp("read.py", script);
  const CommandResult p = Shell(std::string(GENU_PYTHON) + " " + py + " " + out);
  if (p.output.find("No module named 'h5py'") != std::string::npos) GTEST_SKIP() << "no h5py";
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_NE(p.output.find("units deg"), std::string::npos) << p.output;
  EXPECT_NE(p.output.find("table "), std::string::npos) << p.output;
  EXPECT_NE(p.output.find(" max_flexion_deg "), std::string::npos) << p.output;
  // h5py reads exactly what genu's own reader reads (repr prints round-trip precision).
  const size_t at = p.output.find("last ");
  ASSERT_NE(at, std::string::npos);
  const double last = std::stod(p.output.substr(at + 5));
  const genu::RunRecord run = genu::ReadRun(out, "000000");
  ASSERT_NE(run.Find("flexion_deg"), nullptr);
  EXPECT_EQ(last, run.Find("flexion_deg")->values.back());
  EXPECT_GT(last, 5.0);
}

}  // namespace

namespace {

// Drops the "  # unit, set by ..." notes of `genu config` output.
std::string WithoutNotes(const std::string& text) {
  std::string out, line;
  std::istringstream in(text);
  while (std::getline(in, line)) out += line.substr(0, line.find("  #")) + "\n";
  return out;
}

// A run that a guard ends exits 1 (abnormal), says why, and still writes its results: the
// outcomes of the file give its status.
TEST(Cli, AGuardedRunExitsOneAndKeepsWhatItComputed) {
  const std::string out = "/tmp/genu_cli_test_guarded.h5";
  std::remove(out.c_str());
  const CommandResult r =
      Genu("simulate -q -o " + out + " --set solver.guards.max_wall_time_s=0.1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const CommandResult o = Genu("outcomes --json " + out);
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("\"status\": \"wall_time\""), std::string::npos) << o.output;
}

// genu report end to end: two result files give the overlaid plots, the channels' CSV and an
// index; a file that is not a genu result is bad input, named.
TEST(Cli, ReportWritesPlotsCsvAndIndexAndRefusesAForeignFile) {
  const std::string a = "/tmp/genu_cli_report_a.h5", b = "/tmp/genu_cli_report_b.h5";
  const std::string dir = "/tmp/genu_cli_report";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(Genu("simulate -q -o " + a + kShortRun).exit_code, 0);
  ASSERT_EQ(Genu("simulate -q -o " + b + kShortRun + " --set implant.placement.tibial_slope_deg=3")
                .exit_code,
            0);
  const CommandResult r = Genu("report " + a + " " + b + " -o " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir + "/index.html"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/channels_0.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/channels_1.csv"));
  int plots = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    plots += e.path().extension() == ".png" ? 1 : 0;
  }
  EXPECT_GT(plots, 3);
  // The CSV holds the run's values: its first data row starts at time 0.
  std::ifstream csv(dir + "/channels_0.csv");
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  EXPECT_EQ(header.rfind("time_s", 0), 0u) << header;
  EXPECT_EQ(first.rfind("0", 0), 0u) << first;
  const std::string foreign = "/tmp/genu_cli_report_foreign.h5";
  { std::ofstream(foreign) << "not an HDF5 file\n"; }
  const CommandResult bad = Genu("report " + foreign + " -o " + dir + "_bad");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find(foreign), std::string::npos) << bad.output;
}

// genu sweep --shard I/N and genu merge end to end: two shards of a four-variant sweep, merged,
// hold the same outcomes as the sweep run whole (wall times aside); a file that is not a sweep
// file is bad input, named.
TEST(Cli, ShardsMergeIntoTheWholeSweep) {
  const std::string dir = "/tmp/genu_cli_merge";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/sweep.toml") << R"([sweep]
name = "merge"
design = "full_factorial"
output = "outcomes"
)" << genu::test::kShortBendSweepSet << R"([sweep.factors."implant.placement.tibial_slope_deg"]
values = [2.0, 6.0]
[sweep.factors."implant.placement.femoral_rotation_deg"]
values = [-3.0, 3.0]
)";
  const std::string spec = dir + "/sweep.toml";
  ASSERT_EQ(Genu("sweep -q " + spec + " -o " + dir + "/whole.h5").exit_code, 0);
  ASSERT_EQ(Genu("sweep -q " + spec + " --shard 0/2 -o " + dir + "/p0.h5").exit_code, 0);
  ASSERT_EQ(Genu("sweep -q " + spec + " --shard 1/2 -o " + dir + "/p1.h5").exit_code, 0);
  const CommandResult m =
      Genu("merge " + dir + "/p0.h5 " + dir + "/p1.h5 -o " + dir + "/merged.h5");
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const std::string whole = OutcomesWithoutWallTime(dir + "/whole.h5"),
                    merged = OutcomesWithoutWallTime(dir + "/merged.h5");
  EXPECT_FALSE(whole.empty());
  EXPECT_EQ(merged, whole);
  const CommandResult bad = Genu("merge " + spec + " -o " + dir + "/bad.h5");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find(spec), std::string::npos) << bad.output;
}

TEST(Cli, ConfigRoundTripsLosslesslyThroughTheResultFile) {
  const std::string sets =
      " --set activity.end_flexion_deg=8 --set activity.duration_s=0.4 --set "
      "activity.blend_s=0.1 --set implant.placement.tibial_slope_deg=4.25";
  const std::string out = "/tmp/genu_cli_test_roundtrip.h5";
  ASSERT_EQ(Genu("simulate -q -o " + out + sets).exit_code, 0);
  const genu::RunRecord run = genu::ReadRun(out, "000000");
  EXPECT_EQ(run.config_hash, genu::Fnv1a64(run.config_toml));
  const std::string stored = WriteTemp("stored.toml", run.config_toml);
  const CommandResult direct = Genu("config" + sets);
  const CommandResult from_file = Genu("config " + stored);
  ASSERT_EQ(direct.exit_code, 0);
  ASSERT_EQ(from_file.exit_code, 0) << from_file.output;
  EXPECT_EQ(WithoutNotes(from_file.output), WithoutNotes(direct.output));
  EXPECT_NE(from_file.output.find("tibial_slope_deg = 4.25"), std::string::npos);
}

}  // namespace

namespace {

// Reads a binary STL: the triangle count and every vertex (mm).
std::vector<std::array<float, 3>> StlVertices(const std::string& path, uint32_t* count) {
  std::ifstream in(path, std::ios::binary);
  char header[80];
  in.read(header, 80);
  in.read(reinterpret_cast<char*>(count), 4);
  std::vector<std::array<float, 3>> vertices;
  for (uint32_t t = 0; t < *count && in; ++t) {
    float f[12];
    in.read(reinterpret_cast<char*>(f), 48);
    char attribute[2];
    in.read(attribute, 2);
    for (int v = 1; v < 4; ++v) vertices.push_back({f[3 * v], f[3 * v + 1], f[3 * v + 2]});
  }
  return vertices;
}

TEST(Cli, ExportGeometryWritesPosedStlAndTransforms) {
  const std::string out = "/tmp/genu_cli_test_geometry.h5";
  ASSERT_EQ(Genu("simulate -q -o " + out +
                 " --set activity.end_flexion_deg=30 --set activity.duration_s=1.0 --set "
                 "activity.blend_s=0.3")
                .exit_code,
            0);
  const std::string dir = "/tmp/genu_cli_test_geometry";
  const CommandResult r = Genu("export-geometry " + out + " --time 1.0 -o " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The lateral condyle sits on the lateral plateau: their lowest and highest points meet
  // within a millimetre, and the condyle is lateral (+z) of the medial one.
  uint32_t n_condyle = 0, n_plateau = 0, n_medial = 0;
  const auto condyle = StlVertices(dir + "/femur_tf_lateral.stl", &n_condyle);
  const auto plateau = StlVertices(dir + "/insert_tf_lateral.stl", &n_plateau);
  const auto medial = StlVertices(dir + "/femur_tf_medial.stl", &n_medial);
  ASSERT_GT(n_condyle, 500u);
  ASSERT_GT(n_plateau, 500u);
  ASSERT_GT(n_medial, 500u);
  float condyle_min_y = 1e9f, plateau_max_y = -1e9f, lateral_z = 0, medial_z = 0;
  for (const auto& v : condyle) condyle_min_y = std::min(condyle_min_y, v[1]);
  for (const auto& v : plateau) plateau_max_y = std::max(plateau_max_y, v[1]);
  for (const auto& v : condyle) lateral_z += v[2] / condyle.size();
  for (const auto& v : medial) medial_z += v[2] / medial.size();
  EXPECT_GT(lateral_z, medial_z + 30.0f);
  EXPECT_LT(condyle_min_y, plateau_max_y + 1.0f);
  std::ifstream json(dir + "/transforms.json");
  std::stringstream text;
  text << json.rdbuf();
  EXPECT_NE(text.str().find("\"femur\": [["), std::string::npos) << text.str();
  // A missing result file is bad input.
  EXPECT_EQ(Genu("export-geometry /nonexistent.h5 --time 0 -o " + dir).exit_code, 2);
}

}  // namespace

namespace {

// genu import-osim on the DM model of the 6th Grand Challenge (shared data), end to end.
TEST(CliImportOsim, WritesSubjectImplantRunFileAndListsWhatItDoesNotRepresent) {
  const std::string model = genu::test::SharedData() + "/gc6-dm/DM.osim";
  if (std::FILE* f = std::fopen(model.c_str(), "r")) {
    std::fclose(f);
  } else {
    GTEST_SKIP() << model << " is absent";
  }
  const std::string dir = "/tmp/genu_cli_test_import_osim";
  const CommandResult r = Genu("import-osim " + model + " -o " + dir);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("DM: 149 ligament bundles"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not represented: body femur_l"), std::string::npos) << r.output;
  for (const char* f : {"/subject.toml", "/implant.toml", "/run.toml", "/import_report.txt",
                        "/meshes/femoral_component.stl"}) {
    std::ifstream in(dir + f);
    EXPECT_TRUE(in.good()) << dir << f;
  }
  // The subject alone over the default implant, and the run file with the imported mesh
  // implant, are valid configurations.
  for (const char* f : {"/subject.toml", "/run.toml"}) {
    const CommandResult check = Genu("check " + dir + f);
    EXPECT_EQ(check.exit_code, 0) << f << ": " << check.output;
  }
}

TEST(CliImportOsim, MatchWrappedStrainKeepsTheWrappedPathsStrain) {
  const std::string model = genu::test::SharedData() + "/gc6-dm/DM.osim";
  if (std::FILE* f = std::fopen(model.c_str(), "r")) {
    std::fclose(f);
  } else {
    GTEST_SKIP() << model << " is absent";
  }
  const std::string dir = "/tmp/genu_cli_test_import_osim_strain";
  const CommandResult r = Genu("import-osim " + model + " -o " + dir + " --match-wrapped-strain");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("MCLs1: wrap objects not modelled, straight line: Med_Lig_r (in contact"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("genu's bundle keeps that strain"), std::string::npos) << r.output;
  std::ifstream in(dir + "/import_report.txt");
  std::stringstream report;
  report << in.rdbuf();
  EXPECT_NE(report.str().find("kept by genu's straight bundle"), std::string::npos);
}

TEST(CliImportOsim, MissingOrMalformedModelIsBadInput) {
  EXPECT_EQ(Genu("import-osim /nonexistent.osim -o /tmp/genu_cli_test_x").exit_code, 2);
  const std::string path = WriteTemp("broken.osim", "<OpenSimDocument><Model name=\"x\">");
  const CommandResult r = Genu("import-osim " + path + " -o /tmp/genu_cli_test_broken");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("genu import-osim: bad input: " + path + ": malformed XML"),
            std::string::npos)
      << r.output;
}

// genu import-grand-challenge on subject JW of the 4th Grand Challenge (shared data), end to end.
TEST(CliImportGrandChallenge, WritesSubjectImplantAndARunFileThatChecks) {
  const std::string data = genu::test::SharedData() + "/gc4-jw";
  if (std::FILE* f = std::fopen((data + "/landmarks/tibia_ligaments.pp").c_str(), "r")) {
    std::fclose(f);
  } else {
    GTEST_SKIP() << data << " is absent";
  }
  const std::string dir = "/tmp/genu_cli_test_import_gc";
  const CommandResult r = Genu("import-grand-challenge " + data + " -o " + dir);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("15 ligament bundles from the landmarks"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("trochlea fit (degree 10): RMS"), std::string::npos) << r.output;
  const CommandResult check = Genu("check " + dir + "/run.toml");
  EXPECT_EQ(check.exit_code, 0) << check.output;
  // check reports the mesh implant's fits.
  EXPECT_NE(check.output.find("lateral plateau fit (degree 8): RMS"), std::string::npos)
      << check.output;
}

TEST(CliImportGrandChallenge, MissingDataSetIsBadInput) {
  const CommandResult r = Genu("import-grand-challenge /tmp -o /tmp/genu_cli_test_gc_x");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/tmp/implant/contact/femoral_component.stl: missing"), std::string::npos)
      << r.output;
}

}  // namespace

namespace {

// Splits a CSV file into its header and rows of numbers.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int Column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};
Csv ReadCsv(const std::string& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream ss(l);
    std::string cell;
    while (std::getline(ss, cell, ',')) out.push_back(cell);
    return out;
  };
  if (std::getline(in, line)) csv.header = split(line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (const std::string& cell : split(line)) row.push_back(std::stod(cell));
    csv.rows.push_back(row);
  }
  return csv;
}

TEST(CliInverse, ResultFileGivesTheInverseForcesPerSample) {
  const std::string run = "/tmp/genu_cli_test_inverse.h5";
  const CommandResult r = Genu("simulate -q -o " + run +
                               " --set activity.end_flexion_deg=30 --set activity.duration_s=1.2 "
                               "--set activity.blend_s=0.3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv_path = "/tmp/genu_cli_test_inverse.csv";
  const CommandResult inv = Genu("inverse " + run + " -o " + csv_path);
  ASSERT_EQ(inv.exit_code, 0) << inv.output;
  const Csv csv = ReadCsv(csv_path);
  const genu::RunRecord rec = genu::ReadRun(run, "000000");
  ASSERT_EQ(csv.rows.size(), rec.Find("time_s")->values.size());
  for (const char* column :
       {"time_s", "activity_pct", "flexion_deg", "quadriceps_force_N", "patellar_ligament_force_N",
        "patellofemoral_force_N", "tibiofemoral_force_N", "hip_force_N", "hip_force_x_N",
        "hip_force_y_N", "forward_tf_total_force_N", "forward_quadriceps_force_N"}) {
    EXPECT_GE(csv.Column(column), 0) << column << " missing from the CSV header";
  }
  // The forward run's own knee load gives back its tibiofemoral and quadriceps forces
  // (engine tests check 5 % over a longer bend; here 5 % of the peak).
  const int tf = csv.Column("tibiofemoral_force_N"),
            tf_fwd = csv.Column("forward_tf_total_force_N");
  const int fq = csv.Column("quadriceps_force_N"),
            fq_fwd = csv.Column("forward_quadriceps_force_N");
  double tf_peak = 0.0, fq_peak = 0.0;
  for (const auto& row : csv.rows) {
    tf_peak = std::max(tf_peak, row[tf_fwd]);
    fq_peak = std::max(fq_peak, row[fq_fwd]);
  }
  for (const auto& row : csv.rows) {
    EXPECT_NEAR(row[tf], row[tf_fwd], 0.05 * tf_peak) << "at t = " << row[0];
    EXPECT_NEAR(row[fq], row[fq_fwd], 0.05 * fq_peak) << "at t = " << row[0];
  }
  // To standard output without -o.
  const CommandResult to_stdout = Genu("inverse " + run);
  EXPECT_EQ(to_stdout.exit_code, 0);
  EXPECT_EQ(to_stdout.output.rfind("time_s,activity_pct,flexion_deg,quadriceps_force_N", 0), 0u)
      << to_stdout.output.substr(0, 200);
}

TEST(CliInverse, RunFileIsPosedAndSolvedAtEveryOutputTime) {
  const std::string csv_path = "/tmp/genu_cli_test_inverse_run.csv";
  const CommandResult inv =
      Genu("inverse " + WriteTemp("inverse_run.toml", "[activity]\nend_flexion_deg = 40.0\n") +
           " --set activity.duration_s=1.0 --set activity.blend_s=0.2 --set "
           "solver.output_interval_s=0.1 -o " +
           csv_path);
  ASSERT_EQ(inv.exit_code, 0) << inv.output;
  const Csv csv = ReadCsv(csv_path);
  ASSERT_EQ(csv.rows.size(), 11u);
  const int flexion = csv.Column("flexion_deg"), fq = csv.Column("quadriceps_force_N");
  const int settled = csv.Column("settled");
  ASSERT_GE(settled, 0);
  EXPECT_GE(csv.Column("knee_external_flexion_moment_N_m"), 0);
  EXPECT_NEAR(csv.rows.back()[flexion], 40.0, 1e-6);
  // Bending needs more quadriceps.
  EXPECT_GT(csv.rows.back()[fq], 2.0 * csv.rows.front()[fq]);
}

TEST(CliBadInput, InverseOfABadRunFileNamesTheKey) {
  ExpectBadInput("inverse " + WriteTemp("inverse_bad.toml", "[activity]\nend_flexion = 40.0\n"),
                 {"unknown key activity.end_flexion"});
}

TEST(CliBadInput, InverseOfAMissingFileNamesIt) {
  ExpectBadInput("inverse /tmp/genu_cli_test_no_such_run.h5",
                 {"/tmp/genu_cli_test_no_such_run.h5", "no such file"});
}

TEST(CliBadInput, InverseOfAFileThatIsNotAResultNamesIt) {
  ExpectBadInput("inverse " + WriteTemp("not_a_result.h5", "time_s,flexion_deg\n0,0\n"),
                 {"not_a_result.h5", "not a genu result file"});
}

TEST(CliBadInput, InverseOfAResultWithoutItsChannelsNamesThem) {
  // A result file written before the inverse's channels existed: a few channels only.
  genu::SimulationResult result;
  result.channels = {{"time_s", "s", "simulation time", {0.0, 0.01}},
                     {"flexion_deg", "deg", "knee flexion", {0.0, 0.5}}};
  const std::string path = "/tmp/genu_cli_test_inverse_old.h5";
  genu::WriteSingleRun(path, result, genu::Config::Defaults(),
                       genu::CurrentProvenance(genu::UtcNow()));
  ExpectBadInput("inverse " + path,
                 {path, "missing", "sagittal_knee_centre_x_mm", "sagittal_tf_contact_x_mm"});
  ExpectBadInput("inverse " + path + " --run 000007", {"--run 000007", "no such run", "000000"});
}

TEST(CliBadInput, InverseGroundUpWithoutAGroundReactionIsRefused) {
  const std::string run = "/tmp/genu_cli_test_inverse_weights.h5";  // loaded by the weights
  const CommandResult r = Genu("simulate -q -o " + run +
                               " --set activity.end_flexion_deg=5 --set activity.duration_s=0.3 "
                               "--set activity.blend_s=0.1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ExpectBadInput("inverse " + run + " --knee-load ground_up",
                 {"--knee-load ground_up", "ground reaction", "sagittal_external_ground_up"});
  ExpectBadInput("inverse " + run + " --knee-load sideways", {"--knee-load"});
}

}  // namespace

// Unclear inputs get messages that name what is wrong, and an output never destroys an input.
namespace {

// A one-variant sweep of the short bend (outcomes only), run once per process (ctest runs the
// tests as concurrent processes: each has its own folder).
const std::string& SmallSweepFile() {
  static const std::string path = [] {
    const std::string dir = "/tmp/genu_cli_reliability_" + std::to_string(::getpid());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    std::ofstream(dir + "/sweep.toml") << R"([sweep]
name = "one"
design = "list"
output = "outcomes"
)" << genu::test::kShortBendSweepSet << R"([sweep.factors."implant.placement.tibial_slope_deg"]
values = [3.0]
)";
    const CommandResult r = Genu("sweep -q " + dir + "/sweep.toml -o " + dir + "/one.h5");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return dir + "/one.h5";
  }();
  return path;
}

TEST(CliBadInput, SetWithAWordForANumberNamesTheKey) {
  ExpectBadInput(
      "simulate -o /tmp/genu_cli_test_set.h5 --set implant.placement.tibial_slope_deg=abc",
      {"--set implant.placement.tibial_slope_deg=abc",
       "\"abc\" is not a value for implant.placement.tibial_slope_deg"});
}

TEST(CliBadInput, SetWithoutAValueNamesTheKey) {
  ExpectBadInput("simulate -o /tmp/genu_cli_test_set.h5 --set implant.placement.tibial_slope_deg=",
                 {"no value after '=' for implant.placement.tibial_slope_deg"});
}

TEST(CliBadInput, ADirectoryAsTheConfigurationIsADirectory) {
  const std::string dir = "/tmp/genu_cli_test_config_dir";
  std::filesystem::create_directories(dir);
  ExpectBadInput("check " + dir, {dir + ": is a directory"});
  ExpectBadInput("simulate " + dir + " -o /tmp/genu_cli_test_dir.h5", {dir + ": is a directory"});
  ExpectBadInput("sweep " + dir + " -o /tmp/genu_cli_test_dir.h5",
                 {dir + ": is a directory, not a sweep specification"});
  ExpectBadInput("calibrate " + dir + " -o /tmp/genu_cli_test_dir.h5",
                 {dir + ": is a directory, not a calibration specification"});
}

TEST(CliBadInput, SimulateOntoItsConfigurationIsRefusedAndLeavesIt) {
  const std::string text = "[implant.placement]\ntibial_slope_deg = 4.0\n";
  const std::string config = WriteTemp("onto_input.toml", text);
  ExpectBadInput("simulate " + config + " -o " + config,
                 {"-o " + config, "is the configuration file " + config});
  std::ifstream in(config);
  std::stringstream now;
  now << in.rdbuf();
  EXPECT_EQ(now.str(), text);
}

TEST(CliBadInput, SimulateOntoAnotherKindOfFileIsRefused) {
  const std::string notes = WriteTemp("notes.txt", "my notes\n");
  ExpectBadInput("simulate -o " + notes + kShortRun, {"exists and is not a genu result file"});
  ExpectBadInput("simulate -o " + SmallSweepFile() + kShortRun,
                 {"exists and is a genu sweep file"});
  EXPECT_TRUE(std::filesystem::exists(SmallSweepFile()));
  ExpectBadInput("simulate -o /tmp" + kShortRun, {"-o /tmp: is a directory"});
}

TEST(CliBadInput, MergingTheSameShardTwiceIsRefused) {
  const std::string one = SmallSweepFile(), copy = one + ".copy.h5";
  std::filesystem::copy_file(one, copy, std::filesystem::copy_options::overwrite_existing);
  ExpectBadInput("merge " + one + " " + one + " -o /tmp/genu_cli_test_merged.h5",
                 {"the same file as " + one});
  ExpectBadInput("merge " + one + " " + copy + " -o /tmp/genu_cli_test_merged.h5",
                 {copy + ": shard 0/1, as " + one + " is"});
}

TEST(CliBadInput, ExportGeometryAtANonFiniteTimeIsRefused) {
  ExpectBadInput("export-geometry /tmp/genu_cli_test_short.h5 --time nan -o /tmp/genu_cli_nan",
                 {"--time", "must be a finite time"});
}

TEST(CliBadInput, ReportOfEmptyChannelsNamesThem) {
  genu::SimulationResult result;
  result.channels = {{"time_s", "s", "simulation time", {}},
                     {"flexion_deg", "deg", "knee flexion", {}},
                     {"lateral_ap_mm", "mm", "lateral AP", {}}};
  const std::string path = "/tmp/genu_cli_test_empty_channels.h5";
  genu::WriteSingleRun(path, result, genu::Config::Defaults(),
                       genu::CurrentProvenance(genu::UtcNow()));
  const CommandResult r = Genu("report " + path + " -o /tmp/genu_cli_test_empty_report");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("without a finite sample"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("flexion_deg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("lateral_ap_mm"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("gnuplot"), std::string::npos) << r.output;
  const std::string none = "/tmp/genu_cli_test_no_channels.h5";
  genu::WriteSingleRun(none, genu::SimulationResult{}, genu::Config::Defaults(),
                       genu::CurrentProvenance(genu::UtcNow()));
  ExpectBadInput("report " + none + " -o /tmp/genu_cli_test_empty_report",
                 {"genu_cli_test_no_channels: no channels"});
}

}  // namespace

namespace {

// genu sweep on a 2 MiB tmpfs that its journal and checkpoint outgrow: it stops with "no space
// left on device" and a non-zero exit, never by a signal (HDF5's exit handler used to crash on
// the file whose close failed); on a larger file system the same command resumes to the
// outcomes of an uninterrupted run.
TEST(CliDiskFull, ASweepOutOfSpaceStopsCleanlyAndResumesWithNothingLost) {
  if (geteuid() != 0) GTEST_SKIP() << "the disk-full test mounts a tmpfs: run it as root";
  const std::string dir = "/tmp/genu_cli_disk_full";
  std::filesystem::create_directories(dir);
  if (Shell("mount -t tmpfs -o size=2m tmpfs " + dir).exit_code != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs on " << dir << ": the test needs CAP_SYS_ADMIN";
  }
  const std::string spec = WriteTemp("disk_full_sweep.toml", std::string(R"([sweep]
name = "full"
design = "list"
output = "channels"
channel_points = 101
)") + genu::test::kShortBendSweepSet + R"([sweep.factors."implant.placement.tibial_slope_deg"]
values = [2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
)");
  const CommandResult full = Genu("sweep -q " + spec + " -o " + dir + "/full.h5");
  EXPECT_EQ(full.exit_code, 2) << full.output;
  EXPECT_NE(full.output.find("genu sweep: no space left on device"), std::string::npos)
      << full.output;
  EXPECT_NE(full.output.find("keeps every finished variant"), std::string::npos) << full.output;
  EXPECT_EQ(full.output.find("HDF5-DIAG"), std::string::npos) << full.output;
  ASSERT_EQ(Shell("mount -o remount,size=16m " + dir).exit_code, 0);
  const CommandResult resumed = Genu("sweep -q " + spec + " -o " + dir + "/full.h5");
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  const std::string reference = "/tmp/genu_cli_test_disk_full_reference.h5";
  std::filesystem::remove(reference);
  ASSERT_EQ(Genu("sweep -q " + spec + " -o " + reference).exit_code, 0);
  EXPECT_EQ(OutcomesWithoutWallTime(dir + "/full.h5"), OutcomesWithoutWallTime(reference));
  Shell("umount " + dir);
}

}  // namespace

namespace {

// Every file of the fuzz corpora (fuzz/corpus/<target>/), given to every command that reads a
// file, ends in an exit code, never by a signal.
TEST(CliFuzzCorpora, NoCommandEndsByASignalOnAnyCorpusFile) {
  const std::filesystem::path corpora = std::filesystem::path(GENU_SOURCE_DIR) / "fuzz/corpus";
  ASSERT_TRUE(std::filesystem::is_directory(corpora)) << corpora;
  const std::string out = "/tmp/genu_cli_test_corpus_out";
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(corpora)) {
    if (!entry.is_regular_file()) continue;
    ++files;
    const std::string file = entry.path().string();
    for (const std::string& command :
         {"check " + file, "outcomes " + file, "summarize " + file + " -o " + out,
          "report " + file + " -o " + out, "export-geometry " + file + " --time 0 -o " + out,
          "merge " + file + " -o " + out + ".h5", "inverse " + file + " -o " + out + ".csv",
          "import-osim " + file + " -o " + out}) {
      const CommandResult r = Genu(command);
      EXPECT_GE(r.exit_code, 0) << command << " ended by signal " << -r.exit_code << ":\n"
                                << r.output;
      EXPECT_LE(r.exit_code, 2) << command << ":\n" << r.output;
    }
  }
  EXPECT_GT(files, 8);
}

}  // namespace
