// The immutable model of one knee: bodies, attachments, force elements, contact geometry,
// the activity and the solver settings. Built once (model/model_builder.cc) and shared
// read-only by every thread; everything that changes during a run lives in a Workspace.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "engine/contact.h"
#include "engine/ground_reaction.h"
#include "engine/ligament.h"
#include "engine/time_series.h"

namespace genu {

// Bodies (docs/frames.md). The tray is part of the tibia; the insert turns on it when the
// bearing is mobile, and the hinge pin (fixed-bearing hinge) turns inside it. The foot is the
// hindfoot and midfoot; the toes turn on it about the metatarsal heads (MODEL.md §3).
enum Body : int { kFoot = 0, kTibia, kInsert, kFemur, kPatella, kPelvis, kPin, kToes, kNumBodies };
const char* BodyName(int body);

// Generalised coordinates (docs/frames.md): femur relative to tibia, patella relative to femur,
// then the insert's and the hinge pin's rotations about the tray's SI axis. Which of them move
// is the model's (Model::active).
enum Coordinate : int {
  kKneeFlexion = 0,
  kKneeAdduction,
  kKneeRotation,
  kKneeTx,
  kKneeTy,
  kKneeTz,
  kPfFlexion,
  kPfTilt,
  kPfSpin,
  kPfTx,
  kPfTy,
  kPfTz,
  kBearingRotation,  // insert relative to the tray, about the tray's Y axis (rad)
  kPinRotation,      // hinge pin relative to the tray, about the tray's Y axis (rad)
  kNumCoordinates
};
const char* CoordinateName(int coordinate);
inline constexpr int kNq = kNumCoordinates;
static_assert(kNq == 14, "Model::active lists every coordinate");

struct BodyInertia {
  double mass_kg = 0.0;
  Eigen::Vector3d p_BoBcm_B = Eigen::Vector3d::Zero();      // centre of mass, m
  Eigen::Matrix3d inertia_Bcm_B = Eigen::Matrix3d::Zero();  // about the COM, kg m^2
};

// c0 + c1 x + c2 x^2 + ..., evaluated by Horner's rule on any scalar.
struct Polynomial {
  std::vector<double> c;
  template <typename S>
  S operator()(S x) const {
    S out(0.0);
    for (auto it = c.rbegin(); it != c.rend(); ++it) out = out * x + S(*it);
    return out;
  }
};

struct Attachment {
  int body = kTibia;
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();  // m, in the body frame
};

// The ligament a bundle belongs to (subject.ligaments.*.ligament). An implant family keeps or
// resects the cruciates and collaterals (implant.retained_ligaments); kPatellar bundles are the
// patellar ligament (engine/inverse.h); no family resects kOther.
enum class LigamentStructure { kAcl, kPcl, kMcl, kLcl, kPatellar, kOther };

struct LigamentBundle {
  std::string name;
  LigamentStructure structure = LigamentStructure::kOther;
  Attachment origin, insertion;
  BlankevoortBundle law;
};

enum class MuscleGroup { kQuadriceps, kHamstrings, kGastrocnemius };

// A cylinder fixed in a body, its axis along the body's Z axis (engine/wrapping.h).
struct WrapCylinder {
  std::string name;
  int body = kFemur;
  Eigen::Vector3d p_BoC_B = Eigen::Vector3d::Zero();  // a point on the axis, m
  double radius_m = 0.0;
};

// A muscle fibre carrying share * (its group's force) along a straight line, or over a wrap
// cylinder (engine/wrapping.h) when wrap_cylinder >= 0.
struct MuscleFibre {
  std::string name;
  MuscleGroup group = MuscleGroup::kQuadriceps;
  Attachment origin, insertion;
  double share = 0.0;
  int wrap_cylinder = -1;  // index into Model::wrap_cylinders, -1 for a straight line
};

// What a contact pair is to the knee: outputs and placement address pairs by role, never by
// position in Model::contacts. Every femur-insert pair is tibiofemoral (the telemetric implant
// measures their sum through the tray); a cam-post pair is one of them.
enum class ContactRole {
  kTibiofemoralLateral,
  kTibiofemoralMedial,
  kCamPost,
  kHinge,  // a hinge's axle in its housing (the insert's ring, or the hinge pin body's slot)
  kPatellofemoral
};
inline bool IsTibiofemoral(ContactRole r) { return r != ContactRole::kPatellofemoral; }

struct ContactPair {
  std::string name;  // the channel prefix: "tf_lateral", "tf_medial", "patellofemoral"
  ContactRole role = ContactRole::kTibiofemoralLateral;
  int cloud_body = kFemur;
  int surface_body = kInsert;
  PointCloud cloud;           // in the cloud body's frame
  PolynomialSurface surface;  // placed in the surface body's frame
  ContactMaterial material;
};

// Desired knee flexion of a flexion-driven activity: a ramp from start to end at a constant
// rate, entered and left with quintic (minimum-jerk) blends so the acceleration is finite.
// With turn_around, the ramp reaches end_deg at half the duration and a second ramp of the same
// shape returns to return_deg by its end (squat to rise): end_deg is then the turn-around.
struct FlexionProfile {
  double start_deg = 0.0, end_deg = 120.0;
  double duration_s = 4.0;  // whole activity
  double blend_s = 0.5;     // each blend
  bool turn_around = false;
  double return_deg = 0.0;
  struct Sample {
    double flexion_deg, rate_deg_per_s, accel_deg_per_s2;
  };
  Sample operator()(double t) const;
};

// The modified PID of MODEL.md §5.2 (incremental: F_Q(t) = max(0, F_Q(t - dt) + F_add)).
struct ControllerGains {
  double kp_N_per_deg = 0.0;
  double ki_N_per_deg_s = 0.0;
  double kd_N_s_per_deg = 0.0;
  double kacc_N_s2_per_deg = 0.0;
  double period_s = 1e-3;
  // How e_acc is measured. false: the state's flexion acceleration at the update (qacc) less
  // the desired one. true: the change of the flexion-rate error (state's rate less desired)
  // over the last control period, divided by the period. Then the increments Kacc e_acc sum to
  // Kacc (e_v(t) - e_v(t0)) / dt_c exactly, a derivative term with no drift; a sample of qacc at
  // the period boundaries is not the period's mean acceleration (the contact's and patella's
  // fast modes answer every step of F_Q within the period), and its bias integrates.
  bool acceleration_from_rates = false;
  // Feed-forward (MODEL.md §7.1): F_Q = F_ff + F_PID, F_ff the inverse solution's quadriceps
  // force (engine/inverse.h) for the knee's ground-up load at the current state, and the
  // incremental PID acting on the remaining flexion error. Needs the ground-up loading.
  bool feedforward = false;
  // The feed-forward's first-order low-pass, s (0: none): the inverse solution follows the
  // contact's moving centre of pressure, which the knee's fast frontal and axial motions shake.
  double feedforward_time_constant_s = 0.0;
};

// Motions prescribed as functions of knee flexion (deg -> deg), MODEL.md §3 and §7.
struct PrescribedMotion {
  Polynomial tibia_lean_deg;     // forward lean of the tibia in ground (about -Z)
  Polynomial trunk_flexion_deg;  // forward flexion of the pelvis and upper body in ground
  // Foot rotation about the foot-ground point, about ground X, Y, Z, for flexion >= start.
  std::array<Polynomial, 3> foot_rotation_deg;
  double foot_start_flexion_deg = 0.0;
  // Heel lift (MODEL.md §7, lunge): from heel_lift_start_deg of knee flexion the foot turns
  // about its forefoot point (p_FootoForefoot_Foot, fixed in ground where the foot puts it),
  // heel up, by heel_lift_deg times the quintic smoothstep of the flexion's progress to
  // heel_lift_full_deg; 0 for none.
  double heel_lift_deg = 0.0;
  double heel_lift_start_deg = 0.0, heel_lift_full_deg = 90.0;
  Eigen::Vector3d p_FootoForefoot_Foot = Eigen::Vector3d::Zero();
};

// Motions prescribed as functions of time (gait-type and measured activities, MODEL.md §3
// and §7). Every spline is of the trial's own clock: activity time t (0 at the start of the
// simulated window) reads them at trial_start_s + t.
struct TimedMotion {
  double trial_start_s = 0.0;
  CubicSpline desired_flexion_deg;  // knee flexion the controller tracks
  CubicSpline foot_heel_rise_deg;   // foot about the ground pivot, + lifts the heel (about -Z)
  CubicSpline tibia_lean_deg;       // tibia relative to the foot, + leans forward (about -Z)
  CubicSpline trunk_flexion_deg;    // pelvis and upper body in ground, + flexes forward (-Z)
  // The pelvis's rotation about ground Y (SI), + toward the operated side's front (stair
  // descent); empty: none.
  CubicSpline pelvis_rotation_deg;
  // Co-contraction as functions of the trial's clock, N; empty: the polynomials of flexion.
  CubicSpline hamstrings_force_N, gastrocnemius_force_N;
  // The foot pivots about the heel (p_FootoHeel_Foot at Model::p_WoGround_W) before
  // pivot_switch_s (activity time) and about the forefoot point from then on; the forefoot's
  // ground point is where the foot puts it at the switch, so the pose stays continuous.
  double pivot_switch_s = 1e300;
  Eigen::Vector3d p_FootoHeel_Foot = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_FootoForefoot_Foot = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_WoForefoot_W = Eigen::Vector3d::Zero();
};

// Upper-body weight shift (MODEL.md §5.5): the pelvis and upper-body mass is multiplied by
// factor inside each window [start, end) of activity time (the contralateral leg swings),
// entered and left over ramp_s with a smoothstep so the equations of motion stay continuous.
struct TorsoMassWindows {
  std::vector<std::array<double, 2>> windows_s;
  double factor = 2.0;
  double ramp_s = 0.02;
  double Factor(double t) const;
};

// The contralateral hip (MODEL.md §5.5): F = -(k (z_hip - z_0) + d dz_hip/dt) W_3 on the
// pelvis at the hip centre, ML only; z_0 is the hip's ML position in the initial pose.
struct HipSpring {
  double stiffness_N_per_m = 0.0;
  double damping_N_s_per_m = 0.0;
  double z0_m = 0.0;
};

// Who holds the prescribed pelvis and tibia (docs/posture_moments.md). With a joint's flag set,
// that joint's muscles hold the body statically, as the hip extensors and abductors hold the
// trunk and the plantarflexors hold the shank in a squat: a moment between the two bodies that
// balances the static loads on the held side (gravity, muscles, the hip spring). Without it,
// the prescription alone holds the body; where the prescription is a function of knee
// flexion its constraint is workless, so the knee pays for the trunk's and shank's work.
struct PostureMoments {
  bool hip = false;    // +M_hip on the pelvis, -M_hip on the femur
  bool ankle = false;  // +M_ankle on the tibia, -M_ankle on the foot
};

enum class ActivityDriver { kFlexion, kTime };

// What loads the leg (MODEL.md §7.1, docs/ground_up_loads.md). kWeights: the segment weights
// above the knee and the prescribed upper body, top-down. kGroundReaction (measured activities
// with force plates): the measured ground reaction acts on the foot at its CoP, and the hip
// closes the balance of the upper chain: the femur receives at the hip centre the wrench that
// makes the knee carry what bottom-up Newton-Euler gives from the same ground reaction.
enum class ActivityLoad { kWeights, kGroundReaction };

enum class IntegratorKind { kDormandPrince45, kRosenbrock2 };

struct SolverSettings {
  IntegratorKind integrator = IntegratorKind::kRosenbrock2;
  double relative_tolerance = 1e-4;
  double absolute_tolerance = 1e-6;        // on q (rad, m)
  double absolute_tolerance_speed = 1e-3;  // on u (rad/s, m/s)
  double max_step_s = 1e-3;
  double output_interval_s = 0.01;
  // Guards: a run ends with a status and a reason when one trips.
  double max_penetration_m = 5e-3;
  double max_flexion_error_deg = 20.0;
  double max_wall_time_s = 600.0;
  // Settling (MODEL.md §8).
  bool settle = true;
  double settle_force_tolerance_N = 5.0;
  double settle_moment_tolerance_N_m = 0.5;
};

// A rotational stop about an SI axis (engine/bearing.h): no torque within +-angle, then
// -k (|theta| - angle) sign(theta) - c theta_dot while beyond it. angle = inf: no stop.
struct RotationalStop {
  double angle_rad = 1e300;
  double stiffness_N_m_per_rad = 0.0;
  double damping_N_m_s_per_rad = 0.0;
};

// The mobile bearing (MODEL.md §3, engine/bearing.h): the insert turns by q[kBearingRotation]
// about the tray's Y axis through p_TrayoAxis_Tray, against a stop and a regularised Coulomb
// friction mu N r_eff tanh(omega / omega_0).
struct MobileBearing {
  Eigen::Vector3d p_TrayoAxis_Tray = Eigen::Vector3d::Zero();  // a point of the axis, m
  RotationalStop stop;
  double friction_coefficient = 0.0;
  double friction_radius_m = 0.0;
  double friction_rate_rad_per_s = 1.0;  // omega_0 of the regularisation
};

// The hinge pin of a fixed-bearing hinge (body kPin): turns by q[kPinRotation] about the tray's
// Y axis through p_TrayoAxis_Tray, against a stop.
struct HingePin {
  Eigen::Vector3d p_TrayoAxis_Tray = Eigen::Vector3d::Zero();
  RotationalStop stop;
};

// The rotating hinge's ML spring (MODEL.md §5.5, engine/ml_spring.h): points fixed in the femur
// paired with coincident points fixed in the insert (where the femoral points are in the
// initial pose), F = -K_ML sum (p_i - p_i0) . I_3 along the insert's ML axis. Off while
// stiffness is 0 or there are no points.
struct MlSpring {
  double stiffness_N_per_m = 0.0;
  double damping_N_s_per_m = 0.0;
  std::vector<Eigen::Vector3d> p_FoPoint_F;   // on the femoral component, m
  std::vector<Eigen::Vector3d> p_IoPoint0_I;  // the coincident insert points, m
};

struct Model {
  std::string subject_name;
  double body_mass_kg = 0.0;
  double body_weight_N = 0.0;  // body mass * 9.81
  Eigen::Vector3d gravity_W = Eigen::Vector3d(0.0, -9.81, 0.0);

