// mpirun -n 2 genu sweep: the same file as one process writes.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "sweep/sweep_file.h"
#include "tests/short_bend.h"

namespace genu {
namespace {

const std::string kSpec = std::string(R"(
[sweep]
name = "mpi"
design = "latin_hypercube"
samples = 6
seed = 11
output = "channels"
channel_points = 21
)") + test::kShortBendSweepSet +
                          R"([sweep.factors."implant.placement.tibial_slope_deg"]
range = [0.0, 8.0]
[sweep.factors."implant.placement.patellar_height_mm"]
range = [-3.0, 3.0]
)";

TEST(SweepMpi, TwoRanksWriteTheFileOneProcessWrites) {
#ifndef GENU_WITH_MPI
  GTEST_SKIP() << "built without MPI";
#else
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "genu_sweep_mpi";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string spec = (dir / "mpi.toml").string();
  std::ofstream(spec) << kSpec;
  const std::string one = (dir / "one.h5").string(), two = (dir / "two.h5").string();
  const std::string genu = GENU_BINARY;
  ASSERT_EQ(std::system((genu + " sweep " + spec + " -o " + one + " -q").c_str()), 0);
  // Root is allowed to start ranks in containers (CI runs as root).
  const std::string mpirun =
      std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ") + GENU_MPIEXEC +
      " -n 2 --oversubscribe " + genu + " sweep " + spec + " -o " + two + " --threads 1 -q > " +
      (dir / "mpi.log").string() + " 2>&1";
  ASSERT_EQ(std::system(mpirun.c_str()), 0) << std::ifstream(dir / "mpi.log").rdbuf();
  const SweepContents a = ReadSweepFile(one), b = ReadSweepFile(two);
  EXPECT_EQ(a.header.identity, b.header.identity);
  EXPECT_EQ(a.status_code, b.status_code);
  const auto& names = a.header.layout.outcome_names;
  for (size_t i = 0; i < a.outcomes.size(); ++i) {
    for (size_t j = 0; j < names.size(); ++j) {
      if (names[j] == "wall_time_s") continue;
      EXPECT_EQ(std::memcmp(&a.outcomes[i][j], &b.outcomes[i][j], sizeof(double)), 0)
          << names[j] << " variant " << i;
    }
  }
  const auto fa = ReadSweepChannel(one, "tf_total_force_N"),
             fb = ReadSweepChannel(two, "tf_total_force_N");
  ASSERT_EQ(fa.size(), fb.size());
  for (size_t i = 0; i < fa.size(); ++i) {
    ASSERT_EQ(fa[i].size(), fb[i].size());
    EXPECT_EQ(std::memcmp(fa[i].data(), fb[i].data(), fa[i].size() * sizeof(double)), 0) << i;
  }
#endif
}

}  // namespace
}  // namespace genu
