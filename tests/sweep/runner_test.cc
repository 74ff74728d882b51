// The sweep runner end to end on a small, fast sweep: determinism across thread counts,
// failure isolation, resume after an interruption, shards merged equal to one run.
#include "sweep/runner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>

#include "sweep/sweep_file.h"

namespace genu {
namespace {

// Four variants of a short bend: two that complete, one refused (negative stiffness) and one
// that ends abnormally (a flexion-error guard it cannot meet).
constexpr const char* kSpec = R"(
[sweep]
name = "small"
design = "list"
output = "channels"
channel_points = 11
[sweep.set]
"activity.end_flexion_deg" = 8.0
"activity.duration_s" = 0.2
"activity.blend_s" = 0.05
# A bend this fast tracks with light gains (the default ones are for the 4.5 s bend).
"activity.controller.kd_N_s_per_deg" = 0.8
"activity.controller.kacc_N_s2_per_deg" = 0.005
[sweep.factors."implant.placement.tibial_slope_deg"]
values = [2.0, 6.0, 4.0, 4.0]
[sweep.factors."subject.ligaments.lcl.stiffness_N_per_mm"]
values = [50.0, 60.0, -1.0, 50.0]
[sweep.factors."solver.guards.max_flexion_error_deg"]
values = [20.0, 20.0, 20.0, 0.1]
)";

std::string TempPath(const std::string& name) {
  const std::string p = (std::filesystem::temp_directory_path() / ("genu_sweep_" + name)).string();
  std::filesystem::remove(p);
  std::filesystem::remove(p + ".journal");
  return p;
}

SweepSummary RunSmall(const std::string& out, int threads, int shard = 0, int shards = 1,
                      const std::atomic<bool>* stop = nullptr,
                      std::function<void(const SweepProgress&)> progress = {}) {
  SweepOptions o;
  o.output = out;
  o.threads = threads;
  o.shard_index = shard;
  o.shard_count = shards;
  o.stop = stop;
  o.progress = std::move(progress);
  return RunSweep(ParseSweepSpec(kSpec, "small.toml", ""), o);
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void ExpectSameResults(const std::string& a, const std::string& b) {
  const SweepContents x = ReadSweepFile(a), y = ReadSweepFile(b);
  EXPECT_EQ(x.header.identity, y.header.identity);
  EXPECT_EQ(x.status_code, y.status_code);
  EXPECT_EQ(x.reason, y.reason);
  ASSERT_EQ(x.outcomes.size(), y.outcomes.size());
  const size_t wall = std::find(x.header.layout.outcome_names.begin(),
                                x.header.layout.outcome_names.end(), "wall_time_s") -
                      x.header.layout.outcome_names.begin();
  for (size_t i = 0; i < x.outcomes.size(); ++i) {
    std::vector<double> p = x.outcomes[i], q = y.outcomes[i];
    if (wall < p.size()) p[wall] = q[wall] = 0.0;  // the one outcome that is a measurement
    EXPECT_TRUE(SameBits(p, q)) << "variant " << i;
  }
  for (const char* channel : {"flexion_deg", "tf_total_force_N", "quadriceps_force_N"}) {
    const auto cx = ReadSweepChannel(a, channel), cy = ReadSweepChannel(b, channel);
    for (size_t i = 0; i < cx.size(); ++i) {
      EXPECT_TRUE(SameBits(cx[i], cy[i])) << channel << " variant " << i;
    }
  }
}

TEST(SweepRunner, OutcomesAreBitIdenticalWithOneAndTwoThreads) {
  const std::string one = TempPath("one.h5"), two = TempPath("two.h5");
  EXPECT_FALSE(RunSmall(one, 1).interrupted);
  EXPECT_FALSE(RunSmall(two, 2).interrupted);
  ExpectSameResults(one, two);
  EXPECT_FALSE(std::filesystem::exists(one + ".journal"));
}

TEST(SweepRunner, AFailingVariantIsRecordedWithItsReasonAndTheSweepGoesOn) {
  const std::string out = TempPath("failures.h5");
  const SweepSummary s = RunSmall(out, 2);
  EXPECT_EQ(s.progress.done, 4u);
  EXPECT_EQ(s.progress.failed, 2u);
  const SweepContents c = ReadSweepFile(out);
  EXPECT_EQ(c.status_code, (std::vector<int>{kVariantCompleted, kVariantCompleted, kVariantRefused,
                                             kVariantAbnormal}));
  EXPECT_NE(c.reason[2].find("sweep factor: subject.ligaments.lcl.stiffness_N_per_mm = -1: must "
                             "lie in"),
            std::string::npos)
      << c.reason[2];
  EXPECT_EQ(c.status[3], "flexion_error") << c.reason[3];
  EXPECT_TRUE(std::isnan(c.outcomes[2][1]));  // a refused variant has no outcomes
  EXPECT_GT(c.outcomes[0][1], 7.0);           // max flexion of a completed one
  const auto flexion = ReadSweepChannel(out, "flexion_deg");
  EXPECT_NEAR(flexion[0].back(), 8.0, 1.0);
}

TEST(SweepRunner, AnInterruptedSweepResumesWithoutLosingOrRepeatingAVariant) {
  const std::string ref = TempPath("ref.h5"), out = TempPath("resumed.h5");
  RunSmall(ref, 1);
  std::atomic<bool> stop{false};
  const SweepSummary first =
      RunSmall(out, 1, 0, 1, &stop, [&](const SweepProgress& p) { stop = p.done >= 1; });
  EXPECT_TRUE(first.interrupted);
  EXPECT_LT(first.progress.done, 4u);
  const SweepContents partial = ReadSweepFile(out);  // readable, with what finished
  EXPECT_EQ(std::count(partial.status_code.begin(), partial.status_code.end(), kVariantPending),
            static_cast<long>(4 - first.progress.done));
  std::uint64_t ran_again = 0;
  const SweepSummary second =
      RunSmall(out, 2, 0, 1, nullptr, [&](const SweepProgress&) { ++ran_again; });
  EXPECT_FALSE(second.interrupted);
  EXPECT_EQ(second.progress.resumed, first.progress.done);
  EXPECT_EQ(ran_again, 4 - first.progress.done);
  ExpectSameResults(ref, out);
}

TEST(SweepRunner, ShardsMergedEqualOneRun) {
  const std::string ref = TempPath("single.h5"), a = TempPath("shard0.h5"),
                    b = TempPath("shard1.h5"), merged = TempPath("merged.h5");
  RunSmall(ref, 2);
  EXPECT_EQ(RunSmall(a, 1, 0, 2).progress.total, 2u);
  EXPECT_EQ(RunSmall(b, 1, 1, 2).progress.total, 2u);
  MergeSweepFiles({a, b}, merged);
  ExpectSameResults(ref, merged);
  EXPECT_EQ(ReadSweepFile(merged).header.shard, "0/1");
}

TEST(SweepRunner, AFileOfAnotherSweepIsNotOverwritten) {
  const std::string out = TempPath("other.h5");
  RunSmall(out, 2, 0, 2);
  try {
    RunSmall(out, 2, 1, 2);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("holds another sweep"), std::string::npos) << e.what();
  }
}

TEST(SweepSpec, EveryProblemOfASpecIsNamed) {
  try {
    ParseSweepSpec(R"(
[sweep]
name = "bad"
design = "latin"
sample = 3
[sweep.factors."implant.placement.tibial_slope_deg"]
range = [8.0, 0.0]
)",
                   "bad.toml", "");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.toml: sweep.sample: unknown key"), std::string::npos) << m;
    EXPECT_NE(m.find("sweep.design: \"latin\": valid designs are"), std::string::npos) << m;
    EXPECT_NE(m.find("range: must be [low, high] with low < high"), std::string::npos) << m;
  }
  const SweepSpec spec = ParseSweepSpec(R"(
[sweep]
name = "typo"
[sweep.factors."implant.placement.tibial_slop_deg"]
values = [1.0]
)",
                                        "typo.toml", "");
  try {
    spec.BaseConfig();
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("implant.placement.tibial_slop_deg\": no such "
                                         "configuration key"),
              std::string::npos)
        << e.what();
  }
}

