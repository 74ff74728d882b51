// (named design parameters, mm and deg) => contact geometry of a parametric total knee of any
// family of MODEL.md §6 (docs/implants.md): femoral condyle point clouds, insert plateau
// surfaces (with an optional raised anterior lip), the trochlear groove surface, the patellar
// dome point cloud, and the cam-post pairs of the stabilised families (docs/contact.md). The
// families differ in their data (data/implants/<family>.toml), not in code.
//
// Frames (docs/frames.md; right knee, X anterior, Y superior, Z lateral):
//   femur F   origin at the centre of the posterior condylar (flexion-facet) arcs, midway
//             between the condyles; the lateral condyle at +Z.
//   insert I  origin at the centre of the tibial resection plane, which the insert sits on.
//   patella P origin at the centre of the patellar resection plane, X out of the bone; the
//             dome faces -X.
//
// Femoral condyles. Sagittal J-curve: with u(φ) = (-sin φ, -cos φ) the outward direction at the
// angle φ measured from the distal low point going posteriorly, the crest is the posterior arc
// p = R_p u(φ) about the origin for φ >= θ_t and the distal arc p = c_d + R_d u(φ) with
// c_d = (R_d - R_p)(sin θ_t, cos θ_t) for φ <= θ_t (tangent-continuous at θ_t). Each crest point
// carries a coronal circle of radius R_c (a toroidal condyle):
//   p(φ, ψ) = c(φ) + (R(φ) - R_c (1 - cos ψ)) u(φ) + R_c sin ψ e_z,   |ψ| <= coronal half-angle,
// whose area element is dA = R_c (R - R_c (1 - cos ψ)) dφ dψ. Points sit at the centres of a
// regular (crest arc length x coronal arc length) grid of the given spacing; each carries the
// exact area of its cell, so the weights sum to the analytic area of the sampled patch.
//
// Insert plateaus. Each compartment is the concave torus dual to the condyle: a coronal circle
// of radius R_ic swept along a sagittal circle of radius R_is, lowest (the dwell point) at
// (dwell_ap, thickness, ±separation/2) in I:
//   y - thickness = R_is - sqrt(ρ(dz)^2 - dx^2),  ρ(dz) = R_is - (R_ic - sqrt(R_ic^2 - dz^2)),
// fitted by least squares with a polynomial of fit_degree over the plateau outline (a
// superellipse |dx/a|^4 + |dz/b|^4 = 1 of the given AP length and ML width, 64 vertices), which is
// also the hull. The build refuses a fit whose RMS residual exceeds fit_tolerance_mm.
//
// Trochlear groove. Cylindrical chart about an ML axis through (axis_ap, axis_si) in F:
//   r(θ, z) = r_s(θ) + z^2 / (2 R_g),
//   r_s(θ) = R_t for θ <= -τ (a distal arc of radius R_t about the axis, the circular groove of
//            Iranpour et al. 2010), R_t / cos(θ + τ) above (the straight anterior flange tangent
//            to it, running anteriorly by τ from the femoral long axis going proximally),
// with a parabolic sulcus of curvature radius R_g at its floor; hull the rectangle
// [angle_start, angle_end] x [-half_width, half_width]; least-squares polynomial of fit_degree.
//
// Anterior lip (PCS / ultra-congruent): the plateau height gains
//   lip(dx) = H s(t)^2 (3 - 2 s(t)),  t = (dx - x_lip) / (a_front - x_lip), s = clamp(t, 0, 1),
// anterior of x_lip (dx from the dwell point; a_front the outline's anterior end), H the lip's
// height at the outline's anterior edge: a smoothstep rise, tangent to the dish where it starts.
//
// Cam-post pair (PS, ACL-substituting). The post's face is a Cartesian chart in a frame S on
// the insert whose height axis points out of the post (posterior face: -X of I; anterior face:
// +X of I), u superior (Y of I) and v = u x h: with the face's base at (post_ap, post_base_si,
// 0) in I,
//   P(u, v) = -tan(tilt) u - v^2 / (2 R_face),   hull [0, height] x [-width/2, width/2],
// exact in degree 2 (tilt + leans the face towards the post's inside going up; R_face = inf a
// flat face). The cam is a cylinder of radius r and ML width w about an ML axis through
// (cam_ap, cam_si) in F, sampled over its whole circumference on a (circumferential x ML) grid
// of the given spacing, each point carrying its cell's exact area r dθ dz. The post is solid
// polyethylene: its foundation layer is the post's AP thickness.
//
// Patellar dome. Spherical cap of radius R and base diameter D, apex at (-thickness, 0, 0) in P,
// sampled in rings of equal polar-angle step with each ring's exact area shared by its points.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "engine/contact.h"
#include "engine/polynomial_surface.h"
#include "model/config.h"
#include "model/implant_geometry.h"

