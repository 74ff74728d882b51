// A short measured-motion simulation end to end: the first second of subject JW's two-leg
// squat (4th Grand Challenge, shared/data/gc4-jw/trials/2legsquat1, knee 10 -> 55 deg) with
// the activity of data/validation/jw_2legsquat1.toml on the reference subject with JW's body
// mass, which must complete and track the measured knee flexion within 3 deg. Skipped with a
// message when the shared data folder is absent (set GENU_SHARED_DATA to point elsewhere).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "engine/config.h"
#include "engine/model_builder.h"
#include "engine/simulate.h"

namespace genu {
namespace {

std::string SharedData() {
  if (const char* env = std::getenv("GENU_SHARED_DATA")) return env;
  return std::string(GENU_SOURCE_DIR) + "/../shared/data";
}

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

}  // namespace
}  // namespace genu
