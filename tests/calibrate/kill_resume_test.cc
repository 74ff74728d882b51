// `genu calibrate` killed (SIGKILL) at several moments and run again with the same command
// ends with the same result file as an uninterrupted run: parameters, statistics and the
// whole history bit for bit. SIGINT stops it with exit code 130 and no result file, and the
// same command then finishes the fit.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/calibrate/fixture.h"

namespace genu {
namespace {

namespace fs = std::filesystem;

// The fixture's Ceres fit with targets the stiffnesses can approach from either side.
std::string KillSpecText() {
  std::string text = calib_test::SpecText("ceres", 35.0, 17.0, 14);
  auto replace = [&](const std::string& from, const std::string& to) {
    text.replace(text.find(from), from.size(), to);
  };
  replace("values = [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]",
          "values = [20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30]");
  replace("values = [0, 0, 0, 0, 0, 0]", "values = [20, 22, 24, 26, 28, 30]");
  return text;
}

pid_t StartCalibration(const std::string& spec, const std::string& out, const char* threads) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, 1);
      ::dup2(null, 2);
    }
    execl(GENU_BINARY, GENU_BINARY, "calibrate", spec.c_str(), "-o", out.c_str(), "--threads",
          threads, "-q", static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

// Every double of a dataset of the result file.
std::vector<double> ReadDoubles(const std::string& path, const std::string& dataset) {
  std::vector<double> out;
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return out;
  const hid_t set = H5Dopen2(file, dataset.c_str(), H5P_DEFAULT);
  if (set >= 0) {
    const hid_t space = H5Dget_space(set);
    out.resize(static_cast<size_t>(H5Sget_simple_extent_npoints(space)));
    if (!out.empty()) {
      H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
    }
    H5Sclose(space);
    H5Dclose(set);
  }
  H5Fclose(file);
  return out;
}

void ExpectSameFile(const std::string& a, const std::string& b) {
  for (const char* d : {"/calibration/parameters/value", "/calibration/parameters/standard_error",
                        "/calibration/parameters/correlation", "/calibration/cost",
                        "/calibration/history/parameters", "/calibration/history/cost",
                        "/calibration/history/status_code", "/calibration/history/jacobian",
                        "/calibration/targets/mcl_anterior/simulated"}) {
    const std::vector<double> x = ReadDoubles(a, d), y = ReadDoubles(b, d);
    ASSERT_FALSE(x.empty()) << d;
    ASSERT_EQ(x.size(), y.size()) << d;
    EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(double)), 0) << d;
  }
}

fs::path TempDir(const std::string& name) {
  fs::remove_all(fs::temp_directory_path() / (name + "_" + std::to_string(::getpid())));
  return calib_test::ScratchDir(name);
}

TEST(CalibrateKill, KilledAtSeveralMomentsThenResumedEqualsAnUninterruptedRun) {
  const fs::path dir = TempDir("genu_calibrate_kill");
  const std::string spec = (dir / "calib.toml").string();
  std::ofstream(spec) << KillSpecText();
  const std::string ref = (dir / "ref.h5").string(), out = (dir / "killed.h5").string();
  const auto begin = std::chrono::steady_clock::now();
  ASSERT_EQ(Wait(StartCalibration(spec, ref, "1")), 0);
  const double run_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
  EXPECT_FALSE(fs::exists(ref + ".journal"));

  // Kill moments as fractions of the uninterrupted run's time: before the first evaluation,
  // within a Jacobian, later in the fit. A rerun resumes and, on two threads against the
  // reference's one, does at most twice its time's share of the work before the kill, so with
  // the fractions summing to 0.42 every rerun is still running when its kill comes. A kill
  // counts only when the child died of it.
  int kills = 0;
  for (double fraction : {0.03, 0.08, 0.13, 0.18}) {
    const pid_t pid = StartCalibration(spec, out, "2");
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(fraction * run_ms));
    kill(pid, SIGKILL);
    if (Wait(pid) == -SIGKILL) ++kills;
    // The result file appears only complete.
    if (fs::exists(out)) {
      EXPECT_FALSE(ReadDoubles(out, "/calibration/cost").empty());
    }
  }
  EXPECT_EQ(kills, 4) << "the uninterrupted run took " << run_ms << " ms";
  ASSERT_EQ(Wait(StartCalibration(spec, out, "2")), 0);
  EXPECT_FALSE(fs::exists(out + ".journal"));
  EXPECT_TRUE(fs::exists(dir / "killed.toml"));
  ExpectSameFile(ref, out);
}

TEST(CalibrateKill, SigintExitsWith130AndTheSameCommandFinishes) {
  const fs::path dir = TempDir("genu_calibrate_sigint");
  const std::string spec = (dir / "calib.toml").string();
  std::ofstream(spec) << KillSpecText();
  const std::string out = (dir / "int.h5").string();
  const pid_t pid = StartCalibration(spec, out, "1");
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  kill(pid, SIGINT);
  const int rc = Wait(pid);
  ASSERT_EQ(rc, 130);
  EXPECT_TRUE(fs::exists(out + ".journal"));
  EXPECT_FALSE(fs::exists(out));
  ASSERT_EQ(Wait(StartCalibration(spec, out, "1")), 0);
  EXPECT_FALSE(fs::exists(out + ".journal"));
  EXPECT_FALSE(ReadDoubles(out, "/calibration/history/cost").empty());
}

}  // namespace
}  // namespace genu
