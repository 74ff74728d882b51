#include "engine/kinematics.h"
#include "engine/units.h"

#include <cmath>
#include <numbers>

namespace genu {
namespace {

Eigen::Vector3d Vee(const Eigen::Matrix3d& A) {
  // The vector of the skew-symmetric part of A.
  return 0.5 * Eigen::Vector3d(A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1));
}

// Splits Jet-valued poses into value, first and second derivative matrices.
struct PoseJets {
  std::array<Mat3<Jet>, kNumBodies> R;
  std::array<Vec3<Jet>, kNumBodies> p;
  Eigen::Matrix3d Rk(int body, int k) const {
    Eigen::Matrix3d out;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        const Jet& e = R[body].m[i][j];
        out(i, j) = k == 0 ? e.v : (k == 1 ? e.d1 : e.d2);
      }
    }
    return out;
  }
  Eigen::Vector3d pk(int body, int k) const {
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      const Jet& e = p[body][i];
      out(i) = k == 0 ? e.v : (k == 1 ? e.d1 : e.d2);
    }
    return out;
  }
};

}  // namespace

template <typename S>
void BodyPoses(const Model& model, const S* q, S t, std::array<Mat3<S>, kNumBodies>& R_WB,
               std::array<Vec3<S>, kNumBodies>& p_WoBo_W) {
  // The prescribed angles: the tibia's lean relative to the foot and the pelvis's forward
  // flexion in ground, as functions of knee flexion or of time.
  S lean_rad, trunk_rad;
  Mat3<S> R_foot_flat;  // the flexion-driven foot's rotation before its heel lift
  if (model.driver == ActivityDriver::kTime) {
    // Time-driven: the foot rotates about the heel, then (after the switch) about the
    // forefoot; every angle is a spline of the trial clock.
    const TimedMotion& timed = model.timed;
    const S trial_t = t + timed.trial_start_s;
    R_WB[kFoot] = RotZ(-(timed.foot_heel_rise_deg(trial_t) * kRadPerDeg));
    if (Value(t) < timed.pivot_switch_s) {
      p_WoBo_W[kFoot] = Lift<S>(model.p_WoGround_W) - R_WB[kFoot] * Lift<S>(timed.p_FootoHeel_Foot);
    } else {
      p_WoBo_W[kFoot] =
          Lift<S>(timed.p_WoForefoot_W) - R_WB[kFoot] * Lift<S>(timed.p_FootoForefoot_Foot);
    }
    lean_rad = timed.tibia_lean_deg(trial_t) * kRadPerDeg;
    trunk_rad = timed.trunk_flexion_deg(trial_t) * kRadPerDeg;
  } else {
    // Flexion-driven: the foot rotates about the foot-ground point once flexion passes the
    // start flexion.
    const PrescribedMotion& motion = model.motion;
    const S flexion_deg = q[kKneeFlexion] * kDegPerRad;
    std::array<S, 3> foot_rad{S(0.0), S(0.0), S(0.0)};
    if (Value(flexion_deg) >= motion.foot_start_flexion_deg) {
      const S x = flexion_deg - motion.foot_start_flexion_deg;
      for (int i = 0; i < 3; ++i) foot_rad[i] = motion.foot_rotation_deg[i](x) * kRadPerDeg;
    }
    R_WB[kFoot] = RotX(foot_rad[0]) * RotY(foot_rad[1]) * RotZ(foot_rad[2]);
    p_WoBo_W[kFoot] = Lift<S>(model.p_WoGround_W) - R_WB[kFoot] * Lift<S>(model.p_FootoGround_Foot);
    R_foot_flat = R_WB[kFoot];
    if (motion.heel_lift_deg != 0.0 && Value(flexion_deg) > motion.heel_lift_start_deg) {
      // Heel lift: the foot turns heel up about its forefoot point, which stays where the foot
      // puts it.
      const double span = motion.heel_lift_full_deg - motion.heel_lift_start_deg;
      const S x = (flexion_deg - motion.heel_lift_start_deg) / span;
      const S s = Value(x) >= 1.0 ? S(1.0) : x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
      const Vec3<S> p_WoForefoot_W =
          p_WoBo_W[kFoot] + R_WB[kFoot] * Lift<S>(motion.p_FootoForefoot_Foot);
      R_WB[kFoot] = RotZ(-(motion.heel_lift_deg * kRadPerDeg) * s) * R_WB[kFoot];
      p_WoBo_W[kFoot] = p_WoForefoot_W - R_WB[kFoot] * Lift<S>(motion.p_FootoForefoot_Foot);
    }
    lean_rad = motion.tibia_lean_deg(flexion_deg) * kRadPerDeg;
    trunk_rad = motion.trunk_flexion_deg(flexion_deg) * kRadPerDeg;
  }

  // Toes: about the metatarsal heads, their angle in ground the foot's heel rise while it is
  // negative (toes up at heel strike) and flat while it is positive (heel up), joined by the
  // smooth minimum 0.5 (h - sqrt(h^2 + w^2)) + w / 2 of width w = 2 deg (flat to within 1 deg
  // with the heel up). The flexion-driven heel lift turns the foot about that same point with
  // the toes flat.
  {
    using std::sqrt;
    constexpr double w = 2.0 * std::numbers::pi / 180.0;
    const Vec3<S> p_WoMtp_W = p_WoBo_W[kFoot] + R_WB[kFoot] * Lift<S>(model.p_FootoToes_Foot);
    if (model.driver == ActivityDriver::kTime) {
      const S up = model.timed.foot_heel_rise_deg(t + model.timed.trial_start_s) * kRadPerDeg;
      const S toes = 0.5 * (up - sqrt(up * up + S(w * w))) + S(0.5 * w);
      R_WB[kToes] = RotZ(-toes);
    } else {
      R_WB[kToes] = R_foot_flat;
    }
    p_WoBo_W[kToes] = p_WoMtp_W;
  }

  // Tibia: leans forward about the ankle centre (the foot origin).
  R_WB[kTibia] = R_WB[kFoot] * RotZ(-lean_rad);
  p_WoBo_W[kTibia] = p_WoBo_W[kFoot] - R_WB[kTibia] * Lift<S>(model.p_ToAnkle_T);

  // Tray: rigid in the tibia at the surgical placement (part of the tibia body).
  const Mat3<S> R_WTray = R_WB[kTibia] * Lift<S>(model.R_TI);
  const Vec3<S> p_WoTrayo_W = p_WoBo_W[kTibia] + R_WB[kTibia] * Lift<S>(model.p_ToIo_T);
  // Insert and hinge pin: the tray turned by their coordinate about the tray's Y axis through
  // the axis point a (tray frame), so that their point at a stays on the tray's:
  // p_WoBo = p_WoTrayo + R_WTray (a - R_y a). A held coordinate at zero is the tray itself.
  auto on_tray = [&](int body, int coordinate, const Eigen::Vector3d& a) {
    if (!model.active[coordinate] && Value(q[coordinate]) == 0.0) {
      R_WB[body] = R_WTray;
      p_WoBo_W[body] = p_WoTrayo_W;
      return;
    }
    const Mat3<S> R = RotY(q[coordinate]);
    const Vec3<S> a_Tray = Lift<S>(a);
    R_WB[body] = R_WTray * R;
    p_WoBo_W[body] = p_WoTrayo_W + R_WTray * (a_Tray - R * a_Tray);
  };
  on_tray(kInsert, kBearingRotation, model.bearing.p_TrayoAxis_Tray);
  on_tray(kPin, kPinRotation, model.pin.p_TrayoAxis_Tray);

  // Femur: six free coordinates relative to the tibia.
  R_WB[kFemur] = R_WB[kTibia] * GroodSuntay(q[kKneeFlexion], q[kKneeAdduction], q[kKneeRotation]);
  p_WoBo_W[kFemur] = p_WoBo_W[kTibia] + R_WB[kTibia] * Vec3<S>{q[kKneeTx], q[kKneeTy], q[kKneeTz]};

  // Patella: six free coordinates relative to the femur.
  R_WB[kPatella] = R_WB[kFemur] * GroodSuntay(q[kPfFlexion], q[kPfTilt], q[kPfSpin]);
  p_WoBo_W[kPatella] = p_WoBo_W[kFemur] + R_WB[kFemur] * Vec3<S>{q[kPfTx], q[kPfTy], q[kPfTz]};

  // Pelvis and upper body: at the femur's hip centre, its orientation prescribed in ground.
  R_WB[kPelvis] = RotZ(-trunk_rad);
  if (model.driver == ActivityDriver::kTime && !model.timed.pelvis_rotation_deg.empty()) {
    const S trial_t = t + model.timed.trial_start_s;
    R_WB[kPelvis] = RotY(model.timed.pelvis_rotation_deg(trial_t) * kRadPerDeg) * R_WB[kPelvis];
  }
  p_WoBo_W[kPelvis] = p_WoBo_W[kFemur] + R_WB[kFemur] * Lift<S>(model.p_FoHip_F);
}

