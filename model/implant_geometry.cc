#include "model/implant_geometry.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "infra/config_error.h"

namespace genu {

std::vector<Articulation> StandardArticulations() {
  std::vector<Articulation> a(3);
  a[0].name = "tf_lateral";
  a[0].role = ContactRole::kTibiofemoralLateral;
  a[1].name = "tf_medial";
  a[1].role = ContactRole::kTibiofemoralMedial;
  a[2].name = "patellofemoral";
  a[2].role = ContactRole::kPatellofemoral;
  a[2].cloud_body = kPatella;
  a[2].surface_body = kFemur;
  return a;
}

Eigen::Matrix3d FaceFrame(const Eigen::Vector3d& u_B, const Eigen::Vector3d& h_B) {
  Eigen::Matrix3d R;
  R.col(0) = u_B;
  R.col(1) = h_B;
  R.col(2) = u_B.cross(h_B);
  return R;
}

std::string CamPostChannel(const std::string& name) {
  return name == "posterior" ? "cam_post" : name + "_cam_post";
}

const Articulation& ImplantGeometry::Of(ContactRole role) const {
  for (const Articulation& a : articulations) {
    if (a.role == role) return a;
  }
  throw std::logic_error("implant geometry: no articulation of role " +
                         std::to_string(static_cast<int>(role)));
}

Articulation& ImplantGeometry::Of(ContactRole role) {
  return const_cast<Articulation&>(std::as_const(*this).Of(role));
}

double ImplantGeometry::LayerThickness_m(const Articulation& a) const {
  if (a.layer_thickness_m > 0.0) return a.layer_thickness_m;
  const ContactRole role = a.role;
  return role == ContactRole::kPatellofemoral ? patella_thickness_m : insert_thickness_m;
}

double DeepestPenetration(const PointCloud& cloud, const PolynomialSurface& surface,
                          const Eigen::Matrix3d& R_BC, const Eigen::Vector3d& p_BoCo_B) {
  const Eigen::Matrix3d R_SC = surface.R_BS.transpose() * R_BC;
  const Eigen::Vector3d p_SoCo_S = surface.R_BS.transpose() * (p_BoCo_B - surface.p_BoSo_B);
  double deepest = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d uvh =
        surface.Chart_S(R_SC * Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]) + p_SoCo_S);
    if (!surface.hull.Contains(uvh.x(), uvh.y())) continue;
    deepest = std::max(deepest, surface.Height(uvh.x(), uvh.y()) - uvh.z());
  }
  return deepest;
}

ImplantReferencePoses ReferencePosesOf(const ImplantGeometry& g) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Articulation& lateral = g.Of(ContactRole::kTibiofemoralLateral);
  const Articulation& medial = g.Of(ContactRole::kTibiofemoralMedial);
  const Articulation& pf = g.Of(ContactRole::kPatellofemoral);
  ImplantReferencePoses poses;
  // Femur: low points over the dwell points; a vertical shift is exact in the Cartesian chart,
  // so one correction by the deepest point makes it touch.
  const Eigen::Vector3d lat = g.lateral_dwell_point_I - g.lateral_low_point_F;
  const Eigen::Vector3d med = g.medial_dwell_point_I - g.medial_low_point_F;
  poses.p_IoFo_I = Eigen::Vector3d(0.5 * (lat.x() + med.x()), std::max(lat.y(), med.y()), 0.0);
  for (int it = 0; it < 2; ++it) {
    const double d = std::max(DeepestPenetration(lateral.cloud, lateral.surface, I, poses.p_IoFo_I),
                              DeepestPenetration(medial.cloud, medial.surface, I, poses.p_IoFo_I));
    poses.p_IoFo_I.y() += d;
  }
  // Patella: bisection along X on the deepest penetration (decreasing as the patella moves
  // anteriorly), from the flange's analytic position.
  // "Some point inside the hull and below the surface" is what DeepestPenetration > 0 means;
  // the kernel (with its broad phase) answers it much faster.
  ContactScratch scratch(pf.cloud);
  const ContactMaterial unit{1.0, 0.0};
  auto depth = [&](double x) {
    const ContactResult r = EvaluateContact(
        pf.cloud, pf.surface, unit, I, Eigen::Vector3d(x, g.patella_reference_si_m, 0.0),
        Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), scratch);
    return r.points_in_contact > 0 ? r.max_depth_m : -1.0;
  };
  const PolynomialSurface& trochlea = pf.surface;
  const double x_flange =
      trochlea.Point_S(std::atan2(g.patella_reference_si_m - trochlea.p_BoSo_B.y(), 0.02), 0.0)
          .x() +
      trochlea.p_BoSo_B.x() + g.patella_thickness_m;
  double lo = x_flange - 0.02, hi = x_flange + 0.02;
  if (!(depth(lo) > 0.0) || depth(hi) > 0.0) {
    throw ConfigError(
        "implant: the patellar dome does not meet the trochlea at "
        "implant.patella.reference_si_mm; check the trochlea axis and flange");
  }
  for (int it = 0; it < 100 && hi - lo > 1e-13; ++it) {
    const double mid = 0.5 * (lo + hi);
    (depth(mid) > 0.0 ? lo : hi) = mid;
  }
  poses.p_FoPo_F = Eigen::Vector3d(hi, g.patella_reference_si_m, 0.0);
  return poses;
}

}  // namespace genu
