// Designs of experiments over factors: each returns points in the unit cube [0, 1)^k (one row
// per variant) that the sweep maps onto the factors' values or ranges. All are deterministic:
// the same arguments give the same points on every machine.
#pragma once

#include <cstdint>
#include <vector>

namespace genu {

using DesignPoints = std::vector<std::vector<double>>;  // [variant][factor]

// Full factorial over `levels[j]` levels per factor, the last factor varying fastest; point
// coordinates are level indices (0, 1, ..., levels - 1), not unit-cube values.
DesignPoints FullFactorialLevels(const std::vector<int>& levels);

// Latin hypercube (McKay, Beckman & Conover, Technometrics 21:239, 1979): each factor's range
// is cut into n equal strata and every stratum holds exactly one point, placed uniformly at
// random within it; strata are paired across factors by independent random permutations.
DesignPoints LatinHypercube(int n, int k, std::uint64_t seed);

// The first n points of the Sobol sequence in k <= kMaxSobolDimensions dimensions (Bratley &
// Fox, ACM TOMS 14:88, 1988; direction numbers of Joe & Kuo, SIAM J Sci Comput 30:2635, 2008),
// Gray-code order. seed 0 gives the plain sequence (starting at the origin); any other seed
// applies a random digital shift (each dimension's bits XORed with a seeded random word),
// which keeps every net property of the sequence (Lemieux, Monte Carlo and Quasi-Monte Carlo
// Sampling, Springer 2009, ch. 6).
inline constexpr int kMaxSobolDimensions = 21;
DesignPoints Sobol(int n, int k, std::uint64_t seed = 0);

// Saltelli's scheme for first-order and total Sobol indices (Saltelli et al., Comput Phys
// Commun 181:259, 2010): from a 2k-dimensional Sobol sequence (first point skipped), matrices
// A (first k columns) and B (last k); the design is, per base sample i, the k + 2 rows
// A_i, B_i, A_B^(1)_i, ..., A_B^(k)_i where A_B^(j) is A with column j from B. n (k + 2) rows.
DesignPoints Saltelli(int n, int k, std::uint64_t seed = 0);

// Counter-based uniform numbers: SplitMix64 (Steele, Lea & Flood, OOPSLA 2014) and the 53-bit
// mantissa map to [0, 1). Portable, unlike std::uniform_real_distribution.
std::uint64_t SplitMix64(std::uint64_t& state);
double UniformUnit(std::uint64_t& state);

// Direction-number data of one Sobol dimension (Joe & Kuo's table): degree s, the
// polynomial's inner coefficients a, and the initial direction integers m_1..m_s.
struct SobolPolynomial {
  int s;
  unsigned a;
  unsigned m[8];
};
// Dimensions 2..kMaxSobolDimensions (dimension 1 is the van der Corput sequence).
const SobolPolynomial* SobolPolynomials();

}  // namespace genu
