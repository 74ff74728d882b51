// .osim file => the parsed XML document, with error messages that name the file and the element
//
// Private to the OpenSim import (import/osim*.cc): the document and its number readers, the
// rigid transform `Pose` and the rotation helpers the other import files share. Every reader
// throws OsimError naming the file, the element path, the value and the rule it broke.
#pragma once

#include <tinyxml2.h>

#include <Eigen/Core>

#include <cstddef>
#include <numbers>
#include <string>
#include <vector>

#include "engine/units.h"

namespace genu::osim_detail {

using tinyxml2::XMLElement;

// A rigid transform X_AB: frame B's orientation and origin in frame A.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Pose operator*(const Pose& b) const { return {R * b.R, R * b.p + p}; }
  Eigen::Vector3d operator*(const Eigen::Vector3d& v) const { return R * v + p; }
  Pose Inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
};

Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& axis, double angle_rad);

// OpenSim's frame orientations and wrap-object rotations: a body-fixed X-Y-Z sequence.
Eigen::Matrix3d BodyFixedXyz(const Eigen::Vector3d& a);

// Grood-Suntay angles of R_TF = R_y(q2) R_x(q1) R_z(q0) (docs/frames.md).
Eigen::Vector3d GroodSuntayAngles(const Eigen::Matrix3d& R);

// The .osim document with its error context.
class Document {
 public:
  // Throws OsimError for a missing file, malformed XML or no <OpenSimDocument><Model>.
  explicit Document(const std::string& path);
  const XMLElement* model() const { return model_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void Fail(const XMLElement* e, const std::string& what) const;
  // "<ForceSet>/<Blankevoort1991Ligament name="PT1">/<slack_length>"
  static std::string Where(const XMLElement* e);

  // The text of parent's <child>; fails when it is missing.
  std::string Text(const XMLElement* parent, const char* child) const;
  // The finite numbers of parent's <child>, exactly n of them unless n is 0.
  std::vector<double> Numbers(const XMLElement* parent, const char* child, size_t n) const;
  double Number(const XMLElement* parent, const char* child) const;
  double NumberOr(const XMLElement* parent, const char* child, double fallback) const;
  Eigen::Vector3d Vector3(const XMLElement* parent, const char* child) const;

 private:
  std::string path_;
  tinyxml2::XMLDocument doc_;
  const XMLElement* model_ = nullptr;
};

// The child elements of parent's <path_a> (or <path_a><path_b>); none when it is missing.
std::vector<const XMLElement*> Children(const XMLElement* parent, const char* path_a,
                                        const char* path_b = nullptr);

}  // namespace genu::osim_detail
