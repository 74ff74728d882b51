// (model, pose) => the trunk flexion that keeps the centre of mass over the midfoot
//
// MODEL.md §7.1 "Balance (synthetic activities)": the prescribed posture of a synthetic
// activity keeps the whole-body centre of mass over the foot-ground contact, for a two-footed
// deep knee bend over the midfoot. The pelvis and upper body's forward flexion in ground, θ,
// is the free angle: with every other body where the pose q puts it (the foot, tibia and
// insert by the prescribed foot rotation and tibia lean of q's flexion, the femur and patella
// at q, the pelvis at the femur's hip centre), the pelvis's centre of mass c (its p_BoBcm_B,
// upper body and arms included) about the hip turns about ground -Z with θ, so
//
//   Σ_b m_b x_b = M x_midfoot,   x_pelvis = x_hip + c_x cos θ + c_y sin θ
//   =>  r sin(θ + φ) = A,  r = |(c_x, c_y)|,  φ = atan2(c_x, c_y),
//       A = (M x_midfoot − Σ_{b≠pelvis} m_b x_b) / m_pelvis − x_hip,
//
// x along ground X (anterior), M the model's mass. Of the two roots the one with the upper
// body above the hip (|θ + φ| ≤ 90°) is taken; |A| > r has none. The midfoot is the subject's
// foot-ground point, on the foot (channel centre_of_mass_ap_mm measures from the same point).
//
// The contralateral leg: the model is one leg and its share of the upper body (MODEL.md §3:
// 17.8 % + 32.1 % of the body mass). In a two-footed bend the other leg mirrors this one
// about the sagittal plane, so its centre of mass has the same AP position and the
// whole-body centre of mass's AP position is the model's. The pelvis mass is taken without a
// torso-mass factor in a flexion-driven activity (it has no weight-shift windows); a
// time-driven one's (activity.trunk = "balanced" in data/activities/timed.toml) counts the
// factor of each instant, so that in single support the stance leg's share of the upper body
// is balanced over its foot.
//
// For a flexion-driven activity (activity.trunk = "balanced") the builder solves θ on a grid
// of knee flexion at the nominal pose (the initial placement with its flexion replaced) and
// fits a polynomial of flexion (FitPolynomialCurve), which the kinematics then reads as the
// prescribed trunk: the trunk stays a smooth function of q, so the exact Jacobians and the
// mass matrix apply unchanged. Where the midfoot lies ahead of the knee's neutral point
// (KneeNeutralCentreOfMass: near full extension, the knee centre behind the midfoot) the
// target is that point instead, as the quadriceps cannot hold weights that extend the knee
// (model/model_builder.cc, docs/deep_knee_bend.md §8).
#pragma once

#include <vector>

#include "engine/model.h"
#include "engine/workspace.h"

namespace genu {

struct TrunkBalance {
  double trunk_deg;    // forward flexion of the pelvis in ground, deg; NaN when out of reach
  double reach_ratio;  // A / r: the sine the solve needs; |reach_ratio| > 1 is out of reach
};

// The trunk flexion that puts the model's centre of mass target_m ahead of the midfoot along
// ground X (0: over it) at coordinates q (the trunk polynomial of `model` is not read).
// At activity time t (time-driven activities: the poses and the torso-mass factor of that
// instant; a flexion-driven activity's poses do not depend on it).
TrunkBalance SolveBalancedTrunk(const Model& model, const VectorQ& q, double target_m = 0.0,
                                double t = 0.0);

// The model's centre of mass ahead of the midfoot (m) at which the weights above the knee
// (femur, patella, pelvis and upper body) balance about the knee centre (the femur origin)
// along ground X, at coordinates q: with the centre of mass further forward the weights extend
// the knee, which the quadriceps cannot hold (docs/deep_knee_bend.md §8).
double KneeNeutralCentreOfMass(const Model& model, const VectorQ& q, double t = 0.0);

// The model's centre of mass ahead of the midfoot along ground X (m) at coordinates q, with
// the pelvis at the model's prescribed trunk (no torso-mass factor).
double CentreOfMassAheadOfMidfoot(const Model& model, const VectorQ& q);

// Least-squares polynomial fit y(x) of the lowest degree (1..max_degree) whose largest
// residual on the samples is within tolerance (the best of them when none is).
struct PolynomialCurveFit {
  Polynomial polynomial;  // monomial coefficients in x
  double max_error = 0.0;
  double worst_x = 0.0;  // where the largest residual is
};
PolynomialCurveFit FitPolynomialCurve(const std::vector<double>& x, const std::vector<double>& y,
                                      double tolerance, int max_degree);

}  // namespace genu
