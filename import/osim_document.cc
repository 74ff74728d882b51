// .osim file => the parsed XML document, its number readers and the rotations the import shares
#include "import/osim_document.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "import/osim.h"

namespace genu::osim_detail {

namespace fs = std::filesystem;

Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& axis, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
}

Eigen::Matrix3d BodyFixedXyz(const Eigen::Vector3d& a) {
  return AxisRotation(Eigen::Vector3d::UnitX(), a.x()) *
         AxisRotation(Eigen::Vector3d::UnitY(), a.y()) *
         AxisRotation(Eigen::Vector3d::UnitZ(), a.z());
}

Eigen::Vector3d GroodSuntayAngles(const Eigen::Matrix3d& R) {
  const double q1 = std::asin(std::clamp(-R(1, 2), -1.0, 1.0));
  const double q0 = std::atan2(R(1, 0), R(1, 1));
  const double q2 = std::atan2(R(0, 2), R(2, 2));
  return {q0, q1, q2};
}

Document::Document(const std::string& path) : path_(path) {
  if (!fs::exists(path)) throw OsimError(path + ": no such file");
  if (doc_.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    throw OsimError(path + ": malformed XML: " + std::string(doc_.ErrorStr()));
  }
  const XMLElement* root = doc_.FirstChildElement("OpenSimDocument");
  model_ = root ? root->FirstChildElement("Model") : nullptr;
  if (!model_)
    throw OsimError(path + ": no <OpenSimDocument><Model> element (not an OpenSim 4 model)");
}

void Document::Fail(const XMLElement* e, const std::string& what) const {
  throw OsimError(path_ + ": " + Where(e) + ": " + what);
}

std::string Document::Where(const XMLElement* e) {
  std::vector<std::string> parts;
  for (; e; e = e->Parent() ? e->Parent()->ToElement() : nullptr) {
    std::string part = e->Name();
    if (part == "objects" || part == "OpenSimDocument") continue;
    if (const char* n = e->Attribute("name")) part += " name=\"" + std::string(n) + "\"";
    parts.push_back("<" + part + ">");
    if (part.rfind("Model", 0) == 0) break;
  }
  std::string out;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) out += (out.empty() ? "" : "/") + *it;
  return out;
}

std::string Document::Text(const XMLElement* parent, const char* child) const {
  const XMLElement* e = parent->FirstChildElement(child);
  if (!e) Fail(parent, std::string("missing <") + child + ">");
  return e->GetText() ? e->GetText() : "";
}

std::vector<double> Document::Numbers(const XMLElement* parent, const char* child, size_t n) const {
  const std::string text = Text(parent, child);
  std::istringstream in(text);
  std::vector<double> out;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (*end != '\0' || !std::isfinite(v)) {
      Fail(parent->FirstChildElement(child), "\"" + text + "\": not a list of finite numbers");
    }
    out.push_back(v);
  }
  if (n && out.size() != n) {
    Fail(parent->FirstChildElement(child),
         "\"" + text + "\": expected " + std::to_string(n) + " numbers");
  }
  return out;
}

double Document::Number(const XMLElement* parent, const char* child) const {
  return Numbers(parent, child, 1)[0];
}

double Document::NumberOr(const XMLElement* parent, const char* child, double fallback) const {
  return parent->FirstChildElement(child) ? Number(parent, child) : fallback;
}

Eigen::Vector3d Document::Vector3(const XMLElement* parent, const char* child) const {
  const std::vector<double> v = Numbers(parent, child, 3);
  return {v[0], v[1], v[2]};
}

std::vector<const XMLElement*> Children(const XMLElement* parent, const char* path_a,
                                        const char* path_b) {
  std::vector<const XMLElement*> out;
  const XMLElement* set = parent ? parent->FirstChildElement(path_a) : nullptr;
  if (set && path_b) set = set->FirstChildElement(path_b);
  if (!set) return out;
  for (const XMLElement* e = set->FirstChildElement(); e; e = e->NextSiblingElement()) {
    out.push_back(e);
  }
  return out;
}

}  // namespace genu::osim_detail
