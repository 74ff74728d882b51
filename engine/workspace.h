// Everything that changes during a run, sized once from the Model and never resized inside a
// step (MuJoCo's mjData, Simbody's State). One Workspace per thread; the Model is shared.
// Stages fill their own fields in the fixed order of engine/forward.cc.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <string>
#include <vector>

#include "engine/force_elements.h"
#include "engine/model.h"

namespace genu {

using VectorQ = Eigen::Matrix<double, kNq, 1>;
using MatrixQ = Eigen::Matrix<double, kNq, kNq>;
using Jacobian = Eigen::Matrix<double, 3, kNq>;

// Pose, velocity, Jacobians and bias accelerations of one body in ground W.
struct BodyKinematics {
  Eigen::Matrix3d R_WB;
  Eigen::Vector3d p_WoBo_W, p_WoBcm_W;                      // origin and centre of mass, m
  Eigen::Vector3d w_WB_W;                                   // angular velocity, rad/s
  Eigen::Vector3d v_WBo_W, v_WBcm_W;                        // velocities, m/s
  Jacobian J_w, J_o, J_cm;                                  // d(w, v_o, v_cm)/du
  Eigen::Vector3d alpha_bias_W, a_bias_Bo_W, a_bias_Bcm_W;  // accelerations at zero qddot
  Eigen::Matrix3d inertia_Bcm_W;                            // kg m^2
};

// J v (a body's velocity or acceleration from generalised speeds or accelerations), the knee's
// twelve columns summed first and the turning parts' two after them: with those held (v = 0
// there) the sum is, bit for bit, a 12-coordinate model's.
inline Eigen::Vector3d ApplyJacobian(const Jacobian& J, const VectorQ& v) {
  constexpr int kKnee = kPfTz + 1;
  return J.leftCols<kKnee>() * v.head<kKnee>() + J.rightCols<kNq - kKnee>() * v.tail<kNq - kKnee>();
}

// A force system on each body: resultant force and moment about the body origin, in ground axes.
struct BodyWrenches {
  std::array<Eigen::Vector3d, kNumBodies> force_N;     // N
  std::array<Eigen::Vector3d, kNumBodies> moment_N_m;  // N m, about the body origin
  void Clear();
  // Adds force f (in N) applied at point r (position in W) of body b.
  void AddPointForce(int body, const Eigen::Vector3d& f, const Eigen::Vector3d& r,
                     const std::array<BodyKinematics, kNumBodies>& kin);
};

// The generalised force of a force system: the sum over bodies of J_o^T F + J_w^T M.
VectorQ ProjectWrenches(const std::array<BodyKinematics, kNumBodies>& kin, const BodyWrenches& w);

// The mass matrix's block of the active coordinates (Model::active), factorised (Cholesky):
// solve gives M_aa^-1 f_a on the active coordinates and 0 on the held ones, which the
// dynamics spends no work on. A knee whose active coordinates are the first twelve (no turning
// parts) factorises them as a fixed-size 12 x 12 block, with the arithmetic of a 12-coordinate
// model; any other active set in storage of the largest size. Nothing is allocated.
class ActiveMassFactor {
 public:
  void compute(const std::array<bool, kNq>& active, const MatrixQ& M);
  VectorQ solve(const VectorQ& f) const;

 private:
  static constexpr int kKnee = kPfTz + 1;
  using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kNq, kNq>;
  bool knee_only_ = false;
  int n_ = 0;
  std::array<int, kNq> index_{};  // the active coordinates, in order
  Eigen::LLT<Eigen::Matrix<double, kKnee, kKnee>> knee_llt_;
  Eigen::LLT<Block> llt_;
};

struct Workspace {
  explicit Workspace(const Model& model);

  // State.
  double time_s = 0.0;
  VectorQ q, u;  // rad and m; rad/s and m/s

  // Kinematics stage.
  std::array<BodyKinematics, kNumBodies> body;
  double flexion_deg = 0.0;

  // Force elements: each writes its force system on the bodies here (engine/force_elements.h)
  // and its own results below.
  std::array<BodyWrenches, kNumForceSources> wrench;

  // Ligaments: (q, u) => bundle_length, bundle_force.
  std::vector<double> bundle_length_m, bundle_rate_m_per_s, bundle_strain, bundle_force_N;

  // Muscles: (q, u, quadriceps_force) => fibre_force.
  double quadriceps_force_N = 0.0;  // controller output, held over a control period
  double hamstrings_force_N = 0.0, gastrocnemius_force_N = 0.0;
  std::vector<double> fibre_length_m, fibre_force_N;
  std::vector<double> fibre_wrap_angle_rad;  // angle wrapped on the fibre's cylinder, 0 if none
  // The quadriceps' force system per newton of F_Q, with its share of the posture couples.
  BodyWrenches wrench_quadriceps_unit;

  // Articular contact: (q, u) => contact results.
  std::vector<ContactResult> contact;
  std::vector<ContactScratch> contact_scratch;

  // Mobile bearing and hinge pin (engine/bearing.h): torques about the tray's SI axis on the
  // insert and on the pin from the tray, N m, and the insert's load on the tray that the
  // friction acts under, N (0 while the coordinate is held).
  double bearing_stop_torque_N_m = 0.0, bearing_friction_torque_N_m = 0.0;
  double bearing_normal_force_N = 0.0;
  double pin_stop_torque_N_m = 0.0;
  // ML spring (engine/ml_spring.cc): its force on the femur along the insert's ML axis, N.
  double ml_spring_force_N = 0.0;

  // Posture moments (Model::posture), N m (0 when off).
  Eigen::Vector3d hip_moment_N_m = Eigen::Vector3d::Zero();    // on the pelvis from the femur
  Eigen::Vector3d ankle_moment_N_m = Eigen::Vector3d::Zero();  // on the tibia from the foot
  // Ground-up loading (Model::load == kGroundReaction, engine/ground_reaction.h): the measured
  // ground reaction now, the knee's load from it bottom-up, and the hip closure on the femur
  // at the hip centre (force N, moment N m about the hip, ground axes).
  GroundReaction::Sample ground_reaction;
  KneeLoad knee_load_ground_up;
  Eigen::Vector3d hip_closure_force_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d hip_closure_moment_N_m = Eigen::Vector3d::Zero();

  // Dynamics: the generalised force of each source and of gravity and inertia, summed in one
  // place (engine/dynamics.cc), N or N m per coordinate.
  std::array<VectorQ, kNumForceSources> qfrc;
  VectorQ qfrc_gravity, qfrc_bias, qfrc_applied;
  VectorQ qfrc_quadriceps_unit;  // generalised force per newton of F_Q (qacc is linear in F_Q)
  MatrixQ mass_matrix;           // held coordinates: identity rows and columns
  ActiveMassFactor mass_factor;
  VectorQ qacc;

  // Reactions (Newton-Euler after qacc), N and N m, in ground.
  Eigen::Vector3d hip_force_on_pelvis_N, pelvis_holding_moment_N_m;
  Eigen::Vector3d ground_force_N;
  Eigen::Vector3d tray_force_on_insert_N, tray_moment_on_insert_N_m;

  // Quadriceps controller state (MODEL.md §5.2).
  struct Controller {
    double e_p = 0.0, e_i = 0.0, e_d = 0.0, e_acc = 0.0;  // deg, deg s, deg/s, deg/s^2
    double e_v = 0.0;  // flexion-rate error (state's rate - desired) at the last update, deg/s
    bool started = false;
    // With the feed-forward: its force now and the PID's incremental part, N.
    double feedforward_N = 0.0, pid_N = 0.0;
  } controller;
};

}  // namespace genu
