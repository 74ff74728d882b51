// OpenSim bodies, frames and joints => every body's pose in ground at the default coordinates
//
// Private to the OpenSim import (import/osim*.cc). The Skeleton reads the BodySet (masses,
// inertias, offset frames) and the JointSet (CustomJoint, WeldJoint, PinJoint and their
// coordinates' default values) and poses every frame by walking the joint chain to ground.
#pragma once

#include <Eigen/Core>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "import/osim_document.h"

namespace genu::osim_detail {

struct Frame {
  std::string parent;  // a frame key, or "" for a body (its own frame) and for ground
  Pose X_parent_frame;
};

struct BodyData {
  const XMLElement* element = nullptr;
  double mass_kg = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, body axes
};

struct JointData {
  const XMLElement* element = nullptr;
  std::string parent_frame, child_frame;  // frame keys
  std::string parent_body, child_body;
};

// The model's frames, coordinates and joints, posed at the default coordinates.
class Skeleton {
 public:
  explicit Skeleton(const Document& doc);

  // A socket path ("/bodyset/femur_r", "/bodyset/femur_r/femur_implant", "femur_r_offset" in a
  // joint, "/jointset/knee_r/femur_r_offset", "/ground") => frame key.
  std::string Resolve(std::string socket, const std::string& joint, const XMLElement* where) const;
  std::string BodyOf(std::string frame) const;
  // X_body_frame of a frame in its body.
  Pose InBody(std::string frame) const;
  // X_ground_body at the default coordinates.
  Pose BodyPose(const std::string& body);
  Pose FramePose(const std::string& frame) { return BodyPose(BodyOf(frame)) * InBody(frame); }

  const std::map<std::string, BodyData>& bodies() const { return bodies_; }
  const std::vector<std::string>& body_order() const { return body_order_; }
  const std::map<std::string, JointData>& joints() const { return joints_; }
  // The joint between two bodies (either way round), or nullptr.
  const JointData* JointBetween(const std::string& a, const std::string& b) const;
  // Bodies whose chain to ground passes through `root` (root included).
  std::vector<std::string> Subtree(const std::string& root) const;

 private:
  void AddOffset(const XMLElement* f, const std::string& owner_body, const std::string& key_prefix);
  // The CustomJoint SpatialTransform (three rotations applied in order, each about its axis in
  // the frame the previous ones produced, then three translations along the parent frame's
  // axes), or a WeldJoint / PinJoint, at the default coordinates: X_FM.
  Pose JointTransform(const XMLElement* j) const;
  // The value of a joint function (Constant, LinearFunction, PolynomialFunction,
  // MultiplierFunction) at coordinate value x.
  double Evaluate(const XMLElement* fn, double x) const;

  struct Pending {
    std::string key, parent;
    const XMLElement* element;
    bool resolved = false;
  };
  const Document& doc_;
  std::map<std::string, Frame> frames_;
  std::vector<Pending> pending_;
  std::map<std::string, BodyData> bodies_;
  std::vector<std::string> body_order_;
  std::map<std::string, double> coordinates_;
  std::map<std::string, JointData> joints_;
  std::map<std::string, std::string> joint_of_child_;
  std::map<std::string, Pose> pose_cache_;
};

// Mass, COM and inertia of bodies composed in a common frame G.
struct Composite {
  double mass_kg = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, G axes
};

Composite Compose(const std::vector<std::pair<const BodyData*, Pose>>& parts);

}  // namespace genu::osim_detail
