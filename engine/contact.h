// (pose and velocity of a point-cloud body C relative to a surface body B) => contact force on C
//
// Elastic-foundation contact (Blankevoort et al., J Biomech 24:1019-1031, 1991; Bei & Fregly,
// Med Eng Phys 26:777-789, 2004) between a point cloud on body C and a polynomial height-field
// surface bounded by a convex hull on body B (engine/polynomial_surface.h gives the charts).
// Each cloud point i, with area A_i, is taken into the surface frame S and its chart coordinates
// (u_i, v_i, h_i). If (u_i, v_i) lies inside the hull and the point is below the surface,
//
//   d_i    = P(u_i, v_i) - h_i > 0                          penetration, m
//   p_i    = K d_i                                          pressure, Pa
//   ḋ_i    = -n_i . v_i                                     approach rate, m/s
//   f_i    = max(0, A_i p_i (1 + c ḋ_i))                    N
//
// with n_i the surface's unit outward normal at (u_i, v_i) and v_i the velocity of the cloud
// point relative to B. The force f_i n_i acts on C at the cloud point (pushing it out of the
// surface); B receives the opposite. K = E (1 - ν) / ((1 + ν)(1 - 2ν) h_layer) is the
// foundation modulus of a thin linear-elastic layer of thickness h_layer on a rigid backing
// (Bei & Fregly 2004, eq. 2); c (s/m) is the Hunt-Crossley-like damping factor, so the damping
// force vanishes with the depth and contact starts without an impulse.
//
// Friction (MODEL.md §5.4, optional; μ ≈ 0.04 for CoCr on UHMWPE): each point in contact also
// receives the regularised Coulomb force g_i (N, on C; B receives the opposite), with t_i the
// point's sliding velocity (v_i less its normal part):
//
//   t_i = v_i + ḋ_i n_i
//   g_i = -μ f_i t_i / sqrt(|t_i|² + v_ε²)
//
// which is Coulomb's μ f_i against the sliding direction when |t_i| ≫ v_ε and a viscous
// μ f_i / v_ε below it, so that it stays smooth for the integrator (docs/contact.md).
//
// The kernel processes the cloud in spatially compact blocks of at most 64 points, each bounded
// by a sphere and a box along its principal axes. A block (and first the whole cloud) is skipped
// when it cannot reach below the surface: its chart footprint misses the hull's box, its lowest
// height lies above the surface's height bounds over the footprint, or a depth bound from the
// tangent plane at the footprint centre (the box's reach along the surface normal plus a
// second-order remainder) is negative. Blocks whose footprint lies inside the hull skip the
// per-point hull test. Blocks that survive run four structure-of-arrays passes, each a loop over
// contiguous arrays that GCC vectorizes (docs/contact.md):
//   1. transform the points into S and compute (u, v, h), atan2 by FastAtan2 below;
//   2. hull edge distances (engine/convex_hull.h);
//   3. P, P_u, P_v by nested Horner evaluation, unrolled over the coefficients for degree <= 12;
//   4. normals, approach rates, forces and the sums, with branch-free selects.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/polynomial_surface.h"

namespace genu {

// Point cloud in its owner body's frame C, structure of arrays.
struct PointCloud {
  static constexpr int kMaxBlockSize = 64;

  std::vector<double> x, y, z;  // point positions p_CoP_C, m (npoints)
  std::vector<double> area;     // area each point represents, m^2 (npoints)
  // Bounds of all points: a box along the principal axes of the points (columns of
  // bound_axes_C, half-extents in bound_half_extents_m) centred at bound_center_C, and the
  // sphere about the same centre.
  Eigen::Vector3d bound_center_C = Eigen::Vector3d::Zero();
  double bound_radius_m = 0.0;
  Eigen::Matrix3d bound_axes_C = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bound_half_extents_m = Eigen::Vector3d::Zero();

  // Blocks: points [block_begin[b], block_begin[b + 1]) with their own bounds, as above.
  std::vector<int> block_begin;                                        // (nblocks + 1)
  std::vector<double> block_center_x, block_center_y, block_center_z;  // in C, m (nblocks)
  std::vector<double> block_radius_m;                                  // (nblocks)
  std::vector<Eigen::Matrix3d> block_axes_C;                           // (nblocks)
  std::vector<Eigen::Vector3d> block_half_extents_m;                   // (nblocks)

  int size() const { return static_cast<int>(x.size()); }
  int num_blocks() const { return static_cast<int>(block_radius_m.size()); }
  void Add(double px, double py, double pz, double point_area_m2);
  double TotalArea_m2() const;
  // Bounds of the existing blocks (runs of kMaxBlockSize consecutive points when no block
  // structure has been set) and of the whole cloud.
  void UpdateBounds();
  // Reorders the points into spatially compact blocks (recursive median splits along the longest
  // box axis until a block has at most kMaxBlockSize points), then UpdateBounds().
  void SortIntoBlocks();
};

struct ContactMaterial {
  double foundation_modulus_N_per_m3 = 0.0;  // K = E(1-ν)/((1+ν)(1-2ν) h_layer)
  double damping_s_per_m = 0.0;              // c in f = A K d (1 + c ḋ)
  double friction_coefficient = 0.0;         // μ >= 0 (0: frictionless)
  double friction_velocity_m_per_s = 0.005;  // v_ε > 0, the regularisation's sliding speed
  static ContactMaterial FromLayer(double youngs_modulus_Pa, double poisson_ratio,
                                   double layer_thickness_m, double damping_s_per_m);
};

// Per-cloud scratch, sized once from the cloud (never resized in a step). After a call,
// depth_m and force_N hold each point's P - h (meaningful inside the hull) and f_i for the
// points of blocks with block_evaluated[b] != 0; other blocks were culled and hold stale values.
struct ContactScratch {
  explicit ContactScratch(int npoints);
  explicit ContactScratch(const PointCloud& cloud) : ContactScratch(cloud.size()) {}
  int capacity() const { return static_cast<int>(depth_m.size()); }

