// The contact geometry an implant builder makes, whatever the family or the source (the PCR's
// parameters, model/implant_pcr.h; STL meshes, model/implant_mesh.h): the femoral condyle
// clouds, the insert plateaus, the trochlea and the patellar dome, with the landmarks placement
// needs, and the reference poses in which they just touch.
#pragma once

#include <Eigen/Core>

#include "engine/contact.h"
#include "engine/polynomial_surface.h"

namespace genu {

struct SurfaceFitReport {
  double rms_residual_m = 0.0, max_residual_m = 0.0;
};

struct ImplantGeometry {
  PointCloud femur_lateral, femur_medial;             // in F
  PolynomialSurface plateau_lateral, plateau_medial;  // owner I
  PolynomialSurface trochlea;                         // owner F, cylindrical chart
  PointCloud patella_dome;                            // in P
  double insert_thickness_m = 0.0;                    // polyethylene under the dwell points
  double patella_thickness_m = 0.0;                   // polyethylene under the dome apex
  double patella_reference_si_m = 0.0;                // patella origin height for the reference
  Eigen::Vector3d lateral_low_point_F, medial_low_point_F;      // distal-most condyle points
  Eigen::Vector3d lateral_dwell_point_I, medial_dwell_point_I;  // lowest plateau points
  SurfaceFitReport plateau_lateral_fit, plateau_medial_fit, trochlea_fit;
  double femur_condyle_area_m2 = 0.0;  // analytic area of one sampled condyle patch
  double patella_dome_area_m2 = 0.0;   // analytic area of the cap
};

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
