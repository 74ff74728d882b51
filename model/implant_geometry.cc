#include "model/implant_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "infra/config_error.h"

namespace genu {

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
  ImplantReferencePoses poses;
  // Femur: low points over the dwell points; a vertical shift is exact in the Cartesian chart,
  // so one correction by the deepest point makes it touch.
  const Eigen::Vector3d lat = g.lateral_dwell_point_I - g.lateral_low_point_F;
  const Eigen::Vector3d med = g.medial_dwell_point_I - g.medial_low_point_F;
  poses.p_IoFo_I = Eigen::Vector3d(0.5 * (lat.x() + med.x()), std::max(lat.y(), med.y()), 0.0);
  for (int it = 0; it < 2; ++it) {
    const double d =
        std::max(DeepestPenetration(g.femur_lateral, g.plateau_lateral, I, poses.p_IoFo_I),
                 DeepestPenetration(g.femur_medial, g.plateau_medial, I, poses.p_IoFo_I));
    poses.p_IoFo_I.y() += d;
  }
  // Patella: bisection along X on the deepest penetration (decreasing as the patella moves
  // anteriorly), from the flange's analytic position.
  // "Some point inside the hull and below the surface" is what DeepestPenetration > 0 means;
  // the kernel (with its broad phase) answers it much faster.
  ContactScratch scratch(g.patella_dome);
  const ContactMaterial unit{1.0, 0.0};
  auto depth = [&](double x) {
    const ContactResult r = EvaluateContact(
        g.patella_dome, g.trochlea, unit, I, Eigen::Vector3d(x, g.patella_reference_si_m, 0.0),
        Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), scratch);
    return r.points_in_contact > 0 ? r.max_depth_m : -1.0;
  };
  const double x_flange =
      g.trochlea.Point_S(std::atan2(g.patella_reference_si_m - g.trochlea.p_BoSo_B.y(), 0.02), 0.0)
          .x() +
      g.trochlea.p_BoSo_B.x() + g.patella_thickness_m;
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