template void BodyPoses<double>(const Model&, const double*, double,
                                std::array<Mat3<double>, kNumBodies>&,
                                std::array<Vec3<double>, kNumBodies>&);
template void BodyPoses<Jet>(const Model&, const Jet*, Jet, std::array<Mat3<Jet>, kNumBodies>&,
                             std::array<Vec3<Jet>, kNumBodies>&);
template void BodyPoses<Dual<kNq>>(const Model&, const Dual<kNq>*, Dual<kNq>,
                                   std::array<Mat3<Dual<kNq>>, kNumBodies>&,
                                   std::array<Vec3<Dual<kNq>>, kNumBodies>&);

void ComputeKinematics(const Model& model, Workspace& ws) {
  std::array<Jet, kNq> q;
  PoseJets jets;

  // Pass along the motion (q + u s, t + s): velocities and bias accelerations.
  for (int i = 0; i < kNq; ++i) q[i] = Jet(ws.q[i], ws.u[i], 0.0);
  BodyPoses<Jet>(model, q.data(), Jet(ws.time_s, 1.0, 0.0), jets.R, jets.p);
  for (int b = 0; b < kNumBodies; ++b) {
    BodyKinematics& k = ws.body[b];
    const Eigen::Vector3d& c = model.bodies[b].p_BoBcm_B;
    const Eigen::Matrix3d R0 = jets.Rk(b, 0), R1 = jets.Rk(b, 1), R2 = jets.Rk(b, 2);
    k.R_WB = R0;
    k.p_WoBo_W = jets.pk(b, 0);
    k.p_WoBcm_W = k.p_WoBo_W + R0 * c;
    k.w_WB_W = Vee(R1 * R0.transpose());
    k.v_WBo_W = jets.pk(b, 1);
    k.v_WBcm_W = k.v_WBo_W + R1 * c;
    k.alpha_bias_W = Vee(R2 * R0.transpose());
    k.a_bias_Bo_W = jets.pk(b, 2);
    k.a_bias_Bcm_W = k.a_bias_Bo_W + R2 * c;
    k.inertia_Bcm_W = R0 * model.bodies[b].inertia_Bcm_B * R0.transpose();
  }

  // One pass on Dual numbers seeded with q + e_i: every Jacobian column at once.
  std::array<Dual<kNq>, kNq> qd;
  for (int i = 0; i < kNq; ++i) {
    qd[i] = Dual<kNq>(ws.q[i]);
    qd[i].d[i] = 1.0;
  }
  std::array<Mat3<Dual<kNq>>, kNumBodies> Rd;
  std::array<Vec3<Dual<kNq>>, kNumBodies> pd;
  BodyPoses<Dual<kNq>>(model, qd.data(), Dual<kNq>(ws.time_s), Rd, pd);
  for (int b = 0; b < kNumBodies; ++b) {
    BodyKinematics& k = ws.body[b];
    const Eigen::Vector3d& c = model.bodies[b].p_BoBcm_B;
    for (int i = 0; i < kNq; ++i) {
      Eigen::Matrix3d R1;
      for (int r = 0; r < 3; ++r) {
        for (int col = 0; col < 3; ++col) R1(r, col) = Rd[b].m[r][col].d[i];
      }
      k.J_w.col(i) = Vee(R1 * k.R_WB.transpose());
      k.J_o.col(i) = Eigen::Vector3d(pd[b].x.d[i], pd[b].y.d[i], pd[b].z.d[i]);
      k.J_cm.col(i) = k.J_o.col(i) + R1 * c;
    }
  }
  ws.flexion_deg = ws.q[kKneeFlexion] * kDegPerRad;
}

Eigen::Matrix3d TrayRotation(const Model& model, const Workspace& ws) {
  return ws.body[kTibia].R_WB * model.R_TI;
}

Eigen::Vector3d TrayOrigin(const Model& model, const Workspace& ws) {
  const BodyKinematics& t = ws.body[kTibia];
  return t.p_WoBo_W + t.R_WB * model.p_ToIo_T;
}

Eigen::Vector3d PointPosition(const Workspace& ws, const Attachment& a) {
  const BodyKinematics& k = ws.body[a.body];
  return k.p_WoBo_W + k.R_WB * a.p_B;
}

Eigen::Vector3d PointVelocity(const Workspace& ws, const Attachment& a) {
  const BodyKinematics& k = ws.body[a.body];
  return k.v_WBo_W + k.w_WB_W.cross(k.R_WB * a.p_B);
}

}  // namespace genu
