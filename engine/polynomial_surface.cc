#include "engine/polynomial_surface.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace genu {

double PolynomialSurface::Height(double u, double v) const {
  double P = 0.0;
  for (int i = degree; i >= 0; --i) {
    double q = 0.0;
    for (int j = degree - i; j >= 0; --j) q = q * v + coefficients[Index(i, j)];
    P = P * u + q;
  }
  return P;
}

void PolynomialSurface::Gradient(double u, double v, double* dPdu, double* dPdv) const {
  double P = 0.0, Pu = 0.0, Pv = 0.0;
  for (int i = degree; i >= 0; --i) {
    double q = 0.0, dq = 0.0;
    for (int j = degree - i; j >= 0; --j) {
      dq = dq * v + q;
      q = q * v + coefficients[Index(i, j)];
    }
    Pu = Pu * u + P;
    P = P * u + q;
    Pv = Pv * u + dq;
  }
  *dPdu = Pu;
  *dPdv = Pv;
}

void PolynomialSurface::SecondDerivatives(double u, double v, double* d2Pdu2, double* d2Pdudv,
                                          double* d2Pdv2) const {
  std::vector<double> up(degree + 1, 1.0), vp(degree + 1, 1.0);
  for (int k = 1; k <= degree; ++k) {
    up[k] = up[k - 1] * u;
    vp[k] = vp[k - 1] * v;
  }
  double uu = 0.0, uv = 0.0, vv = 0.0;
  for (int i = 0; i <= degree; ++i) {
    for (int j = 0; i + j <= degree; ++j) {
      const double c = coefficients[Index(i, j)];
      if (i >= 2) uu += c * i * (i - 1) * up[i - 2] * vp[j];
      if (i >= 1 && j >= 1) uv += c * i * j * up[i - 1] * vp[j - 1];
      if (j >= 2) vv += c * j * (j - 1) * up[i] * vp[j - 2];
    }
  }
  *d2Pdu2 = uu;
  *d2Pdudv = uv;
  *d2Pdv2 = vv;
}

Eigen::Vector3d PolynomialSurface::Normal_S(double u, double v) const {
  double Pu, Pv;
  Gradient(u, v, &Pu, &Pv);
  if (chart == Chart::kCartesian) return Eigen::Vector3d(-Pu, 1.0, -Pv).normalized();
  const double P = Height(u, v);
  const Eigen::Vector3d e_r(std::cos(u), std::sin(u), 0.0), e_u(-std::sin(u), std::cos(u), 0.0);
  return (P * e_r - Pu * e_u - P * Pv * Eigen::Vector3d::UnitZ()).normalized();
}

Eigen::Vector3d PolynomialSurface::Point_S(double u, double v) const {
  const double P = Height(u, v);
  if (chart == Chart::kCartesian) return {u, P, v};
  return {P * std::cos(u), P * std::sin(u), v};
}

Eigen::Vector3d PolynomialSurface::Chart_S(const Eigen::Vector3d& p) const {
  if (chart == Chart::kCartesian) return {p.x(), p.z(), p.y()};
  return {std::atan2(p.y(), p.x()), p.z(), std::hypot(p.x(), p.y())};
}

