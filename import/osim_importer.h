// OpenSim model => genu's subject, implant and run texts: the Importer and what its stages share
//
// Private to the OpenSim import. ImportOsim (import/osim.cc) runs an Importer once in the
// OpenSim joint frames and, when the mesh implant can be built, again in its component frames.
// Run() calls the stages in this order, each in the file named beside it:
//   CheckUnits, FindBodies, SetFrames, Segments  import/osim_importer.cc (bodies, frames, masses)
//   Ligaments                                    import/osim_ligaments.cc
//   Muscles                                      import/osim_muscles.cc
//   (WrapObjects, for both)                      import/osim_wrap_objects.cc
//   Contact                                      import/osim_contact.cc
//   OtherForces                                  import/osim_importer.cc (what is not mapped)
//   WriteTexts                                   import/osim_writer.cc (the TOML and the report)
#pragma once

#include <Eigen/Core>

#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "engine/model.h"
#include "import/osim.h"
#include "import/osim_document.h"
#include "import/osim_skeleton.h"
#include "infra/quoting.h"

namespace genu::osim_detail {

// TOML text (import/osim_writer.cc).
// Shortest text that reads back to the same double.
std::string Num(double v);
std::string Vec(const Eigen::Vector3d& v, double scale = 1.0);
// TomlString and IsBareTomlKey: infra/quoting.h.

// Wrap objects (import/osim_wrap_objects.cc).
// Does the straight segment a-b (ground) enter a wrap object's volume?
bool SegmentCrosses(const Document& doc, const XMLElement* w, const Pose& X_ground_wrap,
                    const Eigen::Vector3d& a, const Eigen::Vector3d& b);
// Length of the shortest path from a to b (ground) outside a convex wrap object (ellipsoid,
// cylinder taken as infinite, sphere): a string of 60 points pulled tight, each moved to the
// midpoint of its neighbours and pushed back onto the surface (radially) when inside, 3000
// times. It estimates the length of an OpenSim path in contact with its wrap object; the
// shortest side is taken, whatever the object's quadrant.
double WrappedLength(const Document& doc, const XMLElement* w, const Pose& X_ground_wrap,
                     const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// A path point on a genu body (body < 0: on a body genu does not represent).
struct GenuPoint {
  int body = -1;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // genu body frame, m
  Eigen::Vector3d ground = Eigen::Vector3d::Zero();
  std::string osim_body;
};

// What the mesh implant makes of the meshes: genu's body frames in the OpenSim joint frames
// (identity: the joint frames themselves), the tray's placement angles in the tibia, and the
// trochlea's fit degree (0: the template's).
struct ImplantFit {
  std::array<Pose, kNumBodies> component{};
  double slope_deg = 0.0, varus_deg = 0.0, rotation_deg = 0.0;
  int trochlea_fit_degree = 0;
};

class Importer {
 public:
  // component[b]: genu's frame of body b in its OpenSim joint frame (identity: the joint frame
  // itself; the mesh implant's derived component frames otherwise).
  Importer(const std::string& path, const OsimImportOptions& options, const ImplantFit& fit)
      : doc_(path), skeleton_(doc_), options_(options), fit_(fit), component_(fit.component) {}

  OsimImport Run();

 private:
  void Unsupported(const std::string& line) { out_.unsupported.push_back(line); }

  void CheckUnits();
  // The body `name`, or a failure that lists the model's bodies.
  std::string Need(const std::string& name);
  const JointData& NeedJoint(const std::string& a, const std::string& b, const char* what);
  void FindBodies();
  // Genu body frames in their OpenSim bodies.
  void SetFrames();
  // A path point's socket frame and location => its genu body and position there.
  GenuPoint Point(const std::string& socket, const Eigen::Vector3d& location,
                  const XMLElement* where);
  // Masses, COMs and inertias of genu's segments; the foot-ground point; the height.
  void Segments();
  // Blankevoort1991Ligament bundles => [subject.ligaments.*].
  void Ligaments();
  // name -> (element, X_ground_wrap)
  std::map<std::string, std::pair<const XMLElement*, Pose>> WrapObjects();
  // The knee's muscles => [subject.muscles.*]; the groups' wrap cylinders => [subject.wrapping.*].
  void Muscles();
  // The Smith2018 contact meshes => genu's mesh implant (docs/implant_mesh.md).
  void Contact();
  // Every other force, constraint, controller, probe, component, marker and joint => listed
  // in `unsupported`.
  void OtherForces();
  // The subject, implant and run files and the report.
  void WriteTexts();

  std::string insert_lateral() const { return has_insert_ ? "meshes/insert_lateral.stl" : ""; }
  std::string insert_medial() const { return has_insert_ ? "meshes/insert_medial.stl" : ""; }

  Document doc_;
  Skeleton skeleton_;
  OsimImportOptions options_;
  OsimImport out_;
  std::string femur_, tibia_, patella_, talus_, pelvis_;
  std::vector<std::string> foot_parts_, hat_, joints_seen_;
  std::map<std::string, int> genu_body_;
  std::map<std::string, std::string> wrap_body_;
  ImplantFit fit_;
  std::array<Pose, kNumBodies> component_;
  std::array<Pose, kNumBodies> X_joint_;  // the OpenSim joint frames in ground, default pose
  std::array<Pose, kNumBodies> X_frame_;  // genu body frames in ground at the default pose
  std::array<Composite, kNumBodies> segments_;
  Eigen::Vector3d hip_in_femur_, ankle_in_tibia_, foot_ground_;
  double total_mass_kg_ = 0.0, height_m_ = 0.0;
  std::string ligament_toml_, muscle_toml_, wrapping_toml_;
  std::string femur_mesh_, patella_mesh_, insert_base_;
  double insert_split_mm_ = 0.0;
  bool has_insert_ = false;
  double material_e_mpa_ = 0.0, material_nu_ = 0.0, material_thickness_mm_ = 0.0;
};

}  // namespace genu::osim_detail
