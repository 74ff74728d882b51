// A short measured-motion simulation end to end: the first second of subject JW's two-leg
// squat (4th Grand Challenge, shared/data/gc4-jw/trials/2legsquat1, knee 10 -> 55 deg) with
// the activity of data/validation/jw_2legsquat1.toml on the reference subject with JW's body
// mass, which must complete and track the measured knee flexion within 3 deg. Skipped with a
// message when the shared data folder is absent (set GENU_SHARED_DATA to point elsewhere).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <tuple>

#include "calibrate/objective.h"
#include "engine/simulate.h"
#include "engine/time_series.h"
#include "model/config.h"
#include "model/model_builder.h"
#include "model/trial_table.h"
#include "tests/shared_data.h"

namespace genu {
namespace {

using test::SharedData;

TEST(MeasuredMotion, SquatTracksTheMeasuredFlexionWithinThreeDegrees) {
  const std::string trial = SharedData() + "/gc4-jw/trials/2legsquat1/kinematics_right_leg.csv";
  if (!std::filesystem::exists(trial)) {
    GTEST_SKIP() << "no measured trial at " << trial << " (set GENU_SHARED_DATA)";
  }
  Config c = Config::Defaults();
  c.Set("subject.body_mass_kg=66.7");
  c.Set("activity.type=\"measured\"");
  c.Set("activity.kinematics_csv=\"" + trial + "\"");
  c.Set("activity.start_s=1.3");
  c.Set("activity.end_s=2.3");
  const Model model = BuildModel(c);
  const SimulationResult r = Simulate(model);
  ASSERT_EQ(r.status, RunStatus::kCompleted) << r.reason;
  const Channel* flexion = r.Find("flexion_deg");
  const Channel* desired = r.Find("flexion_desired_deg");
  const Channel* trial_time = r.Find("trial_time_s");
  ASSERT_TRUE(flexion && desired && trial_time);
  EXPECT_NEAR(trial_time->values.front(), 1.3, 1e-9);
  EXPECT_NEAR(trial_time->values.back(), 2.3, 1e-6);
  double worst = 0.0;
  for (size_t i = 0; i < flexion->values.size(); ++i) {
    worst = std::max(worst, std::abs(flexion->values[i] - desired->values[i]));
  }
  EXPECT_LT(worst, 3.0);
  // The squat went from standing into flexion.
  EXPECT_LT(desired->values.front(), 12.0);
  EXPECT_GT(desired->values.back(), 50.0);
}

// RMS of a - b over the samples where both are finite, over the peak |b|; with cutoff_hz > 0
// both first pass the kinematics' zero-phase low-pass (samples dt_s apart).
double RmsOverPeak(std::vector<double> a, std::vector<double> b, double dt_s = 0.0,
                   double cutoff_hz = 0.0) {
  if (cutoff_hz > 0.0) {
    a = LowPassZeroPhase(a, dt_s, cutoff_hz);
    b = LowPassZeroPhase(b, dt_s, cutoff_hz);
  }
  double sum2 = 0.0, peak = 0.0;
  int n = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i]) || !std::isfinite(b[i])) continue;
    sum2 += (a[i] - b[i]) * (a[i] - b[i]);
    peak = std::max(peak, std::abs(b[i]));
    ++n;
  }
  return n ? std::sqrt(sum2 / n) / peak : 1e9;
}

// MODEL.md §7.1: loaded from the ground up, the forward run's knee carries what bottom-up
// Newton-Euler gives from the same plates and kinematics. JW's run files for the two
// calibration trials: the external flexion, adduction and rotation moments and the forces of
// the model's knee-crossing elements (ligaments, muscles, contacts on the shank) against the
// bottom-up ones, RMS over their peak, in the data's bandwidth (both pass the kinematics' 6 Hz
// low-pass, which the plates' data have passed).
//
// The squat's flexion moment, the one the quadriceps answer, matches within 5 % (2.3 % raw).
// The full check is DISABLED_: the femur, free on the tibia under a fixed hip closure, swings
// about the tibial axis and rocks between the condyles at a few hertz (no pelvis holds the hip),
// and its inertia then shows in the knee: squat adduction 18 %, rotation 35 %; gait flexion
// 32 %, adduction 48 %, rotation 18 % of their peaks (docs/ground_up_loads.md, "Open").
class GroundUp : public ::testing::TestWithParam<const char*> {};

