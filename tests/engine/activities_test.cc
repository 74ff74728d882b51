// The activities of MODEL.md §7 as data (data/activities/, docs/activities.md): every one runs
// from a settled start and tracks its flexion profile; the squat's turn-around, the lunge's heel
// lift, the stance phases' tables, pivots, torso-mass windows and pelvis rotation, and the
// gastrocnemius's length over the ankle, each against a hand value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string>

#include "engine/controller.h"
#include "engine/forward.h"
#include "engine/simulate.h"
#include "model/balance.h"
#include "model/config.h"
#include "model/model_builder.h"

namespace genu {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Config ActivityConfig(const std::string& activity, const std::string& extra = "") {
  Config c = Config::Defaults();
  c.MergeToml("[activity]\ntype = \"" + activity + "\"\n" + extra, "test", false);
  return c;
}

struct ActivityRun {
  Model model;
  SimulationResult result;
};

const ActivityRun& ActivityOf(const std::string& activity) {
  static std::map<std::string, ActivityRun> cache;
  auto it = cache.find(activity);
  if (it == cache.end()) {
    ActivityRun r;
    r.model = BuildModel(ActivityConfig(activity));
    r.result = Simulate(r.model);
    it = cache.emplace(activity, std::move(r)).first;
  }
  return it->second;
}

const std::vector<double>& Series(const ActivityRun& r, const std::string& name) {
  const Channel* c = r.result.Find(name);
  if (!c) throw std::logic_error("no channel " + name);
  return c->values;
}

class EveryActivity : public testing::TestWithParam<std::string> {};

// MODEL.md §7 and the activities' done-when: each runs to completion for the default PCR and the
// reference subject from a settled start, and tracks its desired flexion within 2 deg after the
// first 5 % of the activity.
TEST_P(EveryActivity, RunsFromASettledStartAndTracksItsFlexionWithin2Deg) {
  const ActivityRun& r = ActivityOf(GetParam());
  ASSERT_EQ(r.result.status, RunStatus::kCompleted) << r.result.reason;
  EXPECT_EQ(r.result.OutcomeValue("settle_converged"), 1.0) << r.result.reason;
  const std::vector<double>& pct = Series(r, "activity_pct");
  const std::vector<double>& f = Series(r, "flexion_deg");
  const std::vector<double>& fd = Series(r, "flexion_desired_deg");
  EXPECT_NEAR(pct.back(), 100.0, 1e-6);
  double worst = 0.0;
  for (size_t i = 0; i < f.size(); ++i) {
    if (pct[i] >= 5.0) worst = std::max(worst, std::abs(f[i] - fd[i]));
  }
  EXPECT_LT(worst, 2.0) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Activities, EveryActivity,
                         testing::Values("deep_knee_bend", "squat_to_rise", "chair_rise", "lunge",
                                         "stair_descent", "stair_ascent"));

// Squat to rise: down to the 100 deg turn-around at half the duration, back to standing by the
// end along the same ramp (the profile is symmetric about the turn-around), and the knee follows
// through the turn within 1 deg.
TEST(Activities, TheSquatTurnsAroundAndReturnsToStanding) {
  const ActivityRun& r = ActivityOf("squat_to_rise");
  const FlexionProfile& p = r.model.flexion;
  ASSERT_TRUE(p.turn_around);
  EXPECT_DOUBLE_EQ(p(0.5 * p.duration_s).flexion_deg, 100.0);
  EXPECT_DOUBLE_EQ(p(0.5 * p.duration_s).rate_deg_per_s, 0.0);
  EXPECT_DOUBLE_EQ(p(p.duration_s).flexion_deg, 0.0);
  for (double t : {0.3, 1.1, 2.0, 3.7}) {
    EXPECT_NEAR(p(t).flexion_deg, p(p.duration_s - t).flexion_deg, 1e-9) << t;
    EXPECT_NEAR(p(t).rate_deg_per_s, -p(p.duration_s - t).rate_deg_per_s, 1e-9) << t;
  }
  const std::vector<double>& pct = Series(r, "activity_pct");
  const std::vector<double>& f = Series(r, "flexion_deg");
  const std::vector<double>& fd = Series(r, "flexion_desired_deg");
  for (size_t i = 0; i < f.size(); ++i) {
    if (pct[i] > 40.0 && pct[i] < 60.0) EXPECT_NEAR(f[i], fd[i], 1.0) << pct[i];
  }
  EXPECT_NEAR(f.back(), 0.0, 1.0);
}

// The lunge's heel lift (activity.heel_lift): none below its start flexion; the foot turned heel
// up by the smoothstep of the flexion's progress above it (half the angle halfway), about its
// forefoot point, which stays where the flat foot puts it.
TEST(Activities, TheHeelLiftsAboutTheForefootFromAFlexionByAnAngle) {
  const Model m =
      BuildModel(ActivityConfig("lunge",
                                "[activity.heel_lift]\nangle_deg = 20.0\nstart_flexion_deg = 60.0\n"
                                "full_flexion_deg = 90.0\n"));
  auto foot_at = [&](double flexion_deg) {
    Workspace ws(m);
    ws.q = m.q_initial;
    ws.q[kKneeFlexion] = flexion_deg * kDeg;
    ComputeKinematics(m, ws);
    return ws.body[kFoot];
  };
  auto heel_up_deg = [](const BodyKinematics& foot) {
    return std::atan2(foot.R_WB(0, 1), foot.R_WB(1, 1)) / kDeg;
  };
  auto forefoot = [&](const BodyKinematics& foot) {
    return Eigen::Vector3d(foot.p_WoBo_W + foot.R_WB * m.motion.p_FootoForefoot_Foot);
  };
  const BodyKinematics flat = foot_at(40.0), half = foot_at(75.0), full = foot_at(95.0);
  EXPECT_NEAR(heel_up_deg(flat), 0.0, 1e-12);
  EXPECT_NEAR(heel_up_deg(foot_at(60.0)), 0.0, 1e-12);
  EXPECT_NEAR(heel_up_deg(half), 10.0, 1e-9);  // smoothstep(1/2) = 1/2
  EXPECT_NEAR(heel_up_deg(full), 20.0, 1e-9);
  EXPECT_LT((forefoot(half) - forefoot(flat)).norm(), 1e-12);
  EXPECT_LT((forefoot(full) - forefoot(flat)).norm(), 1e-12);
  // The heel rises: the ankle (the foot origin) goes up by the turn about the forefoot.
  const Eigen::Vector3d r = -m.motion.p_FootoForefoot_Foot;  // forefoot -> ankle, foot frame
  const double c = std::cos(20.0 * kDeg), s = std::sin(20.0 * kDeg);
  EXPECT_NEAR(full.p_WoBo_W.y() - flat.p_WoBo_W.y(), (-s * r.x() + c * r.y()) - r.y(), 1e-12);
}

// The stance phases' tables: curves through their knots over activity % from a start at rest,
// the torso-mass windows in seconds, the forefoot-first contact of the descent at the origin,
// the pelvis's rotation about SI.
TEST(Activities, TheStancePhasesReadTheirTablesOverActivityPercent) {
  const Model d = BuildModel(ActivityConfig("stair_descent"));
  const double T = d.flexion.duration_s;
  EXPECT_DOUBLE_EQ(T, 0.8);
  EXPECT_NEAR(d.timed.desired_flexion_deg(0.4 * T), 30.0, 1e-12);  // the knot at 40 %
  EXPECT_NEAR(d.timed.desired_flexion_deg.Evaluate(0.0).rate, 0.0, 1e-12);
  ASSERT_EQ(d.torso_mass.windows_s.size(), 1u);
  EXPECT_NEAR(d.torso_mass.windows_s[0][0], 0.15 * T, 1e-12);
  EXPECT_NEAR(d.torso_mass.windows_s[0][1], 0.80 * T, 1e-12);
  EXPECT_NEAR(d.torso_mass.Factor(0.5 * T), 2.0, 1e-12);
  EXPECT_NEAR(d.timed.pelvis_rotation_deg(0.0), -4.0, 1e-12);
  // Tibia in ground = its lean on the foot plus the heel rise: the table's value at a knot.
  EXPECT_NEAR(d.timed.tibia_lean_deg(0.5 * T) + d.timed.foot_heel_rise_deg(0.5 * T), 18.0, 1e-6);
  for (double t : {0.0, 0.1, 0.5 * T}) {
    Workspace ws(d);
    ws.q = d.q_initial;
    ws.time_s = t;
    ComputeKinematics(d, ws);
    const Eigen::Vector3d fore =
        ws.body[kFoot].p_WoBo_W + ws.body[kFoot].R_WB * d.timed.p_FootoForefoot_Foot;
    EXPECT_LT((fore - d.p_WoGround_W).norm(), 1e-12) << t;  // forefoot first, from the start
  }
  // The ascent turns about its heel, then about the forefoot from heel-off (70 %).
  const Model a = BuildModel(ActivityConfig("stair_ascent"));
  EXPECT_NEAR(a.timed.pivot_switch_s, 0.7 * a.flexion.duration_s, 1e-12);
}

// activity.trunk = "balanced" for an activity of tables (MODEL.md §7.1): at every instant the
// trunk puts the model's centre of mass (the torso-mass factor of the instant included) over the
// midfoot, or over the knee's neutral point where that lies behind it, within the smooth
// minimum's 10 mm and the spline's interpolation between its 0.5 % samples.
TEST(Activities, ABalancedTrunkKeepsTheCentreOfMassOverTheMidfootAtEveryInstant) {
  const Model m = BuildModel(ActivityConfig("stair_ascent", "trunk = \"balanced\"\n"));
  const double T = m.flexion.duration_s;
  int over_midfoot = 0;
  for (double pct : {2.0, 20.0, 40.0, 55.0, 70.0, 90.0}) {
    const double t = pct / 100.0 * T;
    Workspace ws(m);
    ws.q = m.q_initial;
    ws.q[kKneeFlexion] = m.timed.desired_flexion_deg(t) * kDeg;
    ws.time_s = t;
    ComputeKinematics(m, ws);
    const BodyKinematics& foot = ws.body[kFoot];
    const double midfoot = (foot.p_WoBo_W + foot.R_WB * m.p_FootoGround_Foot).x();
    double mass = 0.0, moment = 0.0;
    for (int b = 0; b < kNumBodies; ++b) {
      const double mb = (b == kPelvis ? m.torso_mass.Factor(t) : 1.0) * m.bodies[b].mass_kg;
      mass += mb;
      moment += mb * ws.body[b].p_WoBcm_W.x();
    }
    const double com = moment / mass - midfoot;
    const double neutral = KneeNeutralCentreOfMass(m, ws.q, t);
    EXPECT_NEAR(com, std::min(0.0, neutral), 10e-3) << pct;
    if (neutral > 10e-3) {
      EXPECT_NEAR(com, 0.0, 1e-3) << pct;  // far from the knee's neutral point: over the midfoot
      ++over_midfoot;
    }
  }
  EXPECT_GT(over_midfoot, 0);
}

// The toes (MODEL.md §3) turn on the foot about the metatarsal heads: with the toes up (heel
// strike) they follow the foot, with the heel up they stay flat on the ground, within the 1 deg
// of the smooth minimum between the two (engine/kinematics.cc); their joint stays on the foot.
// Together, flat, the two bodies are the subject's whole foot segment.
TEST(Activities, TheToesFollowTheFootToesUpAndStayFlatHeelUp) {
  const Model m = BuildModel(
      ActivityConfig("stair_ascent", "heel_rise_table_pct_deg = [0.0, -15.0, 100.0, 20.0]\n"));
  auto at = [&](double pct) {
    Workspace ws(m);
    ws.q = m.q_initial;
    ws.time_s = pct / 100.0 * m.flexion.duration_s;
    ComputeKinematics(m, ws);
    return ws;
  };
  auto angle_deg = [](const BodyKinematics& k) {
    return std::atan2(k.R_WB(0, 1), k.R_WB(1, 1)) / kDeg;  // + heel up (about ground -Z)
  };
  const Workspace start = at(0.0), end = at(100.0);
  EXPECT_NEAR(angle_deg(start.body[kFoot]), -15.0, 1e-9);
  EXPECT_NEAR(angle_deg(start.body[kToes]), -15.0, 1.0);
  EXPECT_GT(angle_deg(start.body[kToes]), -15.0);
  EXPECT_NEAR(angle_deg(end.body[kFoot]), 20.0, 1e-9);
  EXPECT_NEAR(angle_deg(end.body[kToes]), 0.0, 1.0);
  for (const Workspace* ws : {&start, &end}) {
    const BodyKinematics& foot = ws->body[kFoot];
    EXPECT_LT((foot.p_WoBo_W + foot.R_WB * m.p_FootoToes_Foot - ws->body[kToes].p_WoBo_W).norm(),
              1e-12);
  }
  // The whole foot: mass, first and second moments of the two bodies with the foot flat.
  const Config c = Config::Defaults();
  const double whole_kg =
      c.Number("subject.body_mass_kg") * c.Number("subject.segments.foot.mass_fraction");
  const BodyInertia& foot = m.bodies[kFoot];
  const BodyInertia& toes = m.bodies[kToes];
  EXPECT_NEAR(foot.mass_kg + toes.mass_kg, whole_kg, 1e-12);
  EXPECT_NEAR(toes.mass_kg / whole_kg, c.Number("subject.segments.toes.foot_mass_share"), 1e-12);
  const Eigen::Vector3d c_whole = c.Vector3("subject.segments.foot.com_mm") * 1e-3;
  const Eigen::Vector3d c_toes = m.p_FootoToes_Foot + toes.p_BoBcm_B;
  EXPECT_LT(((foot.mass_kg * foot.p_BoBcm_B + toes.mass_kg * c_toes) / whole_kg - c_whole).norm(),
            1e-12);
  auto about_origin = [](const BodyInertia& b, const Eigen::Vector3d& c_B) {
    return Eigen::Matrix3d(
        b.inertia_Bcm_B +
        b.mass_kg * (c_B.squaredNorm() * Eigen::Matrix3d::Identity() - c_B * c_B.transpose()));
  };
  const Eigen::Vector3d k = c.Vector3("subject.segments.foot.gyration_radii_mm") * 1e-3;
  BodyInertia whole;
  whole.mass_kg = whole_kg;
  whole.inertia_Bcm_B = (whole_kg * k.cwiseProduct(k)).asDiagonal();
  EXPECT_LT((about_origin(foot, foot.p_BoBcm_B) + about_origin(toes, c_toes) -
             about_origin(whole, c_whole))
                .norm(),
            1e-15);
}

// Tables that break a rule are refused with the key, its value and the rule.
TEST(Activities, ABadTableNamesTheKeyAndTheRule) {
  auto error = [](const std::string& table) {
    try {
      BuildModel(ActivityConfig("stair_ascent", "flexion_table_pct_deg = " + table + "\n"));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("[0.0, 10.0, 100.0]").find("activity.flexion_table_pct_deg"), std::string::npos);
  EXPECT_NE(error("[0.0, 10.0, 100.0]").find("pairs"), std::string::npos);
  EXPECT_NE(error("[0.0, 10.0, 90.0, 20.0]").find("from 0 to 100 %"), std::string::npos);
  EXPECT_NE(error("[0.0, 10.0, 60.0, 5.0, 50.0, 5.0, 100.0, 0.0]").find("increase strictly"),
            std::string::npos);
}

// The gastrocnemius inserts on the calcaneus (the foot body): turning the foot about the ankle
// by theta (heel up, the tibia held upright in ground) moves its insertion on a circle about the
// ankle's Z axis, so that with the femur held its straight length obeys the law of cosines,
// L^2 = A + B cos(theta) + C sin(theta) exactly. Three angles fix A, B, C; two more must follow.
// Plantar flexion (heel up) shortens it.
TEST(Activities, TheGastrocnemiusLengthFollowsTheAnkleByTheLawOfCosines) {
  auto length_at = [](double heel_deg) {
    const std::string h = std::to_string(heel_deg);
    // Tibia upright in ground: its lean on the foot is minus the heel rise.
    const Model m = BuildModel(ActivityConfig(
        "stair_ascent", "heel_rise_table_pct_deg = [0.0, " + h + ", 100.0, " + h + "]\n" +
                            "tibia_lean_table_pct_deg = [0.0, 0.0, 100.0, 0.0]\n"));
    Workspace ws(m);
    ws.q = m.q_initial;
    ws.u.setZero();
    Forward(m, ws);
    for (size_t i = 0; i < m.muscles.size(); ++i) {
      if (m.muscles[i].name == "gastroc_lateral") return ws.fibre_length_m[i];
    }
    throw std::logic_error("no gastroc_lateral");
  };
  const double a0 = 0.0, a1 = 15.0, a2 = -10.0;
  const double L0 = length_at(a0), L1 = length_at(a1), L2 = length_at(a2);
  // Solve [1 cos sin] [A B C]' = L^2 at the three angles (Cramer's rule).
  const double c[3] = {std::cos(a0 * kDeg), std::cos(a1 * kDeg), std::cos(a2 * kDeg)};
  const double s[3] = {std::sin(a0 * kDeg), std::sin(a1 * kDeg), std::sin(a2 * kDeg)};
  const double y[3] = {L0 * L0, L1 * L1, L2 * L2};
  auto det = [](double a, double b, double cc, double d, double e, double f, double g, double h,
                double i) {
    return a * (e * i - f * h) - b * (d * i - f * g) + cc * (d * h - e * g);
  };
  const double D = det(1, c[0], s[0], 1, c[1], s[1], 1, c[2], s[2]);
  const double A = det(y[0], c[0], s[0], y[1], c[1], s[1], y[2], c[2], s[2]) / D;
  const double B = det(1, y[0], s[0], 1, y[1], s[1], 1, y[2], s[2]) / D;
  const double C = det(1, c[0], y[0], 1, c[1], y[1], 1, c[2], y[2]) / D;
  for (double a : {7.0, 25.0}) {
    const double L = length_at(a);
    EXPECT_NEAR(L * L, A + B * std::cos(a * kDeg) + C * std::sin(a * kDeg), 1e-12) << a;
  }
  EXPECT_LT(L1, L0);  // heel up: shorter
  EXPECT_GT(L2, L0);  // toes up: longer
}

}  // namespace
}  // namespace genu
