#include "sweep/analysis.h"

#include <gtest/gtest.h>

#include <cmath>

#include "infra/designs.h"

namespace genu {
namespace {

// A synthetic sweep file content: outcome y = f(factors) on every row of a design.
SweepContents Synthetic(const DesignPoints& rows, const std::string& design,
                        double (*f)(const std::vector<double>&)) {
  SweepContents s;
  s.header.design = design;
  s.header.factor_names = {"a", "b", "c"};
  s.header.layout.outcome_names = {"y"};
  s.header.factors = rows;
  for (const auto& r : rows) {
    s.status_code.push_back(kVariantCompleted);
    s.outcomes.push_back({f(r)});
  }
  return s;
}

// Ishigami function (Ishigami & Homma 1990) on [-pi, pi]^3 with a = 7, b = 0.1: analytic
// indices S1 = 0.3139, 0.4424, 0; ST = 0.5576, 0.4424, 0.2437 (Saltelli et al. 2010, sec. 5).
double Ishigami(const std::vector<double>& u) {
  const double pi = 3.141592653589793;
  const double x1 = -pi + 2 * pi * u[0], x2 = -pi + 2 * pi * u[1], x3 = -pi + 2 * pi * u[2];
  return std::sin(x1) + 7.0 * std::sin(x2) * std::sin(x2) + 0.1 * std::pow(x3, 4) * std::sin(x1);
}

TEST(SweepAnalysis, SobolIndicesOfTheIshigamiFunctionMatchTheAnalyticValues) {
  const SweepContents s = Synthetic(Saltelli(8192, 3), "saltelli", Ishigami);
  const std::vector<SobolIndex> idx = SobolIndices(s);
  ASSERT_EQ(idx.size(), 3u);
  const double s1[3] = {0.3139, 0.4424, 0.0}, st[3] = {0.5576, 0.4424, 0.2437};
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(idx[j].first_order, s1[j], 0.02) << j;
    EXPECT_NEAR(idx[j].total, st[j], 0.02) << j;
    EXPECT_EQ(idx[j].samples, 8192);
  }
}

double Linear(const std::vector<double>& x) { return 1.0 + 2.0 * x[0] - 3.0 * x[1]; }

TEST(SweepAnalysis, MainEffectsOfALinearFunctionAreItsSlopesTimesTheLevelSpacing) {
  const SweepContents s = Synthetic(FullFactorialLevels({3, 2, 2}), "full_factorial", Linear);
  const std::vector<MainEffect> e = MainEffects(s);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].level, (std::vector<double>{0, 1, 2}));
  EXPECT_NEAR(e[0].mean[2] - e[0].mean[0], 4.0, 1e-12);  // 2 per level
  EXPECT_NEAR(e[1].range(), 3.0, 1e-12);
  EXPECT_NEAR(e[2].range(), 0.0, 1e-12);
  EXPECT_EQ(e[0].count, (std::vector<int>{4, 4, 4}));
}

}  // namespace
}  // namespace genu