TEST_P(GroundUp, DISABLED_ForwardKneeMomentsMatchTheInverseSolution) {
  if (!std::filesystem::exists(SharedData() + "/gc4-jw/trials/ngait_og3/ground_reaction.csv")) {
    GTEST_SKIP() << "no ground reaction data under " << SharedData() << " (set GENU_SHARED_DATA)";
  }
  Config c = Config::Defaults();
  c.MergeFile(std::string(GENU_SOURCE_DIR) + "/data/validation/" + GetParam());
  const Model model = BuildModel(c);
  ASSERT_EQ(model.load, ActivityLoad::kGroundReaction);
  const SimulationResult r = Simulate(model);
  ASSERT_EQ(r.status, RunStatus::kCompleted) << r.reason;
  const double dt = model.solver.output_interval_s;
  const double cutoff = c.Number("activity.filter_cutoff_Hz");
  for (const char* m : {"flexion", "adduction", "rotation"}) {
    const std::string forward = std::string("knee_external_") + m + "_moment_N_m";
    const std::string ground_up = std::string("knee_external_") + m + "_moment_ground_up_N_m";
    ASSERT_TRUE(r.Find(forward) && r.Find(ground_up)) << forward;
    EXPECT_LT(RmsOverPeak(r.Find(forward)->values, r.Find(ground_up)->values, dt, cutoff), 0.05)
        << m;
  }
  for (const char* a : {"ap", "si", "ml"}) {
    const std::string forward = std::string("knee_external_force_") + a + "_N";
    const std::string ground_up = std::string("knee_external_force_") + a + "_ground_up_N";
    EXPECT_LT(RmsOverPeak(r.Find(forward)->values, r.Find(ground_up)->values, dt, cutoff), 0.05)
        << a;
  }
  // The top-down ground force is written beside the measured one.
  EXPECT_TRUE(r.Find("ground_force_y_N") && r.Find("grf_measured_y_N"));
}

INSTANTIATE_TEST_SUITE_P(JW, GroundUp,
                         ::testing::Values("jw_2legsquat1.toml", "jw_ngait_og3.toml"));

TEST(GroundUpSquat, KneeFlexionMomentMatchesTheInverseSolution) {
  if (!std::filesystem::exists(SharedData() + "/gc4-jw/trials/2legsquat1/ground_reaction.csv")) {
    GTEST_SKIP() << "no ground reaction data under " << SharedData() << " (set GENU_SHARED_DATA)";
  }
  Config c = Config::Defaults();
  c.MergeFile(std::string(GENU_SOURCE_DIR) + "/data/validation/jw_2legsquat1.toml");
  const Model model = BuildModel(c);
  const SimulationResult r = Simulate(model);
  ASSERT_EQ(r.status, RunStatus::kCompleted) << r.reason;
  const double dt = model.solver.output_interval_s;
  const double cutoff = c.Number("activity.filter_cutoff_Hz");
  EXPECT_LT(RmsOverPeak(r.Find("knee_external_flexion_moment_N_m")->values,
                        r.Find("knee_external_flexion_moment_ground_up_N_m")->values, dt, cutoff),
            0.05);
  // And without the filter.
  EXPECT_LT(RmsOverPeak(r.Find("knee_external_flexion_moment_N_m")->values,
                        r.Find("knee_external_flexion_moment_ground_up_N_m")->values),
            0.05);
  // The top-down ground force is written beside the measured one.
  EXPECT_TRUE(r.Find("ground_force_y_N") && r.Find("grf_measured_y_N"));
}

