// samples (u, v, h) => a polynomial height field and its placed, bounded contact surface
//
// Model building: the implant builders fit the articular surfaces once (docs/implant_mesh.md,
// MODEL.md §4); the run-time surface is engine/polynomial_surface.h.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "engine/convex_hull.h"
#include "engine/polynomial_surface.h"

namespace genu {

struct PolynomialFit {
  int degree = 0;
  std::vector<double> coefficients;  // graded order, in the raw (u, v) of the samples
  double rms_residual_m = 0.0;       // sqrt(mean (P(u_k, v_k) - h_k)^2)
  double max_residual_m = 0.0;       // max |P(u_k, v_k) - h_k|
};

// Least-squares fit of h ≈ P(u, v) of total degree `degree` to n samples. The monomials are
// built in centred, scaled variables ((u - u_mid) / u_half, same for v) and solved by
// column-pivoting Householder QR, then expanded back to raw monomials of (u, v); residuals are
// measured with the expanded polynomial. Throws std::invalid_argument when there are fewer
// samples than coefficients or the samples do not determine the polynomial (rank deficient).
PolynomialFit FitPolynomialSurface(const std::vector<double>& u, const std::vector<double>& v,
                                   const std::vector<double>& h, int degree);

// The surface of a fit: its chart placed at p_BoSo_B, bounded by `hull`, bounds computed.
PolynomialSurface FittedSurface(PolynomialSurface::Chart chart, const Eigen::Vector3d& p_BoSo_B,
                                const PolynomialFit& fit, const ConvexHull& hull);

}  // namespace genu
