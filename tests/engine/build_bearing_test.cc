// The turning parts' keys (data/implant_bearing.toml, model/build_bearing.cc): the defaults hold
// both coordinates, the switches activate them with the inertias of their formulas, the ML
// spring's insert points coincide with its femoral points in the initial pose, bad values are
// named with their rule, and a mobile-bearing PCR bend runs with its insert turning.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <string>

#include "engine/forward.h"
#include "engine/simulate.h"
#include "model/model_builder.h"
#include "tests/error_of.h"

namespace genu {
namespace {

using test::ErrorOf;

Model Built(std::initializer_list<const char*> sets) {
  Config c = Config::Defaults();
  for (const char* s : sets) c.Set(s);
  return BuildModel(c);
}

TEST(BuildBearing, TheDefaultsHoldTheBearingAndThePin) {
  const Model m = Built({});
  EXPECT_FALSE(m.active[kBearingRotation]);
  EXPECT_FALSE(m.active[kPinRotation]);
  for (int i = 0; i < kPfTz + 1; ++i) EXPECT_TRUE(m.active[i]) << CoordinateName(i);
  EXPECT_EQ(m.bodies[kPin].mass_kg, 0.0);
  EXPECT_EQ(m.bodies[kPin].inertia_Bcm_B, Eigen::Matrix3d::Zero());
  EXPECT_EQ(m.ml_spring.stiffness_N_per_m, 0.0);
  EXPECT_EQ(m.q_initial[kBearingRotation], 0.0);
  EXPECT_EQ(m.q_initial[kPinRotation], 0.0);
  EXPECT_GT(m.bearing.stop.angle_rad, 1e10) << "no stop";
}

TEST(BuildBearing, TheSwitchesActivateTheCoordinatesWithTheirInertias) {
  const Model m = Built({"implant.bearing.mobile=true", "implant.bearing.stop_deg=10",
                         "implant.bearing.stop_stiffness_N_m_per_deg=0.5",
                         "implant.bearing.axis_ap_mm=-5", "implant.bearing.friction_radius_mm=15",
                         "implant.pin.enabled=true", "implant.pin.axis_ml_mm=2"});
  EXPECT_TRUE(m.active[kBearingRotation]);
  EXPECT_TRUE(m.active[kPinRotation]);
  // Plate of 50 x 75 mm about SI: m (a^2 + w^2) / 12.
  const double mi = m.bodies[kInsert].mass_kg;
  EXPECT_NEAR(mi, 0.0005 * m.body_mass_kg, 1e-15);
  EXPECT_NEAR(m.bodies[kInsert].inertia_Bcm_B(1, 1), mi * (0.05 * 0.05 + 0.075 * 0.075) / 12.0,
              1e-18);
  EXPECT_NEAR(m.bearing.stop.angle_rad, 10.0 * std::numbers::pi / 180.0, 1e-15);
  EXPECT_NEAR(m.bearing.stop.stiffness_N_m_per_rad, 0.5 * 180.0 / std::numbers::pi, 1e-12);
  EXPECT_EQ(m.bearing.p_TrayoAxis_Tray, Eigen::Vector3d(-0.005, 0.0, 0.0));
  EXPECT_NEAR(m.bearing.friction_radius_m, 0.015, 1e-15);
  // A CoCr pin 15 mm across and 60 mm long, centred on its axis.
  const BodyInertia& pin = m.bodies[kPin];
  EXPECT_EQ(pin.mass_kg, 0.09);
  EXPECT_NEAR(pin.inertia_Bcm_B(1, 1), 0.5 * 0.09 * 0.0075 * 0.0075, 1e-18);
  EXPECT_NEAR(pin.inertia_Bcm_B(0, 0), 0.09 * (3 * 0.0075 * 0.0075 + 0.06 * 0.06) / 12, 1e-18);
  EXPECT_EQ(pin.p_BoBcm_B, Eigen::Vector3d(0.0, 0.0, 0.002));
  // An insert inertia given overrides the plate.
  const Model given = Built({"implant.bearing.mobile=true", "implant.bearing.inertia_kg_m2=1e-4"});
  EXPECT_EQ(given.bodies[kInsert].inertia_Bcm_B(1, 1), 1e-4);
}

TEST(BuildBearing, TheMlSpringsInsertPointsAreWhereItsFemoralPointsStart) {
  const Model m = Built({"implant.ml_spring.stiffness_N_per_mm=50"});
  ASSERT_EQ(m.ml_spring.p_FoPoint_F.size(), 2u);
  ASSERT_EQ(m.ml_spring.p_IoPoint0_I.size(), 2u);
  EXPECT_EQ(m.ml_spring.stiffness_N_per_m, 5e4);
  EXPECT_EQ(m.ml_spring.p_FoPoint_F[0], Eigen::Vector3d(0.0, 0.0, -0.022));
  Workspace ws(m);
  ComputeKinematics(m, ws);
  ComputeMlSpring(m, ws);
  EXPECT_NEAR(ws.ml_spring_force_N, 0.0, 1e-9) << "no offset in the initial pose";
  // 1 mm of femoral ML shift in the insert frame: 2 pairs x 50 N/mm.
  const Eigen::Vector3d z_T = m.R_TI.col(2);
  ws.q.segment<3>(kKneeTx) += 1e-3 * z_T;
  ComputeKinematics(m, ws);
  ComputeMlSpring(m, ws);
  EXPECT_NEAR(ws.ml_spring_force_N, -100.0, 1e-6);
}

TEST(BuildBearing, BadValuesAreNamedWithTheirRule) {
  const std::string stop = ErrorOf([] { Built({"implant.bearing.stop_deg=10"}); });
  EXPECT_EQ(stop, "");  // the default stiffness (1 N m/deg) makes a stop
  const std::string no_k = ErrorOf([] {
    Built({"implant.bearing.stop_deg=10", "implant.bearing.stop_stiffness_N_m_per_deg=0"});
  });
  EXPECT_NE(no_k.find("implant.bearing.stop_stiffness_N_m_per_deg = 0"), std::string::npos) << no_k;
  EXPECT_NE(no_k.find("a stop needs a stiffness"), std::string::npos) << no_k;
  const std::string points =
      ErrorOf([] { Built({"implant.ml_spring.points_femur_mm=[1.0, 2.0]"}); });
  EXPECT_NE(points.find("implant.ml_spring.points_femur_mm"), std::string::npos) << points;
  EXPECT_NE(points.find("a multiple of 3 numbers"), std::string::npos) << points;
  const std::string mu = ErrorOf([] { Built({"implant.bearing.friction_coefficient=2"}); });
  EXPECT_NE(mu.find("implant.bearing.friction_coefficient = 2: must lie in [0, 1]"),
            std::string::npos)
      << mu;
  const std::string kind = ErrorOf([] { Built({"implant.pin.enabled=1.0"}); });
  EXPECT_NE(kind.find("implant.pin.enabled"), std::string::npos) << kind;
}

TEST(BuildBearing, EveryImplantTemplateHasTheTurningPartsKeys) {
  Config c = Config::Defaults();
  c.Set("implant.type=\"mesh\"");
  EXPECT_TRUE(c.Has("implant.bearing.mobile"));
  EXPECT_TRUE(c.Has("implant.ml_spring.points_femur_mm"));
  c.Set("implant.bearing.mobile=true");
  EXPECT_TRUE(c.Bool("implant.bearing.mobile"));
}

TEST(BuildBearing, AConfigurationStoredBeforeTheTurningPartsBuildsWithTheirDefaults) {
  // A result file's configuration from before data/implant_bearing.toml: without its tables.
  std::istringstream lines(Config::Defaults().ToToml());
  std::string line, old_text;
  bool dropped = false;
  while (std::getline(lines, line)) {
    if (!line.empty() && line.front() == '[') {
      dropped = line.rfind("[implant.bearing", 0) == 0 || line.rfind("[implant.pin", 0) == 0 ||
                line.rfind("[implant.ml_spring", 0) == 0;
    }
    if (!dropped) old_text += line + "\n";
  }
  Config stored;
  stored.MergeToml(old_text, "stored", true);
  EXPECT_FALSE(stored.Has("implant.bearing.mobile"));
  EXPECT_NE(ErrorOf([&] { BuildModel(stored); }).find("implant.bearing"), std::string::npos);
  stored.AddMissingSharedKeys();
  const Model m = BuildModel(stored);
  EXPECT_FALSE(m.active[kBearingRotation]);
  // Keys it has stay as they are.
  Config mobile = Config::Defaults();
  mobile.Set("implant.bearing.mobile=true");
  mobile.AddMissingSharedKeys();
  EXPECT_TRUE(mobile.Bool("implant.bearing.mobile"));
}

TEST(BuildBearing, AMobileBearingBendRunsWithItsInsertTurning) {
  // The PCR's dished plateaus carry the insert with the femur: it turns, within its stop.
  Config c = Config::Defaults();
  c.Set("implant.bearing.mobile=true");
  c.Set("implant.bearing.stop_deg=15");
  c.Set("implant.bearing.friction_coefficient=0.05");
  c.Set("activity.end_flexion_deg=60");
  c.Set("activity.duration_s=2.0");
  c.Set("activity.blend_s=0.4");
  const Model m = BuildModel(c);
  const SimulationResult r = Simulate(m);
  ASSERT_EQ(r.status, RunStatus::kCompleted) << r.reason;
  const std::vector<double>& theta = r.Find("bearing_rotation_deg")->values;
  const auto [lo, hi] = std::minmax_element(theta.begin(), theta.end());
  EXPECT_GT(*hi - *lo, 0.01) << "the insert turns";
  EXPECT_LT(std::max(std::abs(*lo), std::abs(*hi)), 20.0);
  std::printf("mobile bearing over 0-60 deg: rotation %.3f..%.3f deg, settle: %s\n", *lo, *hi,
              r.settle.message.c_str());
}

}  // namespace
}  // namespace genu