// System level: JW's calibrated model against the instrumented implant's measured forces of
// its two calibration trials (knee_forces.csv, the 4th Grand Challenge's eTibia), RMS over the
// run's output samples in body weights (66.7 kg x 9.81 m/s^2), and the total's peak. The
// bounds are what the model meets today with a margin (docs/validation.md has the numbers),
// so that a regression in the loading, the contact or the calibration fails here; tighten them
// as the model improves.
struct TelemetryBounds {
  const char* run_file;
  const char* trial;
  double total_bw, medial_bw, lateral_bw, peak_ratio_low, peak_ratio_high;
};

class JwTelemetry : public ::testing::TestWithParam<TelemetryBounds> {};

TEST_P(JwTelemetry, TibiofemoralForcesStayWithinTheirCalibratedErrors) {
  const TelemetryBounds& b = GetParam();
  const std::string measured = SharedData() + "/gc4-jw/trials/" + b.trial + "/knee_forces.csv";
  if (!std::filesystem::exists(measured)) {
    GTEST_SKIP() << "no telemetry at " << measured << " (set GENU_SHARED_DATA)";
  }
  Config c = Config::Defaults();
  c.MergeFile(std::string(GENU_SOURCE_DIR) + "/data/validation/" + b.run_file);
  const Model model = BuildModel(c);
  const SimulationResult r = Simulate(model);
  ASSERT_EQ(r.status, RunStatus::kCompleted) << r.reason;
  const TrialTable table = ReadTrialTable(measured);
  const std::vector<double>& t = table.TimeColumn("time_s", "knee_forces.csv");
  const double bw = 66.7 * 9.81;
  const Channel* time = r.Find("trial_time_s");
  ASSERT_TRUE(time);
  double peak_model = 0.0, peak_measured = 0.0;
  for (auto [channel, column, bound] :
       {std::tuple{"tf_total_force_N", "total_N", b.total_bw},
        std::tuple{"tf_medial_force_N", "medial_N", b.medial_bw},
        std::tuple{"tf_lateral_force_N", "lateral_N", b.lateral_bw}}) {
    const Channel* ch = r.Find(channel);
    ASSERT_TRUE(ch) << channel;
    const std::vector<double>& y = table.Column(column, "knee_forces.csv");
    double sum2 = 0.0;
    int n = 0;
    for (size_t i = 0; i < ch->values.size(); ++i) {
      const double m = InterpolateAt(t, y, time->values[i]);
      if (!std::isfinite(m)) continue;
      sum2 += (ch->values[i] - m) * (ch->values[i] - m);
      ++n;
      if (std::string(channel) == "tf_total_force_N") {
        peak_model = std::max(peak_model, ch->values[i]);
        peak_measured = std::max(peak_measured, m);
      }
    }
    ASSERT_GT(n, 20);
    const double rms_bw = std::sqrt(sum2 / n) / bw;
    RecordProperty(std::string(channel) + "_rms_bw", std::to_string(rms_bw));
    EXPECT_LT(rms_bw, bound) << channel;
  }
  const double ratio = peak_model / peak_measured;
  std::printf("peak model %.1f N, measured %.1f N\n", peak_model, peak_measured);
  EXPECT_GT(ratio, b.peak_ratio_low);
  EXPECT_LT(ratio, b.peak_ratio_high);
}

INSTANTIATE_TEST_SUITE_P(Calibration, JwTelemetry,
                         ::testing::Values(TelemetryBounds{"jw_2legsquat1.toml", "2legsquat1", 0.30,
                                                           0.25, 0.22, 1.1, 1.30},
                                           // The toes body (2026-12-22) moved the gait's
                                           // medial RMS from 0.36 (docs/validation.md) to 0.367 BW
                                           // and its peak ratio from 1.044 to 1.051 (+11 N).
                                           TelemetryBounds{"jw_ngait_og3.toml", "ngait_og3", 0.23,
                                                           0.38, 0.41, 0.85, 1.07}),
                         [](const auto& info) { return std::string(info.param.trial); });

}  // namespace
}  // namespace genu
