#include "import/picked_points.h"

#include <tinyxml2.h>

#include <cmath>
#include <stdexcept>

namespace genu {

std::vector<PickedPoint> ReadPickedPoints(const std::string& path) {
  tinyxml2::XMLDocument doc;
  const tinyxml2::XMLError rc = doc.LoadFile(path.c_str());
  if (rc == tinyxml2::XML_ERROR_FILE_NOT_FOUND ||
      rc == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED) {
    throw std::runtime_error(path + ": cannot read the picked-points file");
  }
  if (rc != tinyxml2::XML_SUCCESS) {
    throw std::runtime_error(path + ":" + std::to_string(doc.ErrorLineNum()) +
                             ": malformed XML: " + doc.ErrorStr());
  }
  const tinyxml2::XMLElement* root = doc.FirstChildElement("PickedPoints");
  if (!root)
    throw std::runtime_error(path + ": no <PickedPoints> element (not a MeshLab .pp file)");
  std::vector<PickedPoint> points;
  for (const tinyxml2::XMLElement* e = root->FirstChildElement("point"); e;
       e = e->NextSiblingElement("point")) {
    const std::string where = path + ":" + std::to_string(e->GetLineNum());
    if (e->IntAttribute("active", 1) == 0) continue;
    const char* name = e->Attribute("name");
    if (!name || !*name) throw std::runtime_error(where + ": <point> without a name");
    PickedPoint point{name, Eigen::Vector3d::Zero()};
    const char* axes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      double v = 0.0;
      if (e->QueryDoubleAttribute(axes[k], &v) != tinyxml2::XML_SUCCESS || !std::isfinite(v)) {
        throw std::runtime_error(where + ": point " + point.name + ": attribute " + axes[k] +
                                 " must be a finite number");
      }
      if (std::abs(v) > kMaxPickedCoordinate) {
        throw std::runtime_error(where + ": point " + point.name + ": " + axes[k] + " = " +
                                 e->Attribute(axes[k]) + ": must lie within +-1e6 of the origin " +
                                 "(a landmark of a knee, in metres or millimetres)");
      }
      point.p[k] = v;
    }
    for (const PickedPoint& q : points) {
      if (q.name == point.name) {
        throw std::runtime_error(where + ": point name " + point.name + " is used twice");
      }
    }
    points.push_back(point);
  }
  return points;
}

const PickedPoint& FindPickedPoint(const std::vector<PickedPoint>& points, const std::string& name,
                                   const std::string& path) {
  std::string names;
  for (const PickedPoint& p : points) {
    if (p.name == name) return p;
    names += (names.empty() ? "" : ", ") + p.name;
  }
  throw std::runtime_error(path + ": no point named " + name + " (points: " + names + ")");
}

}  // namespace genu
