#include "model/build_steps.h"

namespace genu {
namespace build {

void ReadSegments(const Config& c, Model& m) {
  m.subject_name = c.String("subject.name");
  m.body_mass_kg = c.Number("subject.body_mass_kg");
  c.Number("subject.height_m");
  m.body_weight_N = m.body_mass_kg * kStandardGravity;
  for (int b = 0; b < kNumBodies; ++b) {
    if (b == kInsert || b == kPin) continue;  // implant parts: model/build_bearing.cc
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
}

}  // namespace build

}  // namespace genu
