// The mobile bearing, the hinge pin and the ML spring (engine/bearing.h, engine/bearing.cc,
// engine/ml_spring.cc) on small knees built inline, against hand values: a free insert turns
// at a constant rate, a stop holds a steady torque at theta_stop + tau / k, the friction torque's
// sign and size and the load it acts under, the ML spring's force, and held coordinates staying
// exactly where they were.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

#include "engine/bearing.h"
#include "engine/forward.h"
#include "engine/integrator.h"
#include "engine/kinematics.h"
#include "engine/model.h"
#include "engine/workspace.h"

namespace genu {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

BodyInertia Body(double mass_kg, const Eigen::Vector3d& com, const Eigen::Vector3d& principal) {
  BodyInertia b;
  b.mass_kg = mass_kg;
  b.p_BoBcm_B = com;
  b.inertia_Bcm_B = principal.asDiagonal();
  return b;
}

// A knee whose foot and tibia stand still (no prescribed lean), with the tray tilted by a 6 deg
// slope and 3 deg of varus, and a mobile insert of 0.05 kg whose centre of mass lies on the
// bearing's axis (off the tray's origin). Nothing touches the insert: no contact, no
// ligaments. Gravity off, so that the femur and the patella stay where they are.
Model StillKnee() {
  Model m;
  m.gravity_W.setZero();
  m.bodies[kFoot] = Body(1.0, {0.05, -0.03, 0.0}, {2e-3, 3e-3, 3e-3});
  m.bodies[kTibia] = Body(3.5, {0.01, -0.15, 0.0}, {0.05, 0.006, 0.05});
  m.bodies[kFemur] = Body(8.0, {0.01, 0.2, 0.0}, {0.12, 0.03, 0.11});
  m.bodies[kPatella] = Body(0.4, {-0.01, 0.005, 0.0}, {1e-4, 2e-4, 1.5e-4});
  m.bodies[kPelvis] = Body(25.0, {0.02, 0.3, 0.0}, {1.2, 0.4, 1.1});
  m.p_ToAnkle_T = Eigen::Vector3d(0.0, -0.38, 0.0);
  m.p_FoHip_F = Eigen::Vector3d(0.0, 0.42, 0.0);
  m.R_TI = (Eigen::AngleAxisd(6.0 * kDeg, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(-3.0 * kDeg, Eigen::Vector3d::UnitX()))
               .toRotationMatrix();
  m.p_ToIo_T = Eigen::Vector3d(0.002, 0.001, -0.001);
  m.bearing.p_TrayoAxis_Tray = Eigen::Vector3d(0.004, 0.0, -0.003);
  m.bodies[kInsert] = Body(0.05, {0.004, 0.005, -0.003}, {2e-5, 2.3e-5, 1.5e-5});
  m.active[kBearingRotation] = true;
  m.q_initial[kKneeTy] = 0.03;
  m.q_initial[kPfTx] = 0.045;
  return m;
}

// Runs ws to t_end in control periods of 10 ms.
void RunTo(const Model& m, Workspace& ws, double t_end) {
  IntegratorState state;
  IntegratorStats stats;
  for (double t = 0.01; t <= t_end + 1e-12; t += 0.01) {
    ASSERT_EQ(Integrate(m, ws, t, state, stats), StepStatus::kOk) << "at " << ws.time_s;
  }
}

TEST(Bearing, AFreeInsertTurnsAtItsInitialRate) {
  // No stop, no friction, nothing on the insert: theta(t) = theta0 + omega0 t about the tray's
  // tilted SI axis, and the rest of the knee stays still.
  for (IntegratorKind kind : {IntegratorKind::kDormandPrince45, IntegratorKind::kRosenbrock2}) {
    Model m = StillKnee();
    m.solver.integrator = kind;
    m.q_initial[kBearingRotation] = 0.1;
    Workspace ws(m);
    ws.u[kBearingRotation] = 2.0;
    Forward(m, ws);
    EXPECT_NEAR(ws.qacc[kBearingRotation], 0.0, 1e-12);
    RunTo(m, ws, 0.5);
    EXPECT_NEAR(ws.q[kBearingRotation], 0.1 + 2.0 * 0.5, 1e-9) << static_cast<int>(kind);
    EXPECT_NEAR(ws.u[kBearingRotation], 2.0, 1e-9);
    EXPECT_NEAR(ws.q[kKneeTy], 0.03, 1e-12);
    EXPECT_NEAR(ws.q[kKneeFlexion], 0.0, 1e-12);
    // The insert's axis point stays on the tray's.
    const Eigen::Vector3d a_tray =
        TrayOrigin(m, ws) + TrayRotation(m, ws) * m.bearing.p_TrayoAxis_Tray;
    const BodyKinematics& ins = ws.body[kInsert];
    const Eigen::Vector3d a_insert = ins.p_WoBo_W + ins.R_WB * m.bearing.p_TrayoAxis_Tray;
    EXPECT_LT((a_tray - a_insert).norm(), 1e-15);
    EXPECT_LT((ins.w_WB_W - 2.0 * TrayRotation(m, ws).col(1)).norm(), 1e-9);
  }
}

TEST(Bearing, AConstantTorqueComesToRestAtTheStopPlusTorqueOverStiffness) {
  // A hamstrings fibre of constant 50 N from a point 10 km away along the tray's +X (on the
  // tibia) to the insert 10 mm lateral of the axis turns the insert about +Y with
  // tau = F r cos(theta) (the line's direction changes by less than 1e-8). The stop at 5 deg,
  // k = 10 N m/rad, with near-critical damping: at rest, F r cos(theta) = k (theta - theta_s),
  // within 1 % of theta_s + tau / k.
  Model m = StillKnee();
  m.bodies[kInsert] = Body(0.05, {0.0, 0.005, 0.0}, {2e-5, 2.3e-5, 1.5e-5});
  m.bearing.p_TrayoAxis_Tray.setZero();
  m.R_TI.setIdentity();
  m.p_ToIo_T.setZero();
  const double F = 50.0, r = 0.01, k = 10.0, theta_s = 5.0 * kDeg;
  m.bearing.stop = {theta_s, k, 0.03};
  m.hamstrings_force_N.c = {F};
  MuscleFibre fibre;
  fibre.name = "torque";
  fibre.group = MuscleGroup::kHamstrings;
  fibre.origin = {kTibia, {1e4, 0.0, r}};
  fibre.insertion = {kInsert, {0.0, 0.0, r}};
  fibre.share = 1.0;
  m.muscles = {fibre};
  // A stop that pushes the wrong way would fling the insert off: fail here, not in a long run.
  ASSERT_LT(StopTorque(m.bearing.stop, theta_s + 0.01, 0.0), 0.0) << "the stop pushes back";
  Workspace ws(m);
  Forward(m, ws);
  EXPECT_NEAR(ws.qfrc[kMuscleForce][kBearingRotation], F * r, 1e-9);
  RunTo(m, ws, 0.3);
  // Hand value: theta = theta_s + F r cos(theta) / k, by fixed-point iteration.
  double theta = theta_s + F * r / k;
  for (int i = 0; i < 20; ++i) theta = theta_s + F * r * std::cos(theta) / k;
  EXPECT_NEAR(ws.q[kBearingRotation], theta, 1e-7);
  EXPECT_NEAR(ws.q[kBearingRotation], theta_s + F * r / k, 0.01 * (F * r / k));
  EXPECT_NEAR(ws.u[kBearingRotation], 0.0, 1e-6);
  // The stop holds the fibre's torque: the tray's moment on the insert about the axis.
  Forward(m, ws);
  ComputeReactions(m, ws);
  EXPECT_NEAR(ws.bearing_stop_torque_N_m, -F * r * std::cos(theta), 1e-6);
  const Eigen::Vector3d n = TrayRotation(m, ws).col(1);
  EXPECT_NEAR(ws.tray_moment_on_insert_N_m.dot(n), ws.bearing_stop_torque_N_m, 1e-9);
  EXPECT_NEAR(ws.qfrc[kBearingForce][kBearingRotation], ws.bearing_stop_torque_N_m, 1e-12);
}

TEST(Bearing, TheStopPushesBackOnEitherSideAndNotWithin) {
  const RotationalStop stop{10.0 * kDeg, 2.0, 0.5};
  EXPECT_EQ(StopTorque(stop, 9.0 * kDeg, 3.0), 0.0);
  EXPECT_EQ(StopTorque(stop, -9.0 * kDeg, -3.0), 0.0);
  EXPECT_NEAR(StopTorque(stop, 12.0 * kDeg, 0.0), -2.0 * 2.0 * kDeg, 1e-15);
  EXPECT_NEAR(StopTorque(stop, -12.0 * kDeg, 0.0), 2.0 * 2.0 * kDeg, 1e-15);
  EXPECT_NEAR(StopTorque(stop, 12.0 * kDeg, 0.1), -2.0 * 2.0 * kDeg - 0.05, 1e-15);
  EXPECT_EQ(StopTorque(RotationalStop{}, 3.0, 1.0), 0.0);  // no stop
}

TEST(Bearing, FrictionOpposesTheInsertsRateUnderTheFemursLoad) {
  // mu 0.05, r_eff 20 mm, omega_0 1 deg/s, under the 1000 N the femur presses the insert onto
  // the tray with: 1 N m against a rate far above omega_0, tanh(1) N m at omega_0.
  Model m = StillKnee();
  m.bearing.friction_coefficient = 0.05;
  m.bearing.friction_radius_m = 0.02;
  m.bearing.friction_rate_rad_per_s = 1.0 * kDeg;
  EXPECT_NEAR(FrictionTorque(m.bearing, 1000.0, 0.5), -1.0, 1e-12);
  EXPECT_NEAR(FrictionTorque(m.bearing, 1000.0, -1.0 * kDeg), std::tanh(1.0), 1e-15);
  EXPECT_EQ(FrictionTorque(m.bearing, 1000.0, 0.0), 0.0);

  Workspace ws(m);
  ws.u[kBearingRotation] = 0.5;
  ComputeKinematics(m, ws);
  for (BodyWrenches& w : ws.wrench) w.Clear();
  const Eigen::Vector3d n = TrayRotation(m, ws).col(1);
  // The femur's push: 1000 N into the tray along its SI axis, and 300 N across it.
  ws.wrench[kContactForce].force_N[kInsert] = -1000.0 * n + 300.0 * TrayRotation(m, ws).col(0);
  ComputeBearing(m, ws);
  EXPECT_NEAR(ws.bearing_normal_force_N, 1000.0, 1e-9);
  EXPECT_NEAR(ws.bearing_friction_torque_N_m, -1.0, 1e-9);
  EXPECT_LT((ws.wrench[kBearingForce].moment_N_m[kInsert] + n).norm(), 1e-9);
  EXPECT_LT((ws.wrench[kBearingForce].moment_N_m[kTibia] - n).norm(), 1e-9);
  // Lifted off the tray: no load, no friction.
  ws.wrench[kContactForce].force_N[kInsert] = 1000.0 * n;
  ComputeBearing(m, ws);
  EXPECT_EQ(ws.bearing_normal_force_N, 0.0);
  EXPECT_EQ(ws.bearing_friction_torque_N_m, 0.0);
}

TEST(MlSpring, ForceAlongTheInsertsMlAxisByHand) {
  // Tibia and tray at the ground frame, the insert turned by 0.1 rad about Y, the femur moved
  // by (10, 0, 2) mm; the femoral point (0, 0, 20) mm coincided with the insert point
  // (0, 0, 20) mm. In the insert frame the point is at z = sin(0.1) 10 mm + cos(0.1) 22 mm, so
  // d = 2.888425 mm and, with K = 20 N/mm and c = 0.1 N s/mm at a femoral ML rate of
  // 0.1 m/s (d_dot = cos(0.1) 0.1 m/s), f = -(57.7685 + 9.95004) N along the insert's Z.
  Model m = StillKnee();
  m.p_ToAnkle_T.setZero();
  m.R_TI.setIdentity();
  m.p_ToIo_T.setZero();
  m.bearing.p_TrayoAxis_Tray.setZero();
  m.ml_spring.stiffness_N_per_m = 2e4;
  m.ml_spring.damping_N_s_per_m = 100.0;
  m.ml_spring.p_FoPoint_F = {{0.0, 0.0, 0.02}};
  m.ml_spring.p_IoPoint0_I = {{0.0, 0.0, 0.02}};
  Workspace ws(m);
  ws.q.setZero();
  ws.q[kBearingRotation] = 0.1;
  ws.q[kKneeTx] = 0.01;
  ws.q[kKneeTz] = 0.002;
  ws.u.setZero();
  ws.u[kKneeTz] = 0.1;
  ComputeKinematics(m, ws);
  ComputeMlSpring(m, ws);
  const double d = std::sin(0.1) * 0.01 + std::cos(0.1) * 0.022 - 0.02;
  EXPECT_NEAR(d, 2.888425e-3, 1e-9);
  const double f = -(2e4 * d + 100.0 * std::cos(0.1) * 0.1);
  EXPECT_NEAR(f, -(57.7685 + 9.95004), 1e-3);
  EXPECT_NEAR(ws.ml_spring_force_N, f, 1e-9);
  const Eigen::Vector3d n(std::sin(0.1), 0.0, std::cos(0.1));
  const BodyWrenches& w = ws.wrench[kMlSpringForce];
  EXPECT_LT((w.force_N[kFemur] - f * n).norm(), 1e-9);
  EXPECT_LT((w.force_N[kInsert] + f * n).norm(), 1e-9);
  // Applied at the femoral point (0.01, 0, 0.022) m: moments about each origin.
  const Eigen::Vector3d x(0.01, 0.0, 0.022);
  EXPECT_LT((w.moment_N_m[kFemur] - (x - ws.body[kFemur].p_WoBo_W).cross(f * n)).norm(), 1e-9);
  EXPECT_LT((w.moment_N_m[kInsert] + x.cross(f * n)).norm(), 1e-9);
}

TEST(MlSpring, IsTheGradientOfItsEnergyOnEveryCoordinate) {
  // Without damping, the generalised force is -dV/dq with V = K d^2 / 2 on every coordinate,
  // the bearing's included.
  Model m = StillKnee();
  m.ml_spring.stiffness_N_per_m = 2e4;
  m.ml_spring.p_FoPoint_F = {{0.0, 0.0, 0.02}, {0.003, -0.002, -0.021}};
  m.ml_spring.p_IoPoint0_I = {{0.001, 0.0, 0.019}, {0.0, -0.001, -0.02}};
  auto energy = [&](const VectorQ& q) {
    Workspace ws(m);
    ws.q = q;
    ws.u.setZero();
    ComputeKinematics(m, ws);
    ComputeMlSpring(m, ws);
    double v = 0.0;
    const BodyKinematics &f = ws.body[kFemur], &ins = ws.body[kInsert];
    for (size_t i = 0; i < m.ml_spring.p_FoPoint_F.size(); ++i) {
      const Eigen::Vector3d x = f.p_WoBo_W + f.R_WB * m.ml_spring.p_FoPoint_F[i];
      const double d =
          (ins.R_WB.transpose() * (x - ins.p_WoBo_W) - m.ml_spring.p_IoPoint0_I[i]).z();
      v += 0.5 * m.ml_spring.stiffness_N_per_m * d * d;
    }
    return v;
  };
  VectorQ q = m.q_initial;
  q[kKneeFlexion] = 0.4;
  q[kKneeRotation] = 0.1;
  q[kKneeTz] = 0.003;
  q[kBearingRotation] = -0.15;
  Workspace ws(m);
  ws.q = q;
  ws.u.setZero();
  Forward(m, ws);
  for (int j = 0; j < kNq; ++j) {
    if (!m.active[j]) continue;
    VectorQ qp = q, qm = q;
    qp[j] += 1e-7;
    qm[j] -= 1e-7;
    const double expected = -(energy(qp) - energy(qm)) / 2e-7;
    EXPECT_NEAR(ws.qfrc[kMlSpringForce][j], expected, 1e-5 * std::max(1.0, std::abs(expected)))
        << CoordinateName(j);
  }
  EXPECT_NE(ws.qfrc[kMlSpringForce][kBearingRotation], 0.0);
}

TEST(Bearing, HeldCoordinatesStayExactlyAtTheirInitialValues) {
  // The bearing and the pin held at nonzero angles while the knee moves under gravity and
  // a turned insert: both integrators leave them, and their speeds, exactly as they were.
  for (IntegratorKind kind : {IntegratorKind::kDormandPrince45, IntegratorKind::kRosenbrock2}) {
    Model m = StillKnee();
    m.solver.integrator = kind;
    m.gravity_W = Eigen::Vector3d(0.0, -9.81, 0.0);
    m.active[kBearingRotation] = false;
    m.q_initial[kBearingRotation] = 0.1;
    m.q_initial[kPinRotation] = -0.2;
    m.bodies[kPin] = Body(0.09, {0.001, 0.0, 0.0}, {3e-5, 2.5e-6, 3e-5});
    m.ml_spring.stiffness_N_per_m = 2e4;  // a load on the held insert
    m.ml_spring.p_FoPoint_F = {{0.0, 0.0, 0.02}};
    m.ml_spring.p_IoPoint0_I = {{0.0, 0.0, 0.025}};
    Workspace ws(m);
    ws.u[kKneeFlexion] = 1.0;
    Forward(m, ws);
    EXPECT_EQ(ws.qacc[kBearingRotation], 0.0);
    EXPECT_EQ(ws.qacc[kPinRotation], 0.0);
    EXPECT_EQ(ws.qfrc_applied[kBearingRotation], 0.0);
    RunTo(m, ws, 0.1);
    EXPECT_GT(std::abs(ws.q[kKneeTy] - 0.03), 1e-3) << "the knee moved";
    EXPECT_EQ(ws.q[kBearingRotation], 0.1);
    EXPECT_EQ(ws.q[kPinRotation], -0.2);
    EXPECT_EQ(ws.u[kBearingRotation], 0.0);
    EXPECT_EQ(ws.u[kPinRotation], 0.0);
    // The held insert is turned by its held angle.
    const Eigen::Matrix3d R_TrayI = TrayRotation(m, ws).transpose() * ws.body[kInsert].R_WB;
    EXPECT_LT((R_TrayI - Eigen::Matrix3d(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()))).norm(),
              1e-14);
  }
}

TEST(HingePin, ThePinTurnsFreelyAndStopsAtItsStop) {
  // The pin body (0.09 kg, its centre of mass on its own axis) turns freely about the tray's
  // SI axis through its axis point, then its stop turns it back: with no damping it swings
  // between +-(the angle its kinetic energy reaches), omega0^2 I = k (theta_max - theta_s)^2.
  Model m = StillKnee();
  m.active[kBearingRotation] = false;
  m.active[kPinRotation] = true;
  m.pin.p_TrayoAxis_Tray = Eigen::Vector3d(-0.006, 0.0, 0.002);
  m.pin.stop = {0.2, 0.5, 0.0};
  const double I = 2.5e-6;
  m.bodies[kPin] = Body(0.09, m.pin.p_TrayoAxis_Tray, {3e-5, I, 3e-5});
  m.solver.integrator = IntegratorKind::kDormandPrince45;
  m.solver.relative_tolerance = 1e-10;
  m.solver.absolute_tolerance = 1e-12;
  m.solver.absolute_tolerance_speed = 1e-10;
  ASSERT_LT(StopTorque(m.pin.stop, 0.21, 0.0), 0.0) << "the stop pushes back";
  Workspace ws(m);
  ws.u[kPinRotation] = 1.0;
  Forward(m, ws);
  EXPECT_NEAR(ws.qacc[kPinRotation], 0.0, 1e-12);
  // Free: 0.1 s at 1 rad/s.
  RunTo(m, ws, 0.1);
  EXPECT_NEAR(ws.q[kPinRotation], 0.1, 1e-9);
  // Into the stop and back: the largest angle and the rate on return.
  double theta_max = 0.0;
  IntegratorState state;
  IntegratorStats stats;
  for (int k = 1; k <= 2000 && ws.u[kPinRotation] > -0.999; ++k) {
    ASSERT_EQ(Integrate(m, ws, 0.1 + 1e-4 * k, state, stats), StepStatus::kOk);
    theta_max = std::max(theta_max, ws.q[kPinRotation]);
  }
  EXPECT_NEAR(theta_max, 0.2 + std::sqrt(I / 0.5) * 1.0, 1e-5);
  EXPECT_NEAR(ws.u[kPinRotation], -1.0, 1e-3);
}

}  // namespace
}  // namespace genu
