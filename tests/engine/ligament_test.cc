#include "engine/ligament.h"

#include <gtest/gtest.h>

namespace genu {
namespace {

// A bundle with round numbers: k = 100 N/mm, L0 = 40 mm, e1 = 0.03.
BlankevoortBundle TestBundle() {
  BlankevoortBundle b;
  b.stiffness_N_per_m = 100e3;
  b.slack_length_m = 0.040;
  b.reference_strain = 0.03;
  b.damping_s = 0.003;
  return b;
}

TEST(Ligament, NoForceBelowSlackLength) {
  const BlankevoortBundle b = TestBundle();
  EXPECT_EQ(BlankevoortTension(b, 0.039, 0.0), 0.0);
  EXPECT_EQ(BlankevoortTension(b, 0.040, 0.0), 0.0);
  // Shortening slack bundles and lengthening slack bundles both carry nothing.
  EXPECT_EQ(BlankevoortTension(b, 0.039, 1.0), 0.0);
}

TEST(Ligament, ToeRegionIsQuadraticByHand) {
  const BlankevoortBundle b = TestBundle();
  // e = 0.025 (< 2 e1 = 0.06): L - L0 = 1 mm; F = 1e5 * (1e-3)^2 / (4 * 0.03 * 0.04) = 20.8333 N.
  EXPECT_NEAR(BlankevoortTension(b, 0.041, 0.0), 20.833333333, 1e-8);
}

TEST(Ligament, ToeRegionReachesTwiceTheReferenceStrainByHand) {
  const BlankevoortBundle b = TestBundle();
  // e = 0.045, between e1 = 0.03 and 2 e1 = 0.06, still toe: L - L0 = 1.8 mm,
  // F = 1e5 * (1.8e-3)^2 / (4 * 0.03 * 0.04) = 67.5 N (the linear branch would give
  // 1e5 * (0.0418 - 0.0412) = 60 N there).
  EXPECT_NEAR(BlankevoortTension(b, 0.0418, 0.0), 67.5, 1e-8);
}

TEST(Ligament, LinearRegionByHand) {
  const BlankevoortBundle b = TestBundle();
  // e = 0.1: L = 44 mm; F = 1e5 * (0.044 - 1.03 * 0.040) = 1e5 * 0.0028 = 280 N.
  EXPECT_NEAR(BlankevoortTension(b, 0.044, 0.0), 280.0, 1e-9);
}

TEST(Ligament, ForceAndSlopeContinuousAtTwiceReferenceStrain) {
  const BlankevoortBundle b = TestBundle();
  const double l_transition = b.slack_length_m * (1.0 + 2.0 * b.reference_strain);
  const double h = 1e-9;
  const double below = BlankevoortElasticTension(b, l_transition - h);
  const double above = BlankevoortElasticTension(b, l_transition + h);
  // Both branches meet at k e1 L0 = 1e5 * 0.03 * 0.04 = 120 N.
  EXPECT_NEAR(BlankevoortElasticTension(b, l_transition), 120.0, 1e-9);
  EXPECT_NEAR(above - below, 2.0 * h * b.stiffness_N_per_m, 1e-6);
  const double slope_below = (BlankevoortElasticTension(b, l_transition - h) -
                              BlankevoortElasticTension(b, l_transition - 2 * h)) /
                             h;
  const double slope_above = (BlankevoortElasticTension(b, l_transition + 2 * h) -
                              BlankevoortElasticTension(b, l_transition + h)) /
                             h;
  EXPECT_NEAR(slope_below / b.stiffness_N_per_m, 1.0, 1e-4);
  EXPECT_NEAR(slope_above / b.stiffness_N_per_m, 1.0, 1e-4);
}

TEST(Ligament, DampingAddsWhileTautAndNeverPushes) {
  const BlankevoortBundle b = TestBundle();
  // Damping c k dL/dt = 0.003 * 1e5 * 0.1 = 30 N on top of 280 N.
  EXPECT_NEAR(BlankevoortTension(b, 0.044, 0.1), 310.0, 1e-9);
  // Fast shortening of a barely taut bundle: clamped at zero, never negative.
  EXPECT_EQ(BlankevoortTension(b, 0.0401, -10.0), 0.0);
}

TEST(Ligament, SlackLengthFromReferenceStrain) {
  EXPECT_NEAR(SlackLengthFromReferenceStrain(0.0515, 0.03), 0.05, 1e-15);
}

}  // namespace
}  // namespace genu
