#include "infra/designs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

namespace genu {
namespace {

TEST(Designs, FullFactorialVariesTheLastFactorFastest) {
  const DesignPoints p = FullFactorialLevels({2, 3});
  ASSERT_EQ(p.size(), 6u);
  EXPECT_EQ(p[0], (std::vector<double>{0, 0}));
  EXPECT_EQ(p[1], (std::vector<double>{0, 1}));
  EXPECT_EQ(p[3], (std::vector<double>{1, 0}));
  EXPECT_EQ(p[5], (std::vector<double>{1, 2}));
}

TEST(Designs, LatinHypercubePutsOnePointInEveryStratumOfEveryFactor) {
  const int n = 50, k = 4;
  const DesignPoints p = LatinHypercube(n, k, 7);
  for (int j = 0; j < k; ++j) {
    std::set<int> strata;
    for (const auto& row : p) {
      ASSERT_GE(row[j], 0.0);
      ASSERT_LT(row[j], 1.0);
      strata.insert(static_cast<int>(row[j] * n));
    }
    EXPECT_EQ(strata.size(), static_cast<size_t>(n)) << "factor " << j;
  }
  // Seeded: reproducible, and another seed gives another design.
  EXPECT_EQ(LatinHypercube(n, k, 7), p);
  EXPECT_NE(LatinHypercube(n, k, 8), p);
}

// The polynomial x^s + a_1 x^(s-1) + ... + a_(s-1) x + 1 over GF(2) is primitive when x has
// order 2^s - 1 modulo it.
bool Primitive(int s, unsigned a) {
  const unsigned poly = (1u << s) | (a << 1) | 1u;
  const unsigned order = (1u << s) - 1;
  unsigned x = 1;
  for (unsigned e = 1; e <= order; ++e) {
    x <<= 1;
    if (x & (1u << s)) x ^= poly;
    if (x == 1) return e == order;
  }
  return false;
}

TEST(Designs, SobolDirectionDataArePrimitivePolynomialsWithOddInitialNumbers) {
  for (int d = 0; d < kMaxSobolDimensions - 1; ++d) {
    const SobolPolynomial& p = SobolPolynomials()[d];
    EXPECT_TRUE(Primitive(p.s, p.a)) << "dimension " << d + 2;
    for (int i = 0; i < p.s; ++i) {
      EXPECT_EQ(p.m[i] % 2, 1u) << "dimension " << d + 2;
      EXPECT_LT(p.m[i], 1u << (i + 1)) << "dimension " << d + 2;
    }
  }
}

void ExpectNetProperties(const DesignPoints& p, int m) {
  const int n = 1 << m;
  for (int j = 0; j < kMaxSobolDimensions; ++j) {
    std::set<int> cells;
    for (const auto& row : p) cells.insert(static_cast<int>(row[j] * n));
    EXPECT_EQ(cells.size(), static_cast<size_t>(n)) << "dimension " << j + 1;
  }
  // (0, m, 2)-net: every elementary box of area 2^-m holds exactly one point.
  for (int a = 0; a <= m; ++a) {
    std::set<std::pair<int, int>> boxes;
    for (const auto& row : p) {
      boxes.insert(
          {static_cast<int>(row[0] * (1 << a)), static_cast<int>(row[1] * (1 << (m - a)))});
    }
    EXPECT_EQ(boxes.size(), static_cast<size_t>(n)) << "boxes 2^-" << a << " x 2^-" << m - a;
  }
}

TEST(Designs, SobolPointsStratifyEveryDimensionAndFormANetInTheFirstTwo) {
  const int m = 8, n = 1 << m;
  const DesignPoints p = Sobol(n, kMaxSobolDimensions);
  EXPECT_EQ(p[0], std::vector<double>(kMaxSobolDimensions, 0.0));
  EXPECT_DOUBLE_EQ(p[1][0], 0.5);
  ExpectNetProperties(p, m);
  // A seeded digital shift moves the points and keeps the net properties; it is reproducible.
  const DesignPoints shifted = Sobol(n, kMaxSobolDimensions, 5);
  EXPECT_NE(shifted, p);
  EXPECT_EQ(shifted, Sobol(n, kMaxSobolDimensions, 5));
  ExpectNetProperties(shifted, m);
}

TEST(Designs, SaltelliRowsAreABAndTheMixedMatrices) {
  const int n = 8, k = 3;
  const DesignPoints p = Saltelli(n, k);
  ASSERT_EQ(p.size(), static_cast<size_t>(n * (k + 2)));
  const DesignPoints s = Sobol(n + 1, 2 * k);
  for (int i = 0; i < n; ++i) {
    const auto& a = p[i * (k + 2)];
    const auto& b = p[i * (k + 2) + 1];
    for (int j = 0; j < k; ++j) {
      EXPECT_EQ(a[j], s[i + 1][j]);
      EXPECT_EQ(b[j], s[i + 1][k + j]);
      const auto& ab = p[i * (k + 2) + 2 + j];
      for (int l = 0; l < k; ++l) EXPECT_EQ(ab[l], l == j ? b[l] : a[l]);
    }
  }
}

}  // namespace
}  // namespace genu