TEST(SweepSpec, RangesWithLevelsAndSampledDesignsMapOntoTheFactors) {
  const SweepSpec spec = ParseSweepSpec(R"(
[sweep]
name = "map"
design = "latin_hypercube"
samples = 10
seed = 3
[sweep.factors."implant.placement.tibial_slope_deg"]
range = [0.0, 8.0]
[sweep.factors."implant.placement.patellar_height_mm"]
range = [-4.0, 4.0]
)",
                                        "map.toml", "");
  const auto rows = spec.Variants();
  ASSERT_EQ(rows.size(), 10u);
  for (const auto& r : rows) {  // factors in path order: patellar height, then slope
    EXPECT_GE(r[0], -4.0);
    EXPECT_LT(r[0], 4.0);
    EXPECT_GE(r[1], 0.0);
    EXPECT_LT(r[1], 8.0);
  }
  const SweepSpec f = LoadSweepSpec("data/sweeps/pcr_placement.toml");  // the embedded example
  const auto grid = f.Variants();
  ASSERT_EQ(grid.size(), 45u);
  EXPECT_EQ(grid[0], (std::vector<double>{-5.0, -4.0, 0.0}));  // factors in path order
  EXPECT_EQ(grid[44], (std::vector<double>{5.0, 4.0, 8.0}));
}