  std::array<BodyInertia, kNumBodies> bodies;
  Eigen::Vector3d p_FoHip_F = Eigen::Vector3d::Zero();     // hip centre in the femur, m
  Eigen::Vector3d p_ToAnkle_T = Eigen::Vector3d::Zero();   // ankle centre in the tibia, m
  Eigen::Vector3d p_WoGround_W = Eigen::Vector3d::Zero();  // foot-ground point in ground, m
  Eigen::Vector3d p_FootoGround_Foot = Eigen::Vector3d::Zero();
  // The toes' joint on the foot (the metatarsal heads' contact under the sole), m: the toes turn
  // about it, flat on the ground while the heel is up and with the foot while its toes are up
  // (engine/kinematics.cc).
  Eigen::Vector3d p_FootoToes_Foot = Eigen::Vector3d::Zero();
  // Surgical placement of the tray in the tibia: the tray frame, which is the insert's when the
  // bearing has not turned (a fixed bearing never does).
  Eigen::Matrix3d R_TI = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_ToIo_T = Eigen::Vector3d::Zero();
  // The coordinates that move (docs/dynamics.md). An inactive one is held at its value in
  // q_initial with zero speed and acceleration. The builder activates kBearingRotation for a
  // mobile bearing and kPinRotation for a hinge pin.
  std::array<bool, kNq> active = {true, true, true, true, true, true,  true,
                                  true, true, true, true, true, false, false};
  MobileBearing bearing;
  HingePin pin;
  MlSpring ml_spring;

