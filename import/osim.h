// OpenSim 4 knee model (.osim, XML) => genu subject + implant configuration (TOML) + meshes
//
// Reads a model of the OpenSim JAM family (Lenhart et al. 2015; Smith et al. 2018): bodies,
// CustomJoint / WeldJoint / PinJoint kinematics, Blankevoort1991Ligament bundles, the knee's
// muscles with their wrap objects and the Smith2018 contact meshes. Every body is posed at the
// coordinates' default values, so genu's frames (docs/frames.md) are the OpenSim joint frames
// there:
//   femur   = the knee joint's frame on the femur        tibia = the knee joint's frame on the
//   tibia patella = the patellofemoral joint's frame on the patella foot    = the ankle joint's
//   frame on the talus (talus, calcaneus and toes composed) pelvis  = the hip joint's frame on the
//   pelvis (pelvis, trunk, head and arms composed)
// The default pose becomes the subject's reference pose (subject.reference_pose), so each
// bundle's reference-pose strain L_default / L0 - 1 gives back the .osim slack length exactly.
// Everything genu does not represent is listed in `unsupported` (and in the report), never
// dropped silently. The mapping and every approximation: docs/osim_import.md.
#pragma once

#include <Eigen/Core>

#include <array>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/model.h"
#include "model/stl.h"

namespace genu {

// A problem with an .osim file: the message names the file, the element, the value and the rule.
class OsimError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OsimImportOptions {
  std::string side = "r";  // the knee imported: bodies femur_<side>, tibia_<side>, ...
  double height_m = 0.0;   // subject height; 0 = estimated from the segment lengths
  // Bundles whose path touches a wrap object at the default pose: false keeps the .osim slack
  // length on genu's straight bundle (slacker than the wrapped path); true keeps the wrapped
  // path's strain and stiffness per unit strain there instead (docs/osim_import.md).
  bool match_wrapped_strain = false;
  // A model without a femoral, tibial and patellar Smith2018ContactMesh (or whose mesh files are
  // missing) is refused, unless this is set: then run.toml uses genu's default parametric
  // implant (`genu import-osim --parametric-implant`).
  bool parametric_implant = false;
};

// One Blankevoort bundle as imported.
struct OsimBundle {
  std::string name;
  double slack_length_m = 0.0;      // the .osim slack length
  double linear_stiffness_N = 0.0;  // the .osim stiffness, N per unit strain
  double default_length_m = 0.0;    // the path through its points at the default pose
  // Length of the path parts genu holds at their default-pose length (segments within one
  // genu body, and segments outside the knee for paths with more than two points); genu's
  // bundle runs over the rest, so its length is default_length_m - frozen_length_m there.
  double frozen_length_m = 0.0;
  std::vector<std::string> wrap_objects;   // named in the path; genu's bundle is straight
  std::vector<std::string> wraps_crossed;  // of those, the ones the straight path crosses
  // The path's length with its wrap contact at the default pose (the shortest path around the
  // objects it crosses; default_length_m when it crosses none).
  double wrapped_length_m = 0.0;
  // True when the path touches a wrap object at the default pose and the import keeps its
  // strain (OsimImportOptions::match_wrapped_strain): genu's straight bundle then has the path's
  // strain and stiffness per unit strain there (L0 and k rescaled), not its lengths.
  bool strain_matched = false;
};

struct OsimImport {
  std::string model_name;
  std::string source_path;
  std::string subject_toml, implant_toml, run_toml, report;
  // STL files for OUT_DIR/meshes/<name>, each in its genu body frame (m).
  std::vector<std::pair<std::string, TriangleMesh>> meshes;
  Eigen::Matrix<double, kNq, 1> q_default = Eigen::Matrix<double, kNq, 1>::Zero();
  // genu's body frames in the OpenSim joint frames above (identity when the mesh implant
  // cannot be built; otherwise its femoral and patellar component frames, and the tray's
  // origin for the tibia): p_Joint = R_JointGenu p_Genu + p_JointoGenuo_Joint.
  std::array<Eigen::Matrix3d, kNumBodies> R_JointGenu;
  std::array<Eigen::Vector3d, kNumBodies> p_JointoGenuo_Joint;
  // The tray's orientation in the tibia as genu's placement angles, deg.
  double tibial_slope_deg = 0.0, tibial_varus_deg = 0.0, tibial_rotation_deg = 0.0;
  std::vector<OsimBundle> ligaments;
  std::vector<std::string> unsupported;  // one line per element genu does not represent
};

// Throws OsimError for a missing or malformed file and for the elements the mapping needs
// (the knee, hip, ankle and patellofemoral joints; their functions; masses) when they are
// absent or not understood.
OsimImport ImportOsim(const std::string& osim_path, const OsimImportOptions& options = {});

// Writes subject.toml, implant.toml, run.toml, import_report.txt and meshes/*.stl into out_dir
// (created if needed); throws std::runtime_error naming a file that cannot be written.
void WriteOsimImport(const OsimImport& imported, const std::string& out_dir);

}  // namespace genu
