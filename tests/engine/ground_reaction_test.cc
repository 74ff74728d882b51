// The ground-up loading's pieces (engine/ground_reaction.h): the centre of pressure and free
// moment recovered from the splined wrench, bottom-up Newton-Euler through foot and shank
// against hand calculations, and, on subject JW's trials in shared/data (skipped without
// them), the registration of the laboratory frame: in stance the measured CoP lies under the
// model's foot.
#include "engine/ground_reaction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "engine/forward.h"
#include "engine/workspace.h"
#include "model/config.h"
#include "model/model_builder.h"
#include "tests/shared_data.h"

namespace genu {
namespace {

using test::SharedData;

CubicSpline Constant(double v) { return CubicSpline({0.0, 1.0, 2.0}, {v, v, v}); }

// A force F = (30, 600, -20) N at the CoP c = (0.12, 0, 0.05) m on the floor (height 0) with a
// free moment T = 1.5 N m about the vertical: M_O = c x F + T e_y
//   c x F = (0*(-20) - 0.05*600, 0.05*30 - 0.12*(-20), 0.12*600 - 0*30) = (-30, 3.9, 72),
// so M_O = (-30, 5.4, 72) N m. At() must give c and T back.
TEST(GroundReaction, CentreOfPressureAndFreeMomentFromTheWrench) {
  GroundReaction g;
  const double F[3] = {30.0, 600.0, -20.0}, M[3] = {-30.0, 5.4, 72.0};
  for (int a = 0; a < 3; ++a) {
    g.force_N[a] = Constant(F[a]);
    g.moment_N_m[a] = Constant(M[a]);
  }
  const GroundReaction::Sample s = g.At(0.5);
  ASSERT_TRUE(s.contact);
  EXPECT_NEAR(s.cop_W.x(), 0.12, 1e-12);
  EXPECT_NEAR(s.cop_W.y(), 0.0, 1e-12);
  EXPECT_NEAR(s.cop_W.z(), 0.05, 1e-12);
  EXPECT_NEAR(s.free_moment_N_m, 1.5, 1e-12);
  // On a support plane at h = 0.03 m (a step): c = (0.12, 0.03, 0.05) m gives
  //   c x F = (0.03*(-20) - 0.05*600, 0.05*30 - 0.12*(-20), 0.12*600 - 0.03*30)
  //         = (-30.6, 3.9, 71.1), so M_O = (-30.6, 5.4, 71.1) N m.
  GroundReaction step = g;
  step.support_height_m = 0.03;
  const double M_step[3] = {-30.6, 5.4, 71.1};
  for (int a = 0; a < 3; ++a) step.moment_N_m[a] = Constant(M_step[a]);
  const GroundReaction::Sample t = step.At(0.5);
  EXPECT_NEAR(t.cop_W.x(), 0.12, 1e-12);
  EXPECT_NEAR(t.cop_W.y(), 0.03, 1e-12);
  EXPECT_NEAR(t.cop_W.z(), 0.05, 1e-12);
  EXPECT_NEAR(t.free_moment_N_m, 1.5, 1e-12);
  // Below the threshold there is no CoP.
  g.force_N[1] = Constant(10.0);
  EXPECT_FALSE(g.At(0.5).contact);
  EXPECT_TRUE(std::isnan(g.At(0.5).cop_W.x()));
}

// Static pose of the default model at full extension (the tibia upright, at rest): bottom-up
// Newton-Euler reduces to statics of foot, tibia and insert.
//  1. A vertical ground force equal to their weight through their common centre of mass
//     leaves the knee unloaded: zero force and moment.
//  2. Adding P = 500 N vertical at d = 0.1 m behind the knee centre (ground X) on the floor
//     adds an external flexion moment P d = 50 N m (the CoP behind the knee flexes it), an
//     external compressive force of P along the tibia (-Y_T) and no other moment.
TEST(GroundReaction, BottomUpNewtonEulerAgainstStatics) {
  const Model model = BuildModel(Config::Defaults());
  Workspace ws(model);
  ws.q = model.q_initial;
  ws.u.setZero();
  ws.time_s = 0.0;
  ComputeKinematics(model, ws);
  ws.qacc.setZero();
  // Upright, at rest: the bias accelerations vanish.
  ASSERT_LT(ws.body[kTibia].a_bias_Bcm_W.norm(), 1e-12);
  double mass = 0.0;
  Eigen::Vector3d moment_cm = Eigen::Vector3d::Zero();
  for (int b : {kFoot, kToes, kTibia, kInsert}) {
    mass += model.bodies[b].mass_kg;
    moment_cm += model.bodies[b].mass_kg * ws.body[b].p_WoBcm_W;
  }
  const Eigen::Vector3d cm = moment_cm / mass;
  GroundReaction::Sample g;
  g.force_N = Eigen::Vector3d(0.0, mass * 9.81, 0.0);
  g.moment_N_m = cm.cross(g.force_N);
  KneeLoad k = KneeLoadFromGround(model, ws, g);
  EXPECT_LT(k.force_N.norm(), 1e-9);
  EXPECT_LT(k.moment_N_m.norm(), 1e-9);

  const Eigen::Vector3d knee = ws.body[kTibia].p_WoBo_W;
  const Eigen::Vector3d cop(knee.x() - 0.1, 0.0, knee.z());
  const Eigen::Vector3d P(0.0, 500.0, 0.0);
  g.force_N += P;
  g.moment_N_m += cop.cross(P);
  k = KneeLoadFromGround(model, ws, g);
  // The tibia frame is upright at full extension (lean 0), so the tibia's axes are W's.
  ASSERT_LT((ws.body[kTibia].R_WB - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(k.external_flexion_moment_N_m, 50.0, 1e-9);
  EXPECT_NEAR(k.external_adduction_moment_N_m, 0.0, 1e-9);
  EXPECT_NEAR(k.external_rotation_moment_N_m, 0.0, 1e-9);
  EXPECT_NEAR(k.external_force_T_N.y(), 500.0, 1e-9);  // the ground pushes the shank up
  EXPECT_NEAR(k.external_force_T_N.x(), 0.0, 1e-9);
  // A CoP medial of the knee (-Z) in the same way gives an external adduction (varus) moment.
  g.moment_N_m -= cop.cross(P);
  g.moment_N_m += Eigen::Vector3d(knee.x(), 0.0, knee.z() - 0.04).cross(P);
  k = KneeLoadFromGround(model, ws, g);
  EXPECT_NEAR(k.external_adduction_moment_N_m, 20.0, 1e-9);
  EXPECT_NEAR(k.external_flexion_moment_N_m, 0.0, 1e-9);
}

// JW's run files with force plates: the registration's residual is small, and wherever the
// plates carry a fifth of body weight the CoP lies under the model's foot: along the foot
// between 30 mm behind its heel point and 60 mm ahead of its forefoot (metatarsal-head) point,
// and within 40 mm of the foot's axis (the data README: CoP within 19-59 mm of the heel-toe
// marker line, 95 % within 35 mm).
class RegisteredTrial : public ::testing::TestWithParam<const char*> {};

TEST_P(RegisteredTrial, CentreOfPressureLiesUnderTheModelsFoot) {
  const std::string run = std::string(GENU_SOURCE_DIR) + "/data/validation/" + GetParam();
  if (!std::filesystem::exists(SharedData() + "/gc4-jw/trials/ngait_og3/ground_reaction.csv")) {
    GTEST_SKIP() << "no ground reaction data under " << SharedData() << " (set GENU_SHARED_DATA)";
  }
  Config c = Config::Defaults();
  c.MergeFile(run);
  const Model model = BuildModel(c);
  ASSERT_FALSE(model.ground_reaction.empty());
  const LabRegistration& reg = model.ground_reaction.registration;
  EXPECT_GT(reg.frames, 10);
  EXPECT_LT(reg.residual_rms_m, 0.02) << reg.method;
  // genu check states the transform and the residual.
  const std::string text = DescribeGroundReaction(model.ground_reaction);
  EXPECT_NE(text.find("registration " + reg.method), std::string::npos) << text;
  EXPECT_NE(text.find("residual RMS"), std::string::npos) << text;
  Workspace ws(model);
  ws.q = model.q_initial;
  ws.u.setZero();
  int checked = 0;
  for (double t = 0.0; t <= model.flexion.duration_s; t += 0.01) {
    const GroundReaction::Sample g = model.ground_reaction.At(model.timed.trial_start_s + t);
    if (g.force_N.y() < 0.2 * model.body_weight_N) continue;
    ws.time_s = t;
    ComputeKinematics(model, ws);
    const BodyKinematics& foot = ws.body[kFoot];
    const Eigen::Vector3d heel = foot.p_WoBo_W + foot.R_WB * model.timed.p_FootoHeel_Foot;
    const Eigen::Vector3d fore = foot.p_WoBo_W + foot.R_WB * model.timed.p_FootoForefoot_Foot;
    Eigen::Vector3d axis = fore - heel;
    axis.y() = 0.0;
    const double length = axis.norm();
    axis /= length;
    Eigen::Vector3d rel = g.cop_W - heel;
    rel.y() = 0.0;
    const double along = rel.dot(axis);
    const double across = (rel - along * axis).norm();
    EXPECT_GT(along, -0.03) << "t = " << t;
    EXPECT_LT(along, length + 0.06) << "t = " << t;
    EXPECT_LT(across, 0.04) << "t = " << t;
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

INSTANTIATE_TEST_SUITE_P(JW, RegisteredTrial,
                         ::testing::Values("jw_2legsquat1.toml", "jw_ngait_og3.toml"));

// The hip closure at rest at the start: its force less the knee's bottom-up force is the
// femur's and patella's weight, (m_femur + m_patella) 9.81 N upward, within tolerance_N.
// qacc starts at zero: a flexion-driven model's shank follows the flexion, and the bottom-up
// sum reads its acceleration from qacc (measured activities, the only ones loaded from the
// ground, prescribe the shank in time).
void ExpectHipClosureIsTheThighsWeight(const Model& model, double tolerance_N) {
  Workspace ws(model);
  ws.q = model.q_initial;
  ws.u.setZero();
  ws.qacc.setZero();
  ws.time_s = 0.0;
  Forward(model, ws);
  ASSERT_TRUE(ws.knee_load_ground_up.force_N.allFinite()) << ws.knee_load_ground_up.force_N;
  ASSERT_TRUE(ws.hip_closure_force_N.allFinite()) << ws.hip_closure_force_N;
  const double weight = (model.bodies[kFemur].mass_kg + model.bodies[kPatella].mass_kg) * 9.81;
  const Eigen::Vector3d excess = ws.hip_closure_force_N - ws.knee_load_ground_up.force_N;
  EXPECT_NEAR(excess.y(), weight, tolerance_N);
  EXPECT_NEAR(excess.x(), 0.0, tolerance_N);
  EXPECT_NEAR(excess.z(), 0.0, tolerance_N);
}

// The hip closure (docs/ground_up_loads.md) at the squat's quiet start, at rest: the thigh's
// tracked momentum rate is only its weight, so the closure's force less the knee's is the
// femur's and patella's weight, (m_femur + m_patella) 9.81 N upward, by hand from the model's
// masses (within 2 N: the desired flexion's acceleration there is small but not zero).
TEST(GroundReaction, HipClosureCarriesTheThighsWeightAboveTheKneesLoad) {
  if (!std::filesystem::exists(SharedData() + "/gc4-jw/trials/2legsquat1/ground_reaction.csv")) {
    GTEST_SKIP() << "no ground reaction data under " << SharedData() << " (set GENU_SHARED_DATA)";
  }
  Config c = Config::Defaults();
  c.MergeFile(std::string(GENU_SOURCE_DIR) + "/data/validation/jw_2legsquat1.toml");
  const Model model = BuildModel(c);
  ASSERT_EQ(model.load, ActivityLoad::kGroundReaction);
  ExpectHipClosureIsTheThighsWeight(model, 2.0);
}

// The same on the default model at rest with a constant 600 N vertical ground reaction under
// its foot (no data needed): the default bend starts at rest, so its desired flexion
// acceleration is zero, and the closure's force less the knee's is exactly the thigh's weight.
TEST(GroundReaction, HipClosureOnTheDefaultModelIsTheThighsWeightAboveTheKnee) {
  Model model = BuildModel(Config::Defaults());
  model.load = ActivityLoad::kGroundReaction;
  model.posture.hip = true;
  model.hip_spring = HipSpring{};
  const double F[3] = {0.0, 600.0, 0.0}, M[3] = {0.0, 0.0, 600.0 * 0.05};  // CoP 50 mm ahead
  for (int a = 0; a < 3; ++a) {
    model.ground_reaction.force_N[a] = Constant(F[a]);
    model.ground_reaction.moment_N_m[a] = Constant(M[a]);
  }
  const double weight = (model.bodies[kFemur].mass_kg + model.bodies[kPatella].mass_kg) * 9.81;
  ExpectHipClosureIsTheThighsWeight(model, 1e-9 * weight);
}

TEST(GroundReaction, BadInputNamesTheKeyAndTheRule) {
  const std::string grf = SharedData() + "/gc4-jw/trials/2legsquat1/ground_reaction.csv";
  if (!std::filesystem::exists(grf)) GTEST_SKIP() << "no " << grf;
  Config c = Config::Defaults();
  c.MergeFile(std::string(GENU_SOURCE_DIR) + "/data/validation/jw_2legsquat1.toml");
  auto message = [&](const std::string& assignment) {
    Config d = c;
    d.Set(assignment);
    try {
      BuildModel(d);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("activity.load=\"gravity\"").find("activity.load"), std::string::npos);
  EXPECT_NE(message("activity.ground_reaction.foot=\"middle\"").find("valid values"),
            std::string::npos);
  EXPECT_NE(message("activity.ground_reaction.plates=\"right_fp9\"").find("right_fp9"),
            std::string::npos);
  EXPECT_NE(message("activity.ground_reaction.registration=\"guess\"").find("registration"),
            std::string::npos);
  Config e = Config::Defaults();
  e.MergeFile(std::string(GENU_SOURCE_DIR) + "/data/validation/jw_2legsquat1.toml");
  e.Set("activity.ground_reaction.csv=\"\"");
  e.Set("activity.load=\"ground_reaction\"");
  try {
    BuildModel(e);
    ADD_FAILURE() << "a ground-up load without plates was accepted";
  } catch (const ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("activity.ground_reaction.csv"), std::string::npos);
  }
}

}  // namespace
}  // namespace genu
