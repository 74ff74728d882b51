// WrapObjectSet => each wrap object's pose in ground; whether a straight segment crosses one,
// and the length of the path around it
#include "import/osim_importer.h"

#include <cmath>
#include <vector>

namespace genu::osim_detail {

std::map<std::string, std::pair<const XMLElement*, Pose>> Importer::WrapObjects() {
  std::map<std::string, std::pair<const XMLElement*, Pose>> out;
  for (const std::string& body : skeleton_.body_order()) {
    for (const XMLElement* w :
         Children(skeleton_.bodies().at(body).element, "WrapObjectSet", "objects")) {
      Pose X;
      X.R = BodyFixedXyz(doc_.Vector3(w, "xyz_body_rotation"));
      X.p = doc_.Vector3(w, "translation");
      const bool needed = genu_body_.count(body) > 0;
      out[w->Attribute("name") ? w->Attribute("name") : ""] = {
          w, needed ? skeleton_.BodyPose(body) * X : X};
      wrap_body_[w->Attribute("name") ? w->Attribute("name") : ""] = body;
    }
  }
  return out;
}

bool SegmentCrosses(const Document& doc, const XMLElement* w, const Pose& X_ground_wrap,
                    const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Pose X_wg = X_ground_wrap.Inverse();
  const Eigen::Vector3d pa = X_wg * a, pb = X_wg * b;
  const std::string type = w->Name();
  constexpr int kSamples = 2000;
  for (int i = 0; i <= kSamples; ++i) {
    const Eigen::Vector3d p = pa + (pb - pa) * (static_cast<double>(i) / kSamples);
    if (type == "WrapEllipsoid") {
      const Eigen::Vector3d d = doc.Vector3(w, "dimensions");
      if (p.cwiseQuotient(d).squaredNorm() < 1.0) return true;
    } else if (type == "WrapCylinder") {
      const double r = doc.Number(w, "radius"), half = 0.5 * doc.Number(w, "length");
      if (p.x() * p.x() + p.y() * p.y() < r * r && std::abs(p.z()) < half) return true;
    } else if (type == "WrapSphere") {
      const double r = doc.Number(w, "radius");
      if (p.squaredNorm() < r * r) return true;
    } else {
      return false;
    }
  }
  return false;
}

double WrappedLength(const Document& doc, const XMLElement* w, const Pose& X_ground_wrap,
                     const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Pose X_wg = X_ground_wrap.Inverse();
  const std::string type = w->Name();
  Eigen::Vector3d scale =
      Eigen::Vector3d::Ones();  // the surface is |p / scale| = 1 (in xy for a cylinder)
  if (type == "WrapEllipsoid") scale = doc.Vector3(w, "dimensions");
  if (type == "WrapCylinder" || type == "WrapSphere") scale.setConstant(doc.Number(w, "radius"));
  const bool cylinder = type == "WrapCylinder";
  constexpr int kPoints = 60, kIterations = 3000;
  std::vector<Eigen::Vector3d> p(kPoints + 2);
  const Eigen::Vector3d pa = X_wg * a, pb = X_wg * b;
  for (int i = 0; i < kPoints + 2; ++i)
    p[i] = pa + (pb - pa) * (static_cast<double>(i) / (kPoints + 1));
  for (int it = 0; it < kIterations; ++it) {
    for (int i = 1; i <= kPoints; ++i) {
      p[i] = 0.5 * (p[i - 1] + p[i + 1]);
      Eigen::Vector3d u = p[i].cwiseQuotient(scale);
      if (cylinder) u.z() = 0.0;
      const double r = u.norm();
      if (r < 1.0 && r > 0.0) {
        if (cylinder) {
          p[i].head<2>() /= r;
        } else {
          p[i] /= r;
        }
      }
    }
  }
  double length = 0.0;
  for (int i = 0; i + 1 < kPoints + 2; ++i) length += (p[i + 1] - p[i]).norm();
  return length;
}

}  // namespace genu::osim_detail
