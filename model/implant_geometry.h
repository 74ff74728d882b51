// The contact geometry an implant builder makes, whatever the family or the source (the PCR's
// parameters, model/implant_parametric.h; STL meshes, model/implant_mesh.h): the femoral condyle
// clouds, the insert plateaus, the trochlea and the patellar dome, with the landmarks placement
// needs, and the reference poses in which they just touch.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "engine/contact.h"
#include "engine/model.h"
#include "engine/polynomial_surface.h"

namespace genu {

struct SurfaceFitReport {
  double rms_residual_m = 0.0, max_residual_m = 0.0;
};

// One articulation: a point cloud on one body against a surface on another, with its role
// (engine/model.h). Both in their owner bodies' frames at neutral placement.
struct Articulation {
  std::string name;  // the channel prefix: "tf_lateral", "tf_medial", "patellofemoral", ...
  ContactRole role = ContactRole::kTibiofemoralLateral;
  int cloud_body = kFemur, surface_body = kInsert;
  PointCloud cloud;
  PolynomialSurface surface;
  SurfaceFitReport fit;  // of the surface to its source samples
  // The polyethylene layer under the surface, m; 0: the implant's layer for the role
  // (ImplantGeometry::LayerThickness_m). A cam-post pair's is the post's own thickness.
  double layer_thickness_m = 0.0;
};

// The articulations an implant builder makes, named and with their roles, and the landmarks
// placement needs. Placement turns every articulation into a contact pair (its foundation
// modulus from the layer under it: the patellar button for the patellofemoral role, the insert
// for every other); the outputs address pairs by role and name. A new pair (a cam on a post)
// is one more articulation from its family's builder.
struct ImplantGeometry {
  // The three of every family: the condyles on the insert's plateaus and the patellar dome on
  // the trochlea (StandardArticulations).
  std::vector<Articulation> articulations;
  double insert_thickness_m = 0.0;      // polyethylene under the dwell points
  double patella_thickness_m = 0.0;     // polyethylene under the dome apex
  double patella_reference_si_m = 0.0;  // patella origin height for the reference
  Eigen::Vector3d lateral_low_point_F, medial_low_point_F;      // distal-most condyle points
  Eigen::Vector3d lateral_dwell_point_I, medial_dwell_point_I;  // lowest plateau points
  double femur_condyle_area_m2 = 0.0;  // analytic area of one sampled condyle patch
  double patella_dome_area_m2 = 0.0;   // analytic area of the cap

  // The articulation of a role; throws std::logic_error when the implant has none.
  Articulation& Of(ContactRole role);
  const Articulation& Of(ContactRole role) const;
  // The thickness of the polyethylene under an articulation, m: its own when it states one,
  // else the patellar button's for the patellofemoral role and the insert's for the others.
  double LayerThickness_m(const Articulation& a) const;
};

// The channel prefix of the cam-post pair implant.cam_post.<name>: "cam_post" for the
// posterior one, "<name>_cam_post" for any other (the BCS's "anterior_cam_post").
std::string CamPostChannel(const std::string& name);

// The frame of a Cartesian face (a post's, a hinge housing's) in its body B: h (the chart's
// height, out of the material) along h_B, u along u_B, v = u x h.
Eigen::Matrix3d FaceFrame(const Eigen::Vector3d& u_B, const Eigen::Vector3d& h_B);

// The lateral and medial condyles on their plateaus (femur on insert) and the dome on the
// trochlea (patella on femur), empty, for a builder to fill.
std::vector<Articulation> StandardArticulations();

// Reference poses at full extension (rotations identity) in which the discrete clouds exactly
// touch the fitted surfaces (deepest point at zero penetration):
//   p_IoFo_I: femur origin in I, condyle low points over the dwell points (x = dwell - low), the
//             height making the deepest condyle point touch (for "zero femur height");
//   p_FoPo_F: patella origin in F at height patella_reference_si, z = 0, x making the deepest
//             dome point touch the trochlea (for "zero patella height").
struct ImplantReferencePoses {
  Eigen::Vector3d p_IoFo_I;
  Eigen::Vector3d p_FoPo_F;
};
ImplantReferencePoses ReferencePosesOf(const ImplantGeometry& geometry);

// Deepest penetration P - h of a cloud posed at (R_BC, p_BoCo_B) over the points inside the
// hull (-inf when none is inside), m.
double DeepestPenetration(const PointCloud& cloud, const PolynomialSurface& surface,
                          const Eigen::Matrix3d& R_BC, const Eigen::Vector3d& p_BoCo_B);

}  // namespace genu