  std::vector<LigamentBundle> ligaments;
  std::vector<MuscleFibre> muscles;
  std::vector<WrapCylinder> wrap_cylinders;
  std::vector<ContactPair> contacts;
  // The index in `contacts` of the first pair with `role`; -1 when the implant has none.
  int ContactIndex(ContactRole role) const {
    for (size_t i = 0; i < contacts.size(); ++i) {
      if (contacts[i].role == role) return static_cast<int>(i);
    }
    return -1;
  }

  // The activity: flexion-driven (motion and flexion) or time-driven (timed; flexion then holds
  // only the start flexion and the duration of the window).
  ActivityDriver driver = ActivityDriver::kFlexion;
  PrescribedMotion motion;
  FlexionProfile flexion;
  TimedMotion timed;
  TorsoMassWindows torso_mass;
  HipSpring hip_spring;
  PostureMoments posture;
  ActivityLoad load = ActivityLoad::kWeights;
  // The operated foot's measured ground reaction (empty when the activity has none); it loads
  // the model only with load == kGroundReaction, and is written out either way.
  GroundReaction ground_reaction;
  ControllerGains controller;
  Polynomial hamstrings_force_N;     // of knee flexion, deg
  Polynomial gastrocnemius_force_N;  // of knee flexion, deg

  // Initial pose: the free coordinates at the start of the activity (from zero femur and
  // zero patella height placement), refined by settling.
  Eigen::Matrix<double, kNq, 1> q_initial = Eigen::Matrix<double, kNq, 1>::Zero();
  double initial_quadriceps_force_N = 0.0;
  // The same placement with the patella carried along the groove to the length its ligament
  // has at full extension (model/model_builder.cc): settling's first start at a flexed knee
  // (engine/settle.h). Equal to q_initial at full extension.
  Eigen::Matrix<double, kNq, 1> q_initial_on_groove = Eigen::Matrix<double, kNq, 1>::Zero();
  // The same placement at full extension: the "placed" reference pose of the ligaments.
  Eigen::Matrix<double, kNq, 1> q_extension = Eigen::Matrix<double, kNq, 1>::Zero();
  // The pose at which each ligament's reference-pose strain set its slack length
  // (subject.reference_pose: the placement at full extension, or a given pose).
  Eigen::Matrix<double, kNq, 1> q_reference = Eigen::Matrix<double, kNq, 1>::Zero();

  SolverSettings solver;
};

}  // namespace genu
