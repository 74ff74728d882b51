// (STL surfaces of the components, sampling and fit settings) => contact geometry of an implant
// given by meshes (MODEL.md §5.4, §6; docs/implant_mesh.md): femoral condyle point clouds and the
// patellar button cloud by area-weighted sampling of the triangles, the insert plateaus and the
// trochlear groove as least-squares polynomial surfaces bounded by the convex hull of the mesh's
// projection, and the component frames derived from the geometry so that the surgical
// placement parameters of the parametric PCR (model/implant_parametric.h) apply unchanged.
//
// Every file is read in one unit and mapped to genu's axes by a signed permutation A
// (implant.file_axes): p_G = A p_file. In G (X anterior, Y superior, Z lateral):
//
//   femur F    the posterior (flexion) facet of each condyle, the samples whose outward normal
//              makes an angle in [facet_start, facet_end] with the distal direction going
//              posteriorly (and |n_z| < 0.5), gives a sagittal centre: the least-squares
//              intersection of the normal lines projected on the sagittal plane (area-weighted;
//              exact for a toroidal condyle, whose normals all pass through the sagittal
//              centre of its crest). F's origin is the midpoint
//              of the two centres, Z_F runs from the medial to the lateral centre (the condyle
//              axis), X_F is G's X made orthogonal to Z_F, Y_F = Z_F x X_F. This is the PCR's
//              femoral frame: the origin at the centre of the posterior condylar arcs.
//   insert I   Y_I is the outward normal of the tray plane: the insert solid's underside (its
//              lowest down-facing triangles, area-weighted), or G's XZ plane when no solid is
//              given. The origin is the midpoint of the two plateaus' lowest vertices projected on
//              that plane; X_I is G's X made orthogonal to Y_I, Z_I = X_I x Y_I.
//   patella P  the button is an open mesh whose rim lies on the resection plane: X_P is the
//              plane normal (the mesh's total area vector) pointing away from the dome, the origin
//              is the centroid of the rim, Y_P is G's Y made orthogonal to X_P.
//
// Sampling. Each triangle is cut into k^2 similar sub-triangles, k = ceil(longest edge /
// (spacing / 2)), with a sample at each sub-triangle's centroid carrying a k^-2 share of the area;
// the samples are then binned into cubes of side `spacing` (aligned with the component frame)
// and each cube becomes one point: the sample nearest to the cube's area-weighted mean, with the
// summed area. Deterministic, no random numbers; the areas sum to the mesh area exactly.
//
// Cam-post pairs. The cam's file is sampled into a cloud in F like the condyles; the post's
// file gives the face: the samples whose outward normal (from the facets' winding, as STL
// defines it) lies within max_slope of the face's
// direction (posterior face: -X of I; anterior: +X), fitted h = P(u, v) in the parametric
// post's chart (model/implant_parametric.h: h out of the post, u superior) about the face
// samples' mean AP position and lowest height, bounded by their hull.
//
// Fits. A plateau is h = P(u, v) with u = x_I - x_0, v = z_I - z_0, h = y_I - y_0 about its lowest
// vertex (x_0, y_0, z_0); the trochlea is r = P(θ, z) in the PCR's cylindrical chart about the
// ML axis through (axis_ap, axis_si) in F, fitted to the samples inside [angle_start, angle_end]
// x [-half_width, half_width] whose outward normal points away from the axis (n . e_r > 0.5).
// Samples for the fits are the unbinned sub-triangle centroids at half the cloud spacing. Hulls
// are simplified: vertices are dropped, least area cut off first, while the loss stays below
// 0.2 % of the hull's area.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "model/config.h"
#include "model/implant_geometry.h"

namespace genu {

// A file named by a configuration key: for error messages that name the key and the file.
struct MeshFileKey {
  std::string key;     // e.g. "implant.femur.stl_file"
  std::string value;   // as written
  std::string source;  // the configuration file (or "--set") that set it
  std::string path;    // resolved: relative values against the source file's directory
  bool empty() const { return value.empty(); }
  // "SOURCE: KEY = "VALUE" (PATH)"
  std::string Describe() const;
};

struct MeshImplantParams {
  std::string family = "pcr";
  double metres_per_unit = 1.0;
  Eigen::Matrix3d A_GFile = Eigen::Matrix3d::Identity();  // p_G = A p_file (signed permutation)

  MeshFileKey femur_file;
  double femur_spacing_mm = 0.75;
  double arc_start_deg = -20.0, arc_end_deg = 140.0;
  double facet_start_deg = 30.0, facet_end_deg = 100.0;

  MeshFileKey lateral_file, medial_file, base_file;  // base may be empty
  double insert_fit_height_mm = 2.0;  // the dish: triangles within this height of the lowest vertex
  int insert_fit_degree = 8;
  double insert_fit_tolerance_mm = 0.05, insert_fit_max_residual_mm = 0.25;

  double trochlea_axis_ap_mm = 8.0, trochlea_axis_si_mm = 6.0;
  double trochlea_angle_start_deg = -140.0, trochlea_angle_end_deg = 65.0;
  double trochlea_half_width_mm = 20.0;
  double trochlea_max_slope_deg = 35.0;  // normals further than this from radial are not fitted
  int trochlea_fit_degree = 10;
  double trochlea_fit_tolerance_mm = 0.1, trochlea_fit_max_residual_mm = 0.5;

  MeshFileKey patella_file;
  double patella_spacing_mm = 0.4;
  double patella_reference_si_mm = 11.0;

  // Cam-post pairs (implant.cam_post.<name>, a stabilised family's): both files or neither.
  struct CamPost {
    std::string name;
    bool anterior_face = false;
    MeshFileKey cam_file, post_file;
    double spacing_mm = 0.75, post_thickness_mm = 12.0;
    int fit_degree = 4;
    double fit_tolerance_mm = 0.05, fit_max_residual_mm = 0.25, max_slope_deg = 45.0;
  };
  std::vector<CamPost> cam_posts;
};

// Reads the implant.* keys of the mesh template (range-checked, files resolved) after checking
// implant.type = "mesh". Placement and material keys are read by the model builder.
MeshImplantParams MeshImplantParamsFromConfig(const Config& config);

// A component frame in G (the file's frame after scaling and axis mapping): p_G = R p_X + o.
struct ComponentFrame {
  Eigen::Matrix3d R_GX = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_GoXo_G = Eigen::Vector3d::Zero();  // m
};

struct MeshImplant {
  ImplantGeometry geometry;  // the same contact geometry as the parametric implant's
  ComponentFrame femur, insert, patella;
  double lateral_facet_radius_m = 0.0, medial_facet_radius_m = 0.0;  // mean, from the centres
  double femur_mesh_area_m2 = 0.0, patella_mesh_area_m2 = 0.0;
};

// Reads the files and builds the geometry. Throws ConfigError naming the key and the file for a
// file that cannot be read or is corrupt, geometry that does not give a frame, and a fit whose
// RMS or largest residual exceeds its tolerance (with the residual and the tolerance).
MeshImplant BuildMeshImplant(const MeshImplantParams& params);

// One line per fit and frame, mm: for `genu import-grand-challenge` and the docs.
std::string DescribeMeshImplant(const MeshImplant& implant);

// Parses implant.file_axes ("-x +y -z": the file axes that become genu's X, Y, Z); throws
// std::invalid_argument with the rule when it is not a right-handed signed permutation.
Eigen::Matrix3d ParseFileAxes(const std::string& text);

}  // namespace genu
