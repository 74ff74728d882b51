// Second-order Taylor numbers for exact kinematic derivatives.
//
// A Jet holds f(s) = v + d1 s + d2 s^2 / 2 along one direction s. Evaluating the kinematics
// with q = q0 + u s and t = t0 + s gives, for every body, its pose (v), its velocity (d1) and
// its acceleration at zero generalised acceleration (d2, the "bias" acceleration containing
// the Coriolis, centripetal and prescribed-motion terms). Seeding q = q0 + e_i s instead gives
// column i of the Jacobian (d1). This is how the prescribed tibia, foot and pelvis motions,
// which depend on flexion and time, enter Kane's equations exactly (MODEL.md §3).
#pragma once

#include <cmath>

namespace genu {

struct Jet {
  double v = 0.0, d1 = 0.0, d2 = 0.0;
  constexpr Jet() = default;
  constexpr Jet(double value) : v(value) {}  // NOLINT: constants promote implicitly
  constexpr Jet(double value, double first, double second) : v(value), d1(first), d2(second) {}
};

constexpr Jet operator+(Jet a, Jet b) { return {a.v + b.v, a.d1 + b.d1, a.d2 + b.d2}; }
constexpr Jet operator-(Jet a, Jet b) { return {a.v - b.v, a.d1 - b.d1, a.d2 - b.d2}; }
constexpr Jet operator-(Jet a) { return {-a.v, -a.d1, -a.d2}; }
constexpr Jet operator*(Jet a, Jet b) {
  return {a.v * b.v, a.d1 * b.v + a.v * b.d1, a.d2 * b.v + 2.0 * a.d1 * b.d1 + a.v * b.d2};
}
constexpr Jet operator*(double a, Jet b) { return {a * b.v, a * b.d1, a * b.d2}; }
constexpr Jet operator*(Jet a, double b) { return b * a; }
constexpr Jet operator/(Jet a, double b) { return {a.v / b, a.d1 / b, a.d2 / b}; }
inline Jet& operator+=(Jet& a, Jet b) { return a = a + b; }
inline Jet& operator-=(Jet& a, Jet b) { return a = a - b; }
inline Jet& operator*=(Jet& a, Jet b) { return a = a * b; }

// f(g(s)): value f(g), first f' g1, second f'' g1^2 + f' g2.
inline Jet Chain(Jet g, double f, double df, double ddf) {
  return {f, df * g.d1, ddf * g.d1 * g.d1 + df * g.d2};
}
inline Jet sin(Jet a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return Chain(a, s, c, -s);
}
inline Jet cos(Jet a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return Chain(a, c, -s, -c);
}
// For a > 0.
inline Jet sqrt(Jet a) {
  const double r = std::sqrt(a.v);
  return Chain(a, r, 0.5 / r, -0.25 / (r * a.v));
}

inline double Value(double x) { return x; }
inline double Value(Jet x) { return x.v; }

}  // namespace genu

namespace genu {

// First derivatives along N directions at once: f = v + sum_k d[k] e_k. One pass of the
// kinematics on Dual<kNq> numbers seeded with q = q0 + e_i gives the whole Jacobian.
template <int N>
struct Dual {
  double v = 0.0;
  double d[N] = {};
  constexpr Dual() = default;
  constexpr Dual(double value) : v(value) {}  // NOLINT: constants promote implicitly
};

template <int N>
inline Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v + b.v);
  for (int k = 0; k < N; ++k) r.d[k] = a.d[k] + b.d[k];
  return r;
}
template <int N>
inline Dual<N> operator-(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v - b.v);
  for (int k = 0; k < N; ++k) r.d[k] = a.d[k] - b.d[k];
  return r;
}
template <int N>
inline Dual<N> operator+(const Dual<N>& a, double b) {
  Dual<N> r = a;
  r.v += b;
  return r;
}
template <int N>
inline Dual<N> operator+(double a, const Dual<N>& b) {
  return b + a;
}
template <int N>
inline Dual<N> operator-(const Dual<N>& a, double b) {
  return a + (-b);
}
template <int N>
inline Dual<N> operator-(double a, const Dual<N>& b) {
  return -b + a;
}
template <int N>
inline Dual<N> operator-(const Dual<N>& a) {
  Dual<N> r(-a.v);
  for (int k = 0; k < N; ++k) r.d[k] = -a.d[k];
  return r;
}
template <int N>
inline Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v * b.v);
  for (int k = 0; k < N; ++k) r.d[k] = a.d[k] * b.v + a.v * b.d[k];
  return r;
}
template <int N>
inline Dual<N> operator*(double a, const Dual<N>& b) {
  Dual<N> r(a * b.v);
  for (int k = 0; k < N; ++k) r.d[k] = a * b.d[k];
  return r;
}
template <int N>
inline Dual<N> operator*(const Dual<N>& a, double b) {
  return b * a;
}
template <int N>
inline Dual<N> operator/(const Dual<N>& a, double b) {
  return (1.0 / b) * a;
}
template <int N>
inline Dual<N> sin(const Dual<N>& a) {
  const double c = std::cos(a.v);
  Dual<N> r(std::sin(a.v));
  for (int k = 0; k < N; ++k) r.d[k] = c * a.d[k];
  return r;
}
template <int N>
inline Dual<N> cos(const Dual<N>& a) {
  const double s = std::sin(a.v);
  Dual<N> r(std::cos(a.v));
  for (int k = 0; k < N; ++k) r.d[k] = -s * a.d[k];
  return r;
}
// For a > 0.
template <int N>
inline Dual<N> sqrt(const Dual<N>& a) {
  const double v = std::sqrt(a.v);
  Dual<N> r(v);
  for (int k = 0; k < N; ++k) r.d[k] = (0.5 / v) * a.d[k];
  return r;
}
template <int N>
inline double Value(const Dual<N>& x) {
  return x.v;
}

}  // namespace genu