void PolynomialSurface::UpdateBounds() {
  if (degree < 0 || static_cast<int>(coefficients.size()) != NumCoefficients(degree)) {
    throw std::invalid_argument("PolynomialSurface: degree " + std::to_string(degree) + " needs " +
                                std::to_string(NumCoefficients(degree)) + " coefficients, got " +
                                std::to_string(coefficients.size()));
  }
  hull.UpdateEdges();
  if (chart == Chart::kCylindrical && (hull.u_min <= -M_PI || hull.u_max > M_PI)) {
    throw std::invalid_argument(
        "PolynomialSurface: a cylindrical hull must lie within "
        "u in (-pi, pi]");
  }
  SurfaceBounds b;
  b.u_min = hull.u_min;
  b.u_max = hull.u_max;
  b.v_min = hull.v_min;
  b.v_max = hull.v_max;
  constexpr int kGrid = 65;
  const double du = (b.u_max - b.u_min) / (kGrid - 1), dv = (b.v_max - b.v_min) / (kGrid - 1);
  double h_min = INFINITY, h_max = -INFINITY, Pu_max = 0.0, Pv_max = 0.0;
  for (int a = 0; a < kGrid; ++a) {
    for (int c = 0; c < kGrid; ++c) {
      const double u = b.u_min + a * du, v = b.v_min + c * dv;
      const double P = Height(u, v);
      double Pu, Pv;
      Gradient(u, v, &Pu, &Pv);
      h_min = std::min(h_min, P);
      h_max = std::max(h_max, P);
      Pu_max = std::max(Pu_max, std::abs(Pu));
      Pv_max = std::max(Pv_max, std::abs(Pv));
    }
  }
  const double margin = 0.5 * (Pu_max * du + Pv_max * dv);
  b.h_min = h_min - margin;
  b.h_max = h_max + margin;
  // Second derivatives and heights per cell. A point of a cell lies within half a sample
  // spacing (h_u, h_v) of a sample, so the cell's height bound is the samples' largest
  // P + |P_u| h_u + |P_v| h_v plus the second-order remainder over (h_u, h_v).
  constexpr int kCells = SurfaceBounds::kCells, kSamples = 5;
  const double cu = (b.u_max - b.u_min) / kCells, cv = (b.v_max - b.v_min) / kCells;
  const double hu = 0.5 * cu / (kSamples - 1), hv = 0.5 * cv / (kSamples - 1);
  b.cell_P_uu.assign(kCells * kCells, 0.0);
  b.cell_P_uv.assign(kCells * kCells, 0.0);
  b.cell_P_vv.assign(kCells * kCells, 0.0);
  b.cell_h_max.assign(kCells * kCells, 0.0);
  for (int i = 0; i < kCells; ++i) {
    for (int j = 0; j < kCells; ++j) {
      double uu = 0.0, uv = 0.0, vv = 0.0, top = -INFINITY;
      for (int a = 0; a < kSamples; ++a) {
        for (int c = 0; c < kSamples; ++c) {
          const double u = b.u_min + (i + a / (kSamples - 1.0)) * cu;
          const double v = b.v_min + (j + c / (kSamples - 1.0)) * cv;
          double Pu, Pv, Puu, Puv, Pvv;
          Gradient(u, v, &Pu, &Pv);
          SecondDerivatives(u, v, &Puu, &Puv, &Pvv);
          top = std::max(top, Height(u, v) + std::abs(Pu) * hu + std::abs(Pv) * hv);
          uu = std::max(uu, std::abs(Puu));
          uv = std::max(uv, std::abs(Puv));
          vv = std::max(vv, std::abs(Pvv));
        }
      }
      const int k = i * kCells + j;
      b.cell_P_uu[k] = 1.25 * uu;
      b.cell_P_uv[k] = 1.25 * uv;
      b.cell_P_vv[k] = 1.25 * vv;
      b.cell_h_max[k] = top + 0.5 * (b.cell_P_uu[k] * hu * hu + 2.0 * b.cell_P_uv[k] * hu * hv +
                                     b.cell_P_vv[k] * hv * hv);
      b.P_uu_max = std::max(b.P_uu_max, b.cell_P_uu[k]);
      b.P_uv_max = std::max(b.P_uv_max, b.cell_P_uv[k]);
      b.P_vv_max = std::max(b.P_vv_max, b.cell_P_vv[k]);
    }
  }
  b.valid = true;
  bounds = b;
}

namespace {

// The bound-grid cells [i0, i1] x [j0, j1] that the box [u0 ± du] x [v0 ± dv] overlaps.
void CellRange(const SurfaceBounds& b, double u0, double v0, double du, double dv, int* i0, int* i1,
               int* j0, int* j1) {
  constexpr int kCells = SurfaceBounds::kCells;
  const double su = kCells / (b.u_max - b.u_min), sv = kCells / (b.v_max - b.v_min);
  auto cell = [](double t) { return std::clamp(static_cast<int>(std::floor(t)), 0, kCells - 1); };
  *i0 = cell((u0 - du - b.u_min) * su);
  *i1 = cell((u0 + du - b.u_min) * su);
  *j0 = cell((v0 - dv - b.v_min) * sv);
  *j1 = cell((v0 + dv - b.v_min) * sv);
}

}  // namespace

double PolynomialSurface::CellHeightBound(double u0, double v0, double du, double dv) const {
  const SurfaceBounds& b = bounds;
  constexpr int kCells = SurfaceBounds::kCells;
  int i0, i1, j0, j1;
  CellRange(b, u0, v0, du, dv, &i0, &i1, &j0, &j1);
  double top = -INFINITY;
  for (int i = i0; i <= i1; ++i) {
    for (int j = j0; j <= j1; ++j) top = std::max(top, b.cell_h_max[i * kCells + j]);
  }
  return top;
}

double PolynomialSurface::RemainderBound(double u0, double v0, double du, double dv) const {
  const SurfaceBounds& b = bounds;
  constexpr int kCells = SurfaceBounds::kCells;
  int i0, i1, j0, j1;
  CellRange(b, u0, v0, du, dv, &i0, &i1, &j0, &j1);
  double uu = 0.0, uv = 0.0, vv = 0.0;
  for (int i = i0; i <= i1; ++i) {
    for (int j = j0; j <= j1; ++j) {
      uu = std::max(uu, b.cell_P_uu[i * kCells + j]);
      uv = std::max(uv, b.cell_P_uv[i * kCells + j]);
      vv = std::max(vv, b.cell_P_vv[i * kCells + j]);
    }
  }
  return 0.5 * (uu * du * du + 2.0 * uv * du * dv + vv * dv * dv);
}

double PolynomialSurface::HeightUpperBound(double u0, double v0, double du, double dv) const {
  double Pu, Pv;
  Gradient(u0, v0, &Pu, &Pv);
  return Height(u0, v0) + std::abs(Pu) * du + std::abs(Pv) * dv + RemainderBound(u0, v0, du, dv);
}

}  // namespace genu
