// (u, v) => height h = P(u, v), its gradient and the surface normal (fits: model/surface_fit.h).
//
// A contact surface is a height field over a chart of its own frame S:
//
//   P(u, v) = sum_{i + j <= degree} c_ij u^i v^j,
//
// coefficients in graded order (0,0), (1,0), (0,1), (2,0), (1,1), (0,2), (3,0), ... so that
// (i, j) with i + j = k sits at k (k + 1) / 2 + j. Two charts (positions p_S = (x, y, z) in S):
//
//   kCartesian:   u = x, v = z, h = y. The material lies below: a point with y < P(x, z) has
//                 penetrated by d = P - y. Outward normal n ∝ (-P_u, 1, -P_v).
//   kCylindrical: axis = z; u = atan2(y, x) in (-pi, pi] (rad), v = z, h = r = sqrt(x^2 + y^2).
//                 The material lies inside: r < P means d = P - r. With e_r = (cos u, sin u, 0)
//                 and e_u = (-sin u, cos u, 0), the surface point s = P e_r + v e_z has tangents
//                 s_u = P_u e_r + P e_u and s_v = P_v e_r + e_z, so the outward normal is
//                 n ∝ s_u x s_v = P e_r - P_u e_u - P P_v e_z. A hull must not straddle u = ±pi.
//
// The surface is bounded by a convex hull in (u, v); outside it there is no contact.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "engine/convex_hull.h"

namespace genu {

// Bounds of (u, v, h) over the hull's bounding box, for the broad phase. Heights are sampled on
// a 65 x 65 grid over the box and widened by the largest slope times a grid cell's
// half-diagonal. Second derivatives are bounded per cell of a kCells x kCells grid over the box
// (sampled 5 x 5 per cell, edges included, plus 25 %), so that Taylor bounds stay local, and
// so are heights (samples widened by slope and curvature over half a sample spacing).
struct SurfaceBounds {
  static constexpr int kCells = 16;
  double u_min = 0.0, u_max = 0.0, v_min = 0.0, v_max = 0.0;
  double h_min = 0.0, h_max = 0.0;                        // m
  double P_uu_max = 0.0, P_uv_max = 0.0, P_vv_max = 0.0;  // max |second derivatives| overall
  std::vector<double> cell_P_uu, cell_P_uv, cell_P_vv;    // per cell, u-major (kCells^2)
  std::vector<double> cell_h_max;                         // per cell, m (kCells^2)
  bool valid = false;
};

struct PolynomialSurface {
  enum class Chart { kCartesian, kCylindrical };

  Chart chart = Chart::kCartesian;
  Eigen::Matrix3d R_BS = Eigen::Matrix3d::Identity();  // orientation of S in the owner body B
  Eigen::Vector3d p_BoSo_B = Eigen::Vector3d::Zero();  // origin of S from B's origin, in B, m
  int degree = 0;
  std::vector<double> coefficients;  // c_ij in graded order, SI (m, rad) ((degree+1)(degree+2)/2)
  ConvexHull hull;                   // counter-clockwise polygon in (u, v)
  SurfaceBounds bounds;              // set by UpdateBounds()

  static int NumCoefficients(int degree) { return (degree + 1) * (degree + 2) / 2; }
  static int Index(int i, int j) { return (i + j) * (i + j + 1) / 2 + j; }

  double Height(double u, double v) const;
  void Gradient(double u, double v, double* dPdu, double* dPdv) const;
  void SecondDerivatives(double u, double v, double* d2Pdu2, double* d2Pdudv, double* d2Pdv2) const;
  // Unit outward normal at the surface point over (u, v), in S.
  Eigen::Vector3d Normal_S(double u, double v) const;
  // The surface point over (u, v), in S.
  Eigen::Vector3d Point_S(double u, double v) const;
  // Chart coordinates (u, v, h) of a point given in S.
  Eigen::Vector3d Chart_S(const Eigen::Vector3d& p_SoP_S) const;

  // Checks the coefficient count and the hull, then computes `bounds`. Call after setting the
  // coefficients and the hull; throws std::invalid_argument on inconsistent data.
  void UpdateBounds();
  // Upper bound of P over the box [u0 ± du] x [v0 ± dv] (inside the bounds' box) from the
  // second-order Taylor expansion at the centre and the second-derivative bounds of the cells
  // the box covers.
  double HeightUpperBound(double u0, double v0, double du, double dv) const;
  // The second-order part of that bound: max over the box of |P - (first-order Taylor)|,
  // 0.5 (P_uu du^2 + 2 P_uv du dv + P_vv dv^2) with the cells' second-derivative bounds.
  double RemainderBound(double u0, double v0, double du, double dv) const;
  // Upper bound of P over the same box from the cells' height bounds alone (no evaluation).
  double CellHeightBound(double u0, double v0, double du, double dv) const;
};

}  // namespace genu
