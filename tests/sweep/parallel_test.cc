#include "infra/parallel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace genu {
namespace {

// A variant-like computation: seeded by its index only.
double Work(std::size_t i) {
  std::mt19937_64 rng(1234 + i);
  double s = 0.0;
  for (int k = 0; k < 1000; ++k) s += std::sin(std::uniform_real_distribution<double>(0, 1)(rng));
  return s;
}

TEST(ParallelMap, SameResultsWhateverTheThreadCount) {
  const auto one = ParallelMap(257, 1, Work);
  const auto two = ParallelMap(257, 2, Work);
  ASSERT_EQ(one.size(), 257u);
  EXPECT_EQ(one, two);  // bit-identical
  EXPECT_EQ(one[17], Work(17));
}

}  // namespace
}  // namespace genu