namespace genu {

// Defaults: a mid-size CR design within the published ranges listed in docs/contact.md.
struct ParametricFemurParams {
  double distal_radius_mm = 40.0;        // R_d, sagittal radius of the distal facet
  double posterior_radius_mm = 20.0;     // R_p, sagittal radius of the posterior (flexion) facet
  double transition_angle_deg = 15.0;    // θ_t, from the distal low point going posteriorly
  double coronal_radius_mm = 25.0;       // R_c
  double condylar_separation_mm = 44.0;  // centre to centre, ML
  double arc_start_deg = -20.0;          // anterior-distal end of the sampled crest
  double arc_end_deg = 140.0;            // posterior end (deep flexion)
  double coronal_half_angle_deg = 30.0;  // ψ range about the crest
  double point_spacing_mm = 0.75;        // grid spacing of the cloud
};

struct ParametricPlateauParams {
  double sagittal_radius_mm = 70.0;  // R_is (low-conformity CR)
  double anterior_lip_mm = 0.0;      // H, lip height at the outline's anterior edge (0: none)
  double lip_start_mm = 10.0;        // x_lip, anterior of the dwell point
  double coronal_radius_mm = 32.5;   // R_ic (coronal conformity 1.3 with R_c = 25 mm)
  double dwell_ap_mm = 2.0;          // AP position of the dwell point in I
  double center_ap_mm = 0.0;         // AP centre of the plateau outline in I
  double ap_length_mm = 46.0;        // outline length
  double ml_width_mm = 30.0;         // outline width, centred on the dwell point's z
};

struct ParametricInsertParams {
  double thickness_mm = 10.0;  // polyethylene under the dwell points
  ParametricPlateauParams lateral, medial;
  int fit_degree = 4;
  double fit_tolerance_mm = 0.05;  // largest accepted RMS fit residual
};

struct ParametricTrochleaParams {
  double axis_ap_mm = 8.0;  // chart axis position in F
  double axis_si_mm = 6.0;
  double sulcus_radius_mm = 23.0;          // R_t, distal arc of the groove floor
  double flange_angle_deg = 0.0;           // τ
  double groove_coronal_radius_mm = 30.0;  // R_g, sulcus floor curvature radius
  double half_width_mm = 20.0;             // hull half-width in z
  double angle_start_deg = -140.0;         // hull θ range (deep flexion end)
  double angle_end_deg = 65.0;             // (proximal end of the flange)
  int fit_degree = 10;
  double fit_tolerance_mm = 0.05;
};

struct ParametricPatellaParams {
  double dome_radius_mm = 22.0;  // R
  double diameter_mm = 35.0;     // D, base of the cap
  double thickness_mm = 9.0;     // resection plane to apex
  double point_spacing_mm = 0.4;
  double reference_si_mm = 11.0;  // patella origin height in F for the reference pose, set
                                  // by a 45-55 mm patellar ligament (docs/reference_subject.md)
};

// One cam-post pair (implant.cam_post.<name>: "posterior" makes channel prefix "cam_post",
// any other name N makes "N_cam_post").
struct CamPostParams {
  std::string name = "posterior";
  bool anterior_face = false;        // the cam meets the post's anterior face (ACL substitute)
  double post_ap_mm = 2.0;           // the face's AP position at its base, insert frame
  double post_base_si_mm = 8.0;      // the face's base height, insert frame
  double post_height_mm = 18.0;      // the face's SI extent from its base
  double post_width_mm = 16.0;       // ML
  double post_tilt_deg = 0.0;        // + leans the face into the post going up
  double post_face_radius_mm = 1e9;  // coronal radius of the face (1e9: flat)
  double post_thickness_mm = 12.0;   // AP: the foundation layer under the face
  double cam_ap_mm = -12.0;          // cam axis, femur frame
  double cam_si_mm = -6.0;
  double cam_radius_mm = 7.0;
  double cam_width_mm = 16.0;
  double cam_point_spacing_mm = 0.75;
};

// The hinge of the revision families (implant.hinge): an axle on the femoral component, a
// cylinder of radius r and ML width w about the ML axis through (pin_ap, pin_si) in F, in a
// housing centred on the axle's position in the reference pose (the femur placed on the
// plateaus at full extension):
//   "ring" (rotating-bearing hinge): a bore of radius R = r + clearance in the insert, as four
//          Cartesian patches facing its centre (anterior, posterior, superior, inferior), each
//          the quarter P(u, v) = -sqrt(R^2 - u^2) with h towards the centre, fitted over
//          |u| <= R sin 50 deg (the patches overlap by 5 deg each side);
//   "slot" (fixed-bearing hinge): two flat walls `clearance` anterior and posterior of the
//          axle, housing_height tall in SI and post_width wide, on the hinge pin body (engine:
//          the body that turns about the tray's SI axis): the axle is held AP and slides freely
//          in SI. The pin body's sides (post_width apart, housing_height x post_depth) run
//          between the femoral box's walls, flat discs of the component box_clearance beyond
//          them about the axle: they hold the femur in varus-valgus and ML while it slides in
//          SI (channels hinge_lateral_*, hinge_medial_*).
// The housing's foundation layer is housing_thickness. Channels hinge_<patch>_force_N, ...
struct HingeParams {
  std::string housing = "ring";
  double pin_ap_mm = 0.0, pin_si_mm = 0.0;
  double pin_radius_mm = 6.0, pin_width_mm = 30.0, pin_point_spacing_mm = 0.75;
  double clearance_mm = 0.25;
  double housing_height_mm = 24.0;  // the slot's SI extent
  double housing_thickness_mm = 5.0;
  double post_width_mm = 16.0, post_depth_mm = 20.0;  // the pin body's sides (slot)
  double box_clearance_mm = 0.25;                     // ML, each side (slot)
  int fit_degree = 6;
};

struct ParametricImplantParams {
  ParametricFemurParams femur;
  ParametricInsertParams insert;
  ParametricTrochleaParams trochlea;
  ParametricPatellaParams patella;
  std::vector<CamPostParams> cam_posts;
  bool has_hinge = false;
  HingeParams hinge;
};

// The cam-post pair's articulation alone (for tests and the mesh path).
Articulation BuildCamPost(const CamPostParams& p);
// The hinge's articulations with the axle's centre at p_HoPin_H in the housing body's frame
// (the insert's for a ring, the pin body's for a slot), housing_body that body.
std::vector<Articulation> BuildHinge(const HingeParams& p, const Eigen::Vector3d& p_HoPin_H,
                                     int housing_body);

// Reads every "implant.femur|insert|trochlea|patella|cam_post.*" key (range-checked) of a
// parametric family (any implant.type but "mesh"). Placement and material keys are read by
// the model builder.
ParametricImplantParams ParametricImplantParamsFromConfig(const Config& config);
// The keys ParametricImplantParamsFromConfig reads from `config`, for checks that the data file
// has no stray keys.
std::vector<std::string> ParametricImplantParamKeys(const Config& config);

// Throws ConfigError naming the parameters when they describe no valid geometry or a fit
// misses its tolerance.
ImplantGeometry BuildParametricImplant(const ParametricImplantParams& params);

}  // namespace genu
