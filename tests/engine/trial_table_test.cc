// The trial-table reader: good files, and each bad-file rule with a message naming the file,
// the row or column and the rule. Files are written by the test.
#include "model/trial_table.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "model/config.h"

namespace genu {
namespace {

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("genu_trial_table_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseTrialTable(text, "trial.csv");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TrialTable, ReadsHeaderAndColumns) {
  const std::string path = WriteFile(
      "good.csv",
      "time_s,knee_flexion_deg, hip_flexion_deg\r\n0.0,10,1e1\n0.5,12.5,-3\n\n1.0,15,0\n");
  const TrialTable t = ReadTrialTable(path);
  EXPECT_EQ(t.rows(), 3);
  ASSERT_EQ(t.names.size(), 3u);
  EXPECT_EQ(t.names[2], "hip_flexion_deg");
  EXPECT_EQ(t.Column("knee_flexion_deg", "test")[1], 12.5);
  EXPECT_EQ(t.Column("hip_flexion_deg", "test")[0], 10.0);
  EXPECT_EQ(t.TimeColumn("time_s", "test")[2], 1.0);
  EXPECT_TRUE(t.HasColumn("time_s"));
  EXPECT_FALSE(t.HasColumn("ankle"));
}

TEST(TrialTable, MissingFileNamesThePath) {
  try {
    ReadTrialTable("/nonexistent/genu/kinematics_right_leg.csv");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/genu/kinematics_right_leg.csv"),
              std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos);
  }
}

TEST(TrialTable, RaggedRowNamesTheRow) {
  const std::string e = ErrorOf("time_s,a\n0,1\n1,2,3\n");
  EXPECT_NE(e.find("trial.csv:3"), std::string::npos) << e;
  EXPECT_NE(e.find("3 cells, the header has 2"), std::string::npos) << e;
}

TEST(TrialTable, NonNumberNamesRowColumnAndCell) {
  const std::string e = ErrorOf("time_s,knee\n0,1\n1,abc\n");
  EXPECT_NE(e.find("trial.csv:3: column knee = \"abc\": not a finite number"), std::string::npos)
      << e;
  EXPECT_NE(ErrorOf("time_s,knee\n0,nan\n1,2\n").find("not a finite number"), std::string::npos);
  EXPECT_NE(ErrorOf("time_s,knee\n0,\n1,2\n").find("not a finite number"), std::string::npos);
}

TEST(TrialTable, EmptyOrTooShortFilesAreRejected) {
  EXPECT_NE(ErrorOf("").find("empty file"), std::string::npos);
  EXPECT_NE(ErrorOf("time_s,knee\n0,1\n").find("1 data rows"), std::string::npos);
  EXPECT_NE(ErrorOf("time_s,,knee\n0,1,2\n1,2,3\n").find("empty column name"), std::string::npos);
}

TEST(TrialTable, MissingColumnListsThePresentOnes) {
  const TrialTable t = ParseTrialTable("time_s,knee_flexion_deg\n0,1\n1,2\n", "trial.csv");
  try {
    t.Column("hip_flexion_deg", "activity.columns.hip_flexion");
    FAIL();
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("trial.csv: no column \"hip_flexion_deg\""), std::string::npos) << m;
    EXPECT_NE(m.find("activity.columns.hip_flexion"), std::string::npos) << m;
    EXPECT_NE(m.find("columns present: time_s, knee_flexion_deg"), std::string::npos) << m;
  }
}

TEST(TrialTable, NonMonotonicTimeNamesTheRow) {
  const TrialTable t = ParseTrialTable("time_s,k\n0,1\n0.1,2\n0.1,3\n0.3,4\n", "trial.csv");
  try {
    t.TimeColumn("time_s", "activity.columns.time");
    FAIL();
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("must increase strictly, but data row 3 has 0.1 after 0.1"), std::string::npos)
        << m;
  }
}

// An OpenSim storage file as the DM fluoroscopy is written: header lines, endheader, then a
// tab-separated table whose first column is time.
TEST(TrialTable, ReadsOpenSimStorageFiles) {
  const std::string path =
      WriteFile("gait.sto",
                "DataType=double\nversion=3\nOpenSimVersion=4.3\nendheader\n"
                "time\tknee_ant_r\tknee_rot_r\n0\t-0.0074\t-0.0943\n1\t-0.0071\t-0.0929\n"
                "2  \t -0.0068   -0.0974\n");
  const TrialTable t = ReadTrialTable(path);
  EXPECT_EQ(t.rows(), 3);
  ASSERT_EQ(t.names.size(), 3u);
  EXPECT_EQ(t.names[1], "knee_ant_r");
  EXPECT_EQ(t.Column("knee_ant_r", "test")[1], -0.0071);
  EXPECT_EQ(t.Column("knee_rot_r", "test")[2], -0.0974);
  EXPECT_EQ(t.TimeColumn("time", "test")[2], 2.0);
}

TEST(TrialTable, StorageIsRecognisedByExtensionOrByEndheader) {
  const std::string sto = "nRows=2\nnColumns=2\nendheader\ntime k\n0 1\n1 2\n";
  EXPECT_TRUE(IsStorageText(sto, "a.txt"));
  EXPECT_TRUE(IsStorageText("time\tk\n0\t1\n", "a.STO"));
  EXPECT_TRUE(IsStorageText("", "motion.mot"));
  EXPECT_FALSE(IsStorageText("time_s,k\n0,1\nendheader\n", "a.csv"));
  EXPECT_FALSE(IsStorageText("time_s,k\n0,1\n1,2\n", "a.csv"));
  const TrialTable t = ParseTrialTable(sto, "a.txt");
  EXPECT_EQ(t.Column("k", "test")[1], 2.0);
}

TEST(TrialTable, BadStorageFilesNameFileLineAndRule) {
  auto error_of = [](const std::string& text) {
    try {
      ParseTrialTable(text, "gait.sto");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string e = error_of("version=1\ntime\tk\n0\t1\n1\t2\n");
  EXPECT_NE(e.find("gait.sto: an OpenSim storage file (.sto, .mot) needs its header to end with "
                   "a line \"endheader\""),
            std::string::npos)
      << e;
  e = error_of("endheader\ntime\tk\n0\t1\n1\t2\t3\n");
  EXPECT_NE(e.find("gait.sto:4: 3 cells, the header has 2"), std::string::npos) << e;
  e = error_of("endheader\ntime\tk\n0\t1\n1\tx\n");
  EXPECT_NE(e.find("gait.sto:4: column k = \"x\": not a finite number"), std::string::npos) << e;
  e = error_of("endheader\n\n");
  EXPECT_NE(e.find("gait.sto: no table after endheader"), std::string::npos) << e;
  e = error_of("nRows=3\nendheader\ntime\tk\n0\t1\n1\t2\n");
  EXPECT_NE(e.find("gait.sto: header nRows = 3, but the table has 2 data rows"), std::string::npos)
      << e;
  e = error_of("nColumns=3\nendheader\ntime\tk\n0\t1\n1\t2\n");
  EXPECT_NE(e.find("gait.sto: header nColumns = 3, but the table has 2 columns"), std::string::npos)
      << e;
  e = error_of("nRows=many\nendheader\ntime\tk\n0\t1\n1\t2\n");
  EXPECT_NE(e.find("gait.sto:1: header nRows = \"many\": must be a whole number >= 0"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace genu
