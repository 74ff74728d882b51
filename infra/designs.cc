#include "infra/designs.h"

#include <array>
#include <stdexcept>
#include <string>

namespace genu {

std::uint64_t SplitMix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double UniformUnit(std::uint64_t& state) {
  return static_cast<double>(SplitMix64(state) >> 11) * 0x1.0p-53;
}

DesignPoints FullFactorialLevels(const std::vector<int>& levels) {
  std::size_t n = 1;
  for (int l : levels) {
    if (l < 1) throw std::invalid_argument("a factor needs at least one level");
    n *= static_cast<std::size_t>(l);
  }
  DesignPoints out(n, std::vector<double>(levels.size()));
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t rest = i;
    for (std::size_t j = levels.size(); j-- > 0;) {
      out[i][j] = static_cast<double>(rest % levels[j]);
      rest /= levels[j];
    }
  }
  return out;
}

DesignPoints LatinHypercube(int n, int k, std::uint64_t seed) {
  DesignPoints out(n, std::vector<double>(k));
  std::uint64_t state = seed;
  std::vector<int> perm(n);
  for (int j = 0; j < k; ++j) {
    for (int i = 0; i < n; ++i) perm[i] = i;
    for (int i = n - 1; i > 0; --i) {  // Fisher-Yates
      const int r = static_cast<int>(SplitMix64(state) % static_cast<std::uint64_t>(i + 1));
      std::swap(perm[i], perm[r]);
    }
    for (int i = 0; i < n; ++i) out[i][j] = (perm[i] + UniformUnit(state)) / n;
  }
  return out;
}

// Joe & Kuo (2008), file new-joe-kuo-6.21201, dimensions 2..21: s, a, m_1..m_s.
const SobolPolynomial* SobolPolynomials() {
  static const SobolPolynomial table[kMaxSobolDimensions - 1] = {
      {1, 0, {1}},
      {2, 1, {1, 3}},
      {3, 1, {1, 3, 1}},
      {3, 2, {1, 1, 1}},
      {4, 1, {1, 1, 3, 3}},
      {4, 4, {1, 3, 5, 13}},
      {5, 2, {1, 1, 5, 5, 17}},
      {5, 4, {1, 1, 5, 5, 5}},
      {5, 7, {1, 1, 7, 11, 19}},
      {5, 11, {1, 1, 5, 1, 1}},
      {5, 13, {1, 1, 1, 3, 11}},
      {5, 14, {1, 3, 5, 5, 31}},
      {6, 1, {1, 3, 3, 9, 7, 49}},
      {6, 13, {1, 1, 1, 15, 21, 21}},
      {6, 16, {1, 3, 1, 13, 27, 49}},
      {6, 19, {1, 1, 1, 15, 7, 5}},
      {6, 22, {1, 3, 1, 15, 13, 25}},
      {6, 25, {1, 1, 5, 5, 19, 61}},
      {7, 1, {1, 3, 7, 11, 23, 15, 103}},
      {7, 4, {1, 3, 7, 13, 13, 15, 69}},
  };
  return table;
}

DesignPoints Sobol(int n, int k, std::uint64_t seed) {
  if (k < 1 || k > kMaxSobolDimensions) {
    throw std::invalid_argument("Sobol sequence: " + std::to_string(k) + " dimensions (1.." +
                                std::to_string(kMaxSobolDimensions) + ")");
  }
  constexpr int kBits = 32;
  // Direction integers v[j][b] = m_b 2^(32 - b), b = 1..32 (Bratley & Fox's recurrence).
  std::vector<std::array<std::uint32_t, kBits + 1>> v(k);
  for (int b = 1; b <= kBits; ++b) v[0][b] = 1u << (kBits - b);
  for (int j = 1; j < k; ++j) {
    const SobolPolynomial& p = SobolPolynomials()[j - 1];
    for (int b = 1; b <= kBits; ++b) {
      if (b <= p.s) {
        v[j][b] = p.m[b - 1] << (kBits - b);
      } else {
        std::uint32_t x = v[j][b - p.s] ^ (v[j][b - p.s] >> p.s);
        for (int l = 1; l < p.s; ++l) {
          if ((p.a >> (p.s - 1 - l)) & 1u) x ^= v[j][b - l];
        }
        v[j][b] = x;
      }
    }
  }
  DesignPoints out(n, std::vector<double>(k));
  std::vector<std::uint32_t> x(k, 0);
  if (seed != 0) {
    std::uint64_t state = seed;
    for (int j = 0; j < k; ++j) x[j] = static_cast<std::uint32_t>(SplitMix64(state) >> 32);
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < k; ++j) out[i][j] = x[j] * 0x1.0p-32;
    // Gray code: flip the direction of the lowest zero bit of i.
    int c = 1;
    for (unsigned t = static_cast<unsigned>(i); t & 1u; t >>= 1) ++c;
    if (c > kBits) throw std::invalid_argument("Sobol sequence: more than 2^32 points");
    for (int j = 0; j < k; ++j) x[j] ^= v[j][c];
  }
  return out;
}

DesignPoints Saltelli(int n, int k, std::uint64_t seed) {
  const DesignPoints s = Sobol(n + 1, 2 * k, seed);
  DesignPoints out;
  out.reserve(static_cast<std::size_t>(n) * (k + 2));
  for (int i = 1; i <= n; ++i) {
    const std::vector<double> a(s[i].begin(), s[i].begin() + k);
    const std::vector<double> b(s[i].begin() + k, s[i].end());
    out.push_back(a);
    out.push_back(b);
    for (int j = 0; j < k; ++j) {
      std::vector<double> ab = a;
      ab[j] = b[j];
      out.push_back(ab);
    }
  }
  return out;
}

}  // namespace genu