// A categorical factor: string levels over a string key. The family switches the implant's
// template before the numeric slope applies (so each family gets each slope), the result file
// names the levels, and the layout holds the PS's cam-post outcome, NaN for the PCR.
TEST(SweepSpec, ACategoricalFactorVariesTheFamilyAndTheFileNamesItsLevels) {
  const std::string text = R"(
[sweep]
name = "families"
design = "full_factorial"
output = "outcomes"
[sweep.set]
"activity.end_flexion_deg" = 70.0
"activity.duration_s" = 1.5
"activity.blend_s" = 0.2
[sweep.factors."implant.type"]
values = ["pcr", "ps"]
[sweep.factors."implant.placement.tibial_slope_deg"]
values = [1.0, 3.0]
)";
  const SweepSpec spec = ParseSweepSpec(text, "families.toml", "");
  ASSERT_EQ(spec.factors.size(), 2u);
  // Factors in path order: the slope, then the family (the last varies fastest).
  EXPECT_TRUE(spec.factors[0].labels.empty());
  EXPECT_EQ(spec.factors[1].labels, (std::vector<std::string>{"pcr", "ps"}));
  const auto rows = spec.Variants();
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[3], (std::vector<double>{3.0, 1.0}));  // the PS at 3 deg
  const Config variant = spec.VariantConfig(spec.BaseConfig(), rows[1]);
  EXPECT_EQ(variant.String("implant.type"), "ps");
  EXPECT_EQ(variant.Number("implant.placement.tibial_slope_deg"), 1.0);  // not the PS's 0
  EXPECT_TRUE(variant.Has("implant.cam_post.posterior.post_ap_mm"));

  const std::string out = TempPath("families.h5");
  SweepOptions o;
  o.output = out;
  o.threads = 2;
  const SweepSummary summary = RunSweep(spec, o);
  EXPECT_EQ(summary.progress.done, 4u);
  EXPECT_EQ(summary.progress.failed, 0u);
  const SweepContents c = ReadSweepFile(out);
  EXPECT_EQ(c.header.Labels(1), (std::vector<std::string>{"pcr", "ps"}));
  EXPECT_TRUE(c.header.Labels(0).empty());
  EXPECT_EQ(c.header.FactorText(3, 1), "ps");
  EXPECT_EQ(c.header.FactorText(3, 0), "3");
  const auto& names = c.header.layout.outcome_names;
  const auto it = std::find(names.begin(), names.end(), "peak_cam_post_force_N");
  ASSERT_NE(it, names.end());
  const size_t k = static_cast<size_t>(it - names.begin());
  EXPECT_TRUE(std::isnan(c.outcomes[0][k]));  // the PCR has no cam-post
  EXPECT_GE(c.outcomes[3][k], 0.0);           // the PS's is recorded

  // A sampled design cannot draw a family, and a string level needs a string key.
  for (const auto& [bad, rule] : std::vector<std::pair<std::string, std::string>>{
           {"design = \"latin_hypercube\"\nsamples = 4\n[sweep.factors.\"implant.type\"]\n"
            "values = [\"pcr\", \"ps\"]\n",
            "a categorical factor needs design full_factorial or list"},
           {"[sweep.factors.\"implant.placement.tibial_slope_deg\"]\nvalues = [\"steep\"]\n",
            "not a string key"},
           {"[sweep.factors.\"implant.type\"]\nvalues = [\"pcr\", \"pcr\"]\n",
            "\"pcr\" is listed twice"}}) {
    try {
      ParseSweepSpec("[sweep]\nname = \"x\"\n" + bad, "bad.toml", "").BaseConfig();
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(rule), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace genu
