#include "infra/h5.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "results/run_file.h"

namespace genu::h5 {
namespace {

std::string TempPath(const char* name) {
  return (std::filesystem::temp_directory_path() / name).string();
}

TEST(H5, ChannelRoundTripKeepsValuesAndAttributes) {
  const std::string path = TempPath("genu_h5_roundtrip.h5");
  std::vector<double> values(10000);
  for (size_t i = 0; i < values.size(); ++i) values[i] = std::sin(0.001 * i);
  {
    Handle file = OpenFile(path, Mode::kCreate);
    Handle group = OpenGroup(file.id(), "runs/0/channels", true);
    WriteChannel(group.id(), "force_total_N", values, "N", "total tibiofemoral force");
  }
  Handle file = OpenFile(path, Mode::kReadOnly);
  Handle group = OpenGroup(file.id(), "runs/0/channels", false);
  EXPECT_EQ(ReadChannel(group.id(), "force_total_N"), values);
  Handle set(H5Dopen2(group.id(), "force_total_N", H5P_DEFAULT));
  EXPECT_EQ(ReadStringAttribute(set.id(), "units"), "N");
  EXPECT_EQ(ReadStringAttribute(set.id(), "description"), "total tibiofemoral force");
  EXPECT_TRUE(Exists(file.id(), "runs/0/channels/force_total_N"));
  EXPECT_FALSE(Exists(file.id(), "runs/1/channels"));
  std::filesystem::remove(path);
}

TEST(H5, MissingFileErrorNamesThePath) {
  try {
    OpenFile("/nonexistent/dir/genu.h5", Mode::kReadOnly);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/genu.h5"), std::string::npos);
  }
}

TEST(H5, LibraryVersionIsAtLeast110) {
  // "major.minor.release": at least 1.10.
  int major = 0, minor = 0;
  char dot = 0;
  std::istringstream(LibraryVersion()) >> major >> dot >> minor;
  EXPECT_TRUE(major > 1 || (major == 1 && minor >= 10)) << LibraryVersion();
}

// A file that is not HDF5, and an HDF5 file without genu's /runs group, are refused by name.
TEST(H5, ForeignFilesAreRefusedByName) {
  const std::string text = TempPath("genu_h5_foreign.h5");
  std::ofstream(text) << "not an HDF5 file\n";
  try {
    genu::ListRuns(text);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
  const std::string other = TempPath("genu_h5_other.h5");
  {
    Handle file = OpenFile(other, Mode::kCreate);
    Handle group = OpenGroup(file.id(), "measurements", true);
  }
  try {
    genu::ListRuns(other);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(other + ": not a genu result file"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove(text);
  std::filesystem::remove(other);
}

}  // namespace
}  // namespace genu::h5