  std::vector<double> x_S, y_S, z_S;          // points in S, m (npoints)
  std::vector<double> u, v, h;                // chart coordinates (npoints)
  std::vector<double> edge_distance;          // hull edge distance, chart units (npoints)
  std::vector<double> P, P_u, P_v;            // surface height and gradient over (u, v) (npoints)
  std::vector<double> q, q_v;                 // Horner row values (npoints)
  std::vector<double> depth_m;                // P - h, m (npoints)
  std::vector<double> force_N;                // f_i >= 0, N (npoints)
  std::vector<std::uint8_t> block_evaluated;  // 1 where the block passed the broad phase
  int blocks_evaluated = 0;                   // how many blocks passed the broad phase
};

struct ContactResult {
  Eigen::Vector3d force_on_cloud_B = Eigen::Vector3d::Zero();      // N, on body C, in B
  Eigen::Vector3d moment_on_cloud_Bo_B = Eigen::Vector3d::Zero();  // N m, on C about Bo, in B
  double normal_force_N = 0.0;                                     // sum of f_i
  Eigen::Vector3d mean_contact_point_B = Eigen::Vector3d::Constant(NAN);  // mean of the points
                                                                          // in contact (NaN: none)
  int points_in_contact = 0;     // inside the hull with d > 0
  double max_depth_m = 0.0;      // largest d of the points in contact (0 when none)
  double contact_area_m2 = 0.0;  // sum of A_i of the points in contact
};

// R_BC, p_BoCo_B: pose of the cloud body C in the surface body B. v_BCo_B, w_BC_B: velocity of
// C's origin and angular velocity of C relative to B, expressed in B. The reaction on B is minus
// the force and minus the moment about Bo.
ContactResult EvaluateContact(const PointCloud& cloud, const PolynomialSurface& surface,
                              const ContactMaterial& material, const Eigen::Matrix3d& R_BC,
                              const Eigen::Vector3d& p_BoCo_B, const Eigen::Vector3d& v_BCo_B,
                              const Eigen::Vector3d& w_BC_B, ContactScratch& scratch);

// The broad-phase test: whether any point of a bounded set can lie below the surface. The set
// lies within the sphere (center_S, radius_m) and within the box centred there with unit axes
// (columns of axes_S) and half-extents; all in S. The box gives the lowest height (in the
// cylindrical chart, a lower bound of the radius from the projection on the centre's radial
// direction), the sphere and the box the chart footprint.
bool MayPenetrate(const PolynomialSurface& surface, const Eigen::Vector3d& center_S,
                  double radius_m, const Eigen::Matrix3d& axes_S,
                  const Eigen::Vector3d& half_extents_m);

// atan2(y, x) in [-pi, pi] without libm, branch-free so that loops calling it vectorize.
// Reduction: a = min(|x|, |y|) / max(|x|, |y|) in [0, 1]; above tan(pi/8), atan(a) =
// pi/4 + atan((a - 1)/(a + 1)), so the argument t has |t| <= tan(pi/8); atan(t) = t + t^3 Q(t^2)
// with Q a degree-9 Chebyshev fit (mpmath chebyfit, 40 digits) whose truncation error is below
// 7e-17; the quadrant is restored from the signs. Measured max error against std::atan2: 4.4e-16
// rad over 10^7 random points (test Contact.FastAtan2MatchesLibm checks < 1e-15). atan2(0, 0) = 0.
inline double FastAtan2(double y, double x) {
  constexpr double kTanPi8 = 0.41421356237309504880;
  constexpr double kPi4 = 0.78539816339744830962, kPi2 = 1.57079632679489661923,
                   kPi = 3.14159265358979323846;
  // Every step is a select of constants or an unconditional operation, so that GCC can
  // if-convert it (FP operations inside a condition are not speculated under -ftrapping-math).
  const double ax = std::abs(x), ay = std::abs(y);
  const double mx = ax > ay ? ax : ay, mn = ax > ay ? ay : ax;
  const double a = mn / (mx > 1e-300 ? mx : 1e-300);
  const bool big = a > kTanPi8;
  const double t = (a - (big ? 1.0 : 0.0)) / (1.0 + (big ? a : 0.0));  // exact when !big
  const double z = t * t;
  double q = 0.022750526993361672084;
  q = q * z - 0.0448333462227288608;
  q = q * z + 0.057363321659076425088;
  q = q * z - 0.066496136952916693446;
  q = q * z + 0.07691055158393149258;
  q = q * z - 0.090908525571760493567;
  q = q * z + 0.11111109636534361442;
  q = q * z - 0.14285714266096617917;
  q = q * z + 0.1999999999989840813;
  q = q * z - 0.3333333333333324625;
  double r = (big ? kPi4 : 0.0) + (t + t * z * q);
  const bool steep = ay > ax, left = x < 0.0, below = y < 0.0;
  r = (steep ? kPi2 : 0.0) + (steep ? -1.0 : 1.0) * r;
  r = (left ? kPi : 0.0) + (left ? -1.0 : 1.0) * r;
  return (below ? -1.0 : 1.0) * r;
}

}  // namespace genu
