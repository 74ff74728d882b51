#include "model/build_steps.h"

#include <Eigen/Eigenvalues>

namespace genu {
namespace build {

namespace {

// |r|^2 E - r r^T: the inertia of a unit mass at r about the origin.
Eigen::Matrix3d PointInertia(const Eigen::Vector3d& r) {
  return r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose();
}

// The toes (MODEL.md §3: part of the foot's 1.4 %). subject.segments.foot describes the whole
// foot; the toes body takes foot_mass_share of its mass with its own centre of mass and radii
// (in the toes' frame, the foot's when flat, at the toes' joint), and the foot body keeps the
// rest: its mass, first moment and inertia are the whole foot's less the toes', so that with
// the foot flat the two bodies are exactly the whole segment.
void SplitToesOffTheFoot(const Config& c, Model& m) {
  const std::string p = "subject.segments.toes";
  m.p_FootoToes_Foot = c.Vector3("subject.landmarks.toes_joint_foot_mm") * kMetresPerMm;
  BodyInertia& foot = m.bodies[kFoot];
  BodyInertia& toes = m.bodies[kToes];
  const double whole_kg = foot.mass_kg;
  const Eigen::Vector3d c_whole = foot.p_BoBcm_B;
  const Eigen::Matrix3d I_whole_Fo = foot.inertia_Bcm_B + whole_kg * PointInertia(c_whole);
  toes.mass_kg = c.Number(p + ".foot_mass_share") * whole_kg;
  toes.p_BoBcm_B = c.Vector3(p + ".com_mm") * kMetresPerMm;
  const Eigen::Vector3d k = c.Vector3(p + ".gyration_radii_mm") * kMetresPerMm;
  toes.inertia_Bcm_B = (toes.mass_kg * k.cwiseProduct(k)).asDiagonal();
  const Eigen::Vector3d c_toes_F = m.p_FootoToes_Foot + toes.p_BoBcm_B;
  foot.mass_kg = whole_kg - toes.mass_kg;
  if (!(foot.mass_kg > 0.0)) return;  // a share of 1 is refused by its declared range
  foot.p_BoBcm_B = (whole_kg * c_whole - toes.mass_kg * c_toes_F) / foot.mass_kg;
  const Eigen::Matrix3d I_toes_Fo = toes.inertia_Bcm_B + toes.mass_kg * PointInertia(c_toes_F);
  foot.inertia_Bcm_B = I_whole_Fo - I_toes_Fo - foot.mass_kg * PointInertia(foot.p_BoBcm_B);
  // What is left must be a body's inertia: positive principal moments that satisfy the triangle
  // inequality (each at most the sum of the other two).
  const Eigen::Vector3d e =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(foot.inertia_Bcm_B).eigenvalues();
  if (!(e.minCoeff() > 0.0 && e[0] + e[1] >= e[2])) {
    c.Problem(p + ".foot_mass_share",
              "the toes so defined take more of the foot's inertia than it has (the principal "
              "moments of the hindfoot left are no body's); lower the share or move the toes' "
              "centre of mass toward the joint");
  }
}

}  // namespace

void ReadSegments(const Config& c, Model& m) {
  m.subject_name = c.String("subject.name");
  m.body_mass_kg = c.Number("subject.body_mass_kg");
  c.Number("subject.height_m");
  m.body_weight_N = m.body_mass_kg * kStandardGravity;
  for (int b = 0; b < kNumBodies; ++b) {
    if (b == kInsert || b == kPin) continue;  // implant parts: model/build_bearing.cc
    if (b == kToes) continue;                 // a share of the foot: SplitToesOffTheFoot
    const std::string p = std::string("subject.segments.") + BodyName(b);
    BodyInertia& body = m.bodies[b];
    body.mass_kg = m.body_mass_kg * c.Number(p + ".mass_fraction");
    body.p_BoBcm_B = c.Vector3(p + ".com_mm") * kMetresPerMm;
    const Eigen::Vector3d k = c.Vector3(p + ".gyration_radii_mm") * kMetresPerMm;
    body.inertia_Bcm_B = (body.mass_kg * k.cwiseProduct(k)).asDiagonal();
  }
  m.p_FoHip_F = c.Vector3("subject.landmarks.hip_center_femur_mm") * kMetresPerMm;
  m.p_ToAnkle_T = c.Vector3("subject.landmarks.ankle_center_tibia_mm") * kMetresPerMm;
  m.p_FootoGround_Foot = c.Vector3("subject.landmarks.foot_ground_point_foot_mm") * kMetresPerMm;
  m.p_WoGround_W.setZero();  // ground origin at the foot-ground point
  SplitToesOffTheFoot(c, m);
}

}  // namespace build

}  // namespace genu
