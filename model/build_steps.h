// The builder's steps (model/model_builder.cc composes them into BuildModel): what each reads
// and checks, by job. Internal to model/: only the builder and its step files include this.
//   segments     model/build_segments.cc    subject mass, segment inertias, landmarks
//   soft tissue  model/build_soft_tissue.cc ligaments, muscles, reference pose, slack lengths
//   activity     model/build_activity.cc    flexion- and time-driven activities, co-contraction,
//                                           the controller, loading, EMG,
//                                           the balanced trunk
//   placement    model/build_placement.cc   implant geometry and the placed components
//   bearing      model/build_bearing.cc     the mobile bearing, hinge pin and ML spring
#pragma once

#include <numbers>
#include <string>

#include <Eigen/Core>

#include "engine/model.h"
#include "engine/small_matrix.h"
#include "engine/units.h"
#include "engine/workspace.h"
#include "model/config.h"
#include "model/implant_geometry.h"
#include "model/shared_parts.h"

namespace genu::build {

inline constexpr double kStandardGravity = 9.81;  // m/s^2, as in MODEL.md's body weight

// Parsers shared by the steps; each reports a bad value through c.Problem and returns a
// placeholder so that checking goes on.
int ParseBody(const Config& c, const std::string& path);

MuscleGroup ParseMuscleGroup(const Config& c, const std::string& path);

Polynomial ParsePolynomial(const Config& c, const std::string& path);

Eigen::Matrix3d ToEigen(const Mat3<double>& R);

// The subject's mass, segment inertias and landmarks (subject.*).
void ReadSegments(const Config& c, Model& m);

// The ligament bundles the implant family keeps (implant.retained_ligaments, by each bundle's
// structure), and the muscles (subject.ligaments, .muscles).
void ReadSoftTissue(const Config& c, Model& m);

// The co-contraction as polynomials of knee flexion (activity.hamstrings_poly_N and
// gastrocnemius_poly_N: the flexion-driven and measured activities).
void ReadCoContractionPolynomials(const Config& c, Model& m);

// What every activity has: the quadriceps controller's gains, the posture moments and the
// contralateral hip spring.
void ReadController(const Config& c, Model& m);

// The activity: its driver (activity.driver: "flexion", "tables" over activity %, or
// "measured"), prescribed motions and loading.
void ReadActivity(const Config& c, Model& m);

// activity.trunk = "balanced" (model/balance.h): the trunk flexion that keeps the centre of
// mass over the midfoot, solved at the nominal pose (the initial placement with its flexion
// replaced) on a 1 deg grid of knee flexion over the activity's range and 5 deg beyond it,
// then fitted by the lowest-degree polynomial of flexion (at most 10) within 0.1 deg of every
// grid value, or the closest of them (0.14 deg for the default bend; beyond 0.5 deg: refused).
// Near full extension the knee centre lies behind the midfoot (44 mm standing, reference
// subject), and a centre of mass over the midfoot would hang the weights ahead of the knee,
// extending it with nothing but the quadriceps to hold it: there the target is the knee's
// neutral point (KneeNeutralCentreOfMass), with a smooth minimum of width 10 mm between the
// two. The kinematics reads the fit as the prescribed trunk.
void SetBalancedTrunk(const Config& c, Model& m);

// activity.trunk = "balanced" for an activity of tables (data/activities/timed.toml): the trunk
// flexion that keeps the centre of mass over the midfoot at each instant (or over the knee's
// neutral point where that lies behind it, as SetBalancedTrunk), with the instant's torso-mass
// factor, solved every 0.5 % of the activity at the initial placement with the desired
// flexion of the instant, and splined in time.
void SetBalancedTimedTrunk(const Config& c, Model& m);

// Reference positions the activity needs from the initial pose: the hip spring's rest point.
void SetActivityReferences(Model& m);

// The surgical placement and the bearing material (implant.placement.*, implant.material.*),
// read and range-checked in the first pass with the other keys, so that a problem there is
// listed with every other one (`genu check`) before any geometry is built.
struct PlacementParams {
  double tibial_slope = 0.0, tibial_varus = 0.0, tibial_rotation = 0.0;  // rad
  double femoral_rotation = 0.0;                                         // rad
  double patellar_height_mm = 0.0;
  double youngs_modulus_MPa = 0.0, poisson_ratio = 0.0, damping_s_per_m = 0.0;
  double friction_coefficient = 0.0, friction_velocity_m_per_s = 0.0;
};
PlacementParams ReadPlacement(const Config& c);

// The implant's contact geometry (parametric or meshes, through `shared` when given), its
// contact pairs and bodies on the model.
void BuildImplant(const Config& c, const PlacementParams& placement, Model& m,
                  ImplantGeometry& geometry, SharedParts* shared);

// The implant's turning parts (implant.bearing, .pin, .ml_spring): the coordinates they
// activate (Model::active), the axes, stops, friction and the pin body, and the ML spring's
// femoral points; read in the first pass with the other keys. What needs the implant built
// (the insert's mass) is returned for SetInsertInertia.
struct BearingParams {
  bool mobile = false;
  double insert_inertia_kg_m2 = 0.0;  // about SI; 0 = a uniform plate of the footprint
  double footprint_ap_m = 0.0, footprint_ml_m = 0.0;
};
BearingParams ReadBearing(const Config& c, Model& m);

// A mobile insert's moment of inertia about its SI axis (through its centre of mass):
// implant.bearing.inertia_kg_m2, or a uniform plate of the footprint, m (ap^2 + ml^2) / 12
// (0.0005 body mass, 50 x 75 mm: 2.3e-5 kg m^2 for 75 kg). A fixed insert keeps the inertia
// placement gave it.
void SetInsertInertia(const BearingParams& params, Model& m);

// The ML spring's insert points: where its femoral points are in the initial pose (q_initial).
void SetBearingReferences(Model& m);

// Zero femur height: at the given flexion (rad), with no axial rotation, choose adduction and
// the superior translation so that both condyles just touch their plateaus. Then zero patella
// height. Without `extension` the patella starts at the implant's reference pose on the
// femur, its pose at full extension. With it (settling's first start at a flexed knee) it is
// first carried along the trochlea: turned about the trochlear axis (femoral Z through the
// trochlea's chart origin), as it rides the groove in a bend, by the angle that keeps the
// patellar ligament at its length in the extension placement `extension` (the ligament's
// length changes little from 30 to 110 deg in a weight-bearing lunge in vivo, PubMed Central
// PMC1945121), or the angle that comes closest to it within the knee's flexion. The patella turns
// with its orbit, so it starts over-flexed (by ~30 deg at 90 deg) and settling turns it back. Deep
// in flexion the extension pose leaves the patella tens of millimetres from the groove it should
// sit in.
VectorQ PlaceComponents(const PlacementParams& placement, const ImplantGeometry& geometry,
                        const Model& m, double flexion, const VectorQ* extension);

// The pose at which the reference-pose strains hold (subject.reference_pose): the placement at
// full extension (placed = true), whatever the activity's initial flexion, so that a subject's
// slack lengths do not depend on the activity; or coordinates given in the configuration.
struct ReferencePoseSpec {
  bool placed = true;
  VectorQ q = VectorQ::Zero();
};

// subject.reference_pose.
ReferencePoseSpec ReadReferencePose(const Config& c);

// Slack lengths from the strains at the reference pose.
void SetSlackLengths(Model& m);

}  // namespace genu::build
