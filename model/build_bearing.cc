// The implant's turning parts (implant.bearing, implant.pin, implant.ml_spring; their keys and
// defaults in data/implant_bearing.toml, shared by every implant template): which coordinates
// move, the axes, stops and friction of the bearing and the pin, their inertias, and the ML
// spring's point pairs.
#include <numbers>

#include "engine/kinematics.h"
#include "model/build_steps.h"

namespace genu {
namespace build {
namespace {

// A stop of `p` (stop_deg, stop_stiffness_N_m_per_deg, stop_damping_N_m_s_per_deg); 0 deg is
// none.
RotationalStop ReadStop(const Config& c, const std::string& p) {
  RotationalStop stop;
  const double angle_deg = c.Number(p + ".stop_deg");
  const double k = c.Number(p + ".stop_stiffness_N_m_per_deg");
  const double d = c.Number(p + ".stop_damping_N_m_s_per_deg");
  if (angle_deg > 0.0 && k <= 0.0) {
    c.Problem(p + ".stop_stiffness_N_m_per_deg",
              "must be > 0 when " + p + ".stop_deg > 0 (a stop needs a stiffness)");
  }
  if (angle_deg > 0.0) stop.angle_rad = angle_deg * kRadPerDeg;
  // Per degree to per radian.
  stop.stiffness_N_m_per_rad = k * kDegPerRad;
  stop.damping_N_m_s_per_rad = d * kDegPerRad;
  return stop;
}

Eigen::Vector3d ReadAxis(const Config& c, const std::string& p) {
  return Eigen::Vector3d(c.Number(p + ".axis_ap_mm"), 0.0, c.Number(p + ".axis_ml_mm")) *
         kMetresPerMm;
}

}  // namespace

BearingParams ReadBearing(const Config& c, Model& m) {
  BearingParams params;
  // Mobile bearing.
  const std::string b = "implant.bearing";
  params.mobile = c.Bool(b + ".mobile");
  m.active[kBearingRotation] = params.mobile;
  m.bearing.p_TrayoAxis_Tray = ReadAxis(c, b);
  m.bearing.stop = ReadStop(c, b);
  m.bearing.friction_coefficient = c.Number(b + ".friction_coefficient");
  m.bearing.friction_radius_m = c.Number(b + ".friction_radius_mm") * kMetresPerMm;
  m.bearing.friction_rate_rad_per_s = c.Number(b + ".friction_rate_deg_per_s") * kRadPerDeg;
  params.insert_inertia_kg_m2 = c.Number(b + ".inertia_kg_m2");
  params.footprint_ap_m = c.Number(b + ".footprint_ap_mm") * kMetresPerMm;
  params.footprint_ml_m = c.Number(b + ".footprint_ml_mm") * kMetresPerMm;

  // Hinge pin: a solid cylinder along the tray's Y axis, centred on its axis at the tray's level.
  const std::string p = "implant.pin";
  const bool pin = c.Bool(p + ".enabled");
  m.active[kPinRotation] = pin;
  m.pin.p_TrayoAxis_Tray = ReadAxis(c, p);
  m.pin.stop = ReadStop(c, p);
  const double mass = c.Number(p + ".mass_kg");
  const double r = c.Number(p + ".radius_mm") * kMetresPerMm;
  const double length = c.Number(p + ".length_mm") * kMetresPerMm;
  BodyInertia& body = m.bodies[kPin];
  body = BodyInertia{};  // no pin: a body without mass, which adds nothing
  if (pin) {
    body.mass_kg = mass;
    body.p_BoBcm_B = m.pin.p_TrayoAxis_Tray;
    const double transverse = mass * (3.0 * r * r + length * length) / 12.0;
    body.inertia_Bcm_B = Eigen::Vector3d(transverse, 0.5 * mass * r * r, transverse).asDiagonal();
  }

  // ML spring: femoral points in x, y, z triples.
  const std::string s = "implant.ml_spring";
  m.ml_spring.stiffness_N_per_m = c.Number(s + ".stiffness_N_per_mm") / kMetresPerMm;
  m.ml_spring.damping_N_s_per_m = c.Number(s + ".damping_N_s_per_mm") / kMetresPerMm;
  const std::vector<double> xyz = c.Numbers(s + ".points_femur_mm");
  m.ml_spring.p_FoPoint_F.clear();
  if (xyz.size() % 3 != 0) {
    c.Problem(s + ".points_femur_mm",
              "needs x, y, z triples, one per point pair (a multiple of 3 numbers), got " +
                  std::to_string(xyz.size()));
  } else {
    for (size_t i = 0; i < xyz.size(); i += 3) {
      m.ml_spring.p_FoPoint_F.emplace_back(Eigen::Vector3d(xyz[i], xyz[i + 1], xyz[i + 2]) *
                                           kMetresPerMm);
    }
  }
  return params;
}

void SetInsertInertia(const BearingParams& params, Model& m) {
  if (!params.mobile) return;  // a fixed insert rides with the tibia as placed
  BodyInertia& insert = m.bodies[kInsert];
  const double a = params.footprint_ap_m, w = params.footprint_ml_m;
  insert.inertia_Bcm_B(1, 1) = params.insert_inertia_kg_m2 > 0.0
                                   ? params.insert_inertia_kg_m2
                                   : insert.mass_kg * (a * a + w * w) / 12.0;
}

void SetBearingReferences(Model& m) {
  std::array<Mat3<double>, kNumBodies> R;
  std::array<Vec3<double>, kNumBodies> p;
  BodyPoses<double>(m, m.q_initial.data(), 0.0, R, p);
  const Eigen::Matrix3d R_WF = ToEigen(R[kFemur]), R_WI = ToEigen(R[kInsert]);
  const Eigen::Vector3d p_WF(p[kFemur].x, p[kFemur].y, p[kFemur].z);
  const Eigen::Vector3d p_WI(p[kInsert].x, p[kInsert].y, p[kInsert].z);
  m.ml_spring.p_IoPoint0_I.clear();
  for (const Eigen::Vector3d& p_F : m.ml_spring.p_FoPoint_F) {
    m.ml_spring.p_IoPoint0_I.push_back(R_WI.transpose() * (p_WF + R_WF * p_F - p_WI));
  }
}

}  // namespace build
}  // namespace genu
