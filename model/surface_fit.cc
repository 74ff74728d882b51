#include "model/surface_fit.h"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace genu {

PolynomialFit FitPolynomialSurface(const std::vector<double>& u, const std::vector<double>& v,
                                   const std::vector<double>& h, int degree) {
  const int n = static_cast<int>(u.size());
  const int ncoef = PolynomialSurface::NumCoefficients(degree);
  if (degree < 0 || static_cast<int>(v.size()) != n || static_cast<int>(h.size()) != n) {
    throw std::invalid_argument(
        "FitPolynomialSurface: u, v and h must have equal length and "
        "degree must be >= 0");
  }
  if (n < ncoef) {
    throw std::invalid_argument("FitPolynomialSurface: " + std::to_string(n) +
                                " samples cannot determine the " + std::to_string(ncoef) +
                                " coefficients of a degree-" + std::to_string(degree) +
                                " polynomial");
  }
  // Centre and scale each variable onto [-1, 1] so that the monomial columns are well scaled.
  const auto [u_lo, u_hi] = std::minmax_element(u.begin(), u.end());
  const auto [v_lo, v_hi] = std::minmax_element(v.begin(), v.end());
  const double uc = 0.5 * (*u_lo + *u_hi), vc = 0.5 * (*v_lo + *v_hi);
  const double su = *u_hi > *u_lo ? 0.5 * (*u_hi - *u_lo) : 1.0;
  const double sv = *v_hi > *v_lo ? 0.5 * (*v_hi - *v_lo) : 1.0;

  Eigen::MatrixXd A(n, ncoef);
  Eigen::VectorXd b(n);
  std::vector<double> up(degree + 1), vp(degree + 1);
  for (int k = 0; k < n; ++k) {
    const double us = (u[k] - uc) / su, vs = (v[k] - vc) / sv;
    up[0] = vp[0] = 1.0;
    for (int p = 1; p <= degree; ++p) {
      up[p] = up[p - 1] * us;
      vp[p] = vp[p - 1] * vs;
    }
    for (int i = 0; i <= degree; ++i) {
      for (int j = 0; i + j <= degree; ++j) A(k, PolynomialSurface::Index(i, j)) = up[i] * vp[j];
    }
    b[k] = h[k];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < ncoef) {
    throw std::invalid_argument("FitPolynomialSurface: the samples do not determine a degree-" +
                                std::to_string(degree) + " polynomial (rank " +
                                std::to_string(qr.rank()) + " of " + std::to_string(ncoef) +
                                "); spread them over both u and v");
  }
  const Eigen::VectorXd cs = qr.solve(b);

  // Expand c~_ij ((u - uc)/su)^i ((v - vc)/sv)^j into raw monomials u^a v^b.
  std::vector<std::vector<double>> binom(degree + 1, std::vector<double>(degree + 1, 0.0));
  for (int i = 0; i <= degree; ++i) {
    binom[i][0] = 1.0;
    for (int a = 1; a <= i; ++a)
      binom[i][a] = binom[i - 1][a - 1] + (a <= i - 1 ? binom[i - 1][a] : 0.0);
  }
  PolynomialFit fit;
  fit.degree = degree;
  fit.coefficients.assign(ncoef, 0.0);
  for (int i = 0; i <= degree; ++i) {
    for (int j = 0; i + j <= degree; ++j) {
      const double c = cs[PolynomialSurface::Index(i, j)] / (std::pow(su, i) * std::pow(sv, j));
      for (int a = 0; a <= i; ++a) {
        for (int bb = 0; bb <= j; ++bb) {
          fit.coefficients[PolynomialSurface::Index(a, bb)] +=
              c * binom[i][a] * binom[j][bb] * std::pow(-uc, i - a) * std::pow(-vc, j - bb);
        }
      }
    }
  }

  PolynomialSurface surface;
  surface.degree = degree;
  surface.coefficients = fit.coefficients;
  double sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const double r = surface.Height(u[k], v[k]) - h[k];
    sum2 += r * r;
    fit.max_residual_m = std::max(fit.max_residual_m, std::abs(r));
  }
  fit.rms_residual_m = std::sqrt(sum2 / n);
  return fit;
}

PolynomialSurface FittedSurface(PolynomialSurface::Chart chart, const Eigen::Vector3d& p_BoSo_B,
                                const PolynomialFit& fit, const ConvexHull& hull) {
  PolynomialSurface s;
  s.chart = chart;
  s.p_BoSo_B = p_BoSo_B;
  s.degree = fit.degree;
  s.coefficients = fit.coefficients;
  s.hull = hull;
  s.UpdateBounds();
  return s;
}

}  // namespace genu
