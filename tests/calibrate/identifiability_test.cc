// Identifiability on a short bend (0 -> 6 deg in 0.2 s): targets synthesised by genu from
// known ligament stiffnesses plus seeded noise are recovered within 5 % by Ceres (parallel
// central-difference Jacobians) and by BOBYQA from starts 25 % off; the result file and the
// override TOML hold what the fit found.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "calibrate/calibration.h"
#include "infra/designs.h"
#include "infra/h5.h"
#include "sweep/record.h"
#include "tests/calibrate/fixture.h"

namespace genu {
namespace {

using calib_test::ExpectResultIsTheBestEvaluated;
using calib_test::kMclAnterior;
using calib_test::kMclPosterior;
using calib_test::kTrueAnterior;
using calib_test::kTruePosterior;
using calib_test::SpecText;

// The targets simulated at the true stiffnesses, plus uniform noise of +-0.3 N (seeded).
void Synthesise(CalibSpec& spec) {
  const CalibObjective objective(spec);
  const TargetSeries truth = objective.Simulate({kTrueAnterior, kTruePosterior});
  ASSERT_EQ(truth.status_code, kVariantCompleted) << truth.reason;
  std::uint64_t state = 20261213;
  for (size_t t = 0; t < spec.targets.size(); ++t) {
    for (size_t i = 0; i < spec.targets[t].values.size(); ++i) {
      ASSERT_TRUE(std::isfinite(truth.simulated[t][i]));
      spec.targets[t].values[i] = truth.simulated[t][i] + 0.6 * (UniformUnit(state) - 0.5);
    }
  }
}

// Synthesised targets shared by the two identifiability tests (one simulation).
// The central difference steps 5 % of each stiffness (difference_step = 0.05), not the default
// 1 %: a 1 % step moves the forces by ~0.3 N, and the adaptive integration leaves ~0.1 N of
// noise between nearby candidates (its step choices), which misdirects the fit: a change of
// rounding alone moved the Ceres fit from the truth to 10 % off it. The forces are nearly
// linear in the stiffnesses, so the wider step costs no accuracy.
const CalibSpec& SynthesisedSpec() {
  static CalibSpec spec = [] {
    CalibSpec s = ParseCalibSpec(SpecText("ceres", 27.9 * 1.25, 21.1 * 0.75, 60), "calib.toml", "");
    s.difference_step = 0.05;
    Synthesise(s);
    return s;
  }();
  return spec;
}

void ExpectRecovered(const CalibResult& r) {
  ASSERT_EQ(r.values.size(), 2u);
  EXPECT_NEAR(r.values[0], kTrueAnterior, 0.05 * kTrueAnterior);
  EXPECT_NEAR(r.values[1], kTruePosterior, 0.05 * kTruePosterior);
  EXPECT_EQ(r.status_code, kVariantCompleted);
  ASSERT_EQ(r.targets.size(), 2u);
  for (const TargetFit& t : r.targets) {
    // The noise is uniform in +-0.3 N: its RMS is 0.17 N; a fit at the truth reaches about that.
    // BOBYQA stops ~2 % off the truth on this problem (its trust region shrinks onto the
    // objective's small-scale roughness, docs/calibration.md), which leaves ~0.8 N of the
    // ~35 N forces unexplained.
    EXPECT_LT(t.rms_error, 1.0) << t.name << " at " << r.values[0] << ", " << r.values[1]
                                << " (truth " << kTrueAnterior << ", " << kTruePosterior
                                << "), cost " << r.cost << ", " << r.evaluations << " evaluations";
    EXPECT_LT(t.peak_error, 2.5) << t.name;
    EXPECT_EQ(t.units, "N");
  }
  ASSERT_EQ(r.standard_error.size(), 2u);
  for (double se : r.standard_error) {
    EXPECT_TRUE(std::isfinite(se));
    EXPECT_GT(se, 0.0);
  }
}

TEST(CalibrationFit, CeresRecoversTwoLigamentStiffnesses) {
  CalibSpec spec = SynthesisedSpec();
  const CalibResult r = RunCalibration(spec, 0);
  ExpectRecovered(r);
  // The budget is checked between iterations; one iteration may try a few steps (one
  // evaluation each) and a Jacobian (2p = 4) before the check sees it.
  EXPECT_LE(r.evaluations, 60 + 3 * 5);
  // Jacobian perturbations are in the history, in batches of 2p.
  int perturbed = 0;
  for (const Evaluation& e : r.history) perturbed += e.jacobian ? 1 : 0;
  EXPECT_GT(perturbed, 0);
  EXPECT_EQ(perturbed % 4, 0);
  ExpectResultIsTheBestEvaluated(r);

  // The result file and the override TOML that merges over the base.
  const std::string dir = calib_test::ScratchDir("genu_calibration_fit").string();
  WriteCalibFile(dir + "/CALIB.h5", spec, r);
  {
    h5::Handle file = h5::OpenFile(dir + "/CALIB.h5", h5::Mode::kReadOnly);
    h5::Handle params = h5::OpenGroup(file.id(), "calibration/parameters", false);
    const std::vector<double> value = h5::ReadChannel(params.id(), "value");
    ASSERT_EQ(value.size(), 2u);
    EXPECT_EQ(value[0], r.values[0]);
    h5::Handle history = h5::OpenGroup(file.id(), "calibration/history", false);
    EXPECT_EQ(h5::ReadChannel(history.id(), "cost").size(), r.history.size());
    h5::Handle target = h5::OpenGroup(file.id(), "calibration/targets/mcl_posterior", false);
    EXPECT_EQ(h5::ReadChannel(target.id(), "rms_error")[0], r.targets[1].rms_error);
    EXPECT_EQ(h5::ReadStringAttribute(target.id(), "units"), "N");
  }
  {
    std::ofstream out(dir + "/CALIB.toml");
    out << OverrideToml(spec, r);
  }
  Config layered = Config::Defaults();
  layered.MergeFile(dir + "/CALIB.toml");
  EXPECT_EQ(layered.Number(kMclAnterior), r.values[0]);
  EXPECT_EQ(layered.Number(kMclPosterior), r.values[1]);
  EXPECT_EQ(layered.Number("activity.end_flexion_deg"), 6.0);
}

TEST(CalibrationFit, BobyqaRecoversTwoLigamentStiffnesses) {
  CalibSpec spec = SynthesisedSpec();
  spec.solver = CalibSolver::kBobyqa;
  spec.max_evaluations = 60;
  const CalibResult r = RunCalibration(spec, 0);
  ExpectRecovered(r);
  ExpectResultIsTheBestEvaluated(r);
}

// A maximum a posteriori fit: a tight prior on the posterior bundle's stiffness, 20 % above
// the truth, holds it there against the targets, while the anterior bundle, which the prior
// does not touch, is still recovered. The optimum of 0.5 |r|^2 in the posterior stiffness k
// balances the prior's pull (k - m) / sd^2 against the targets' (their sensitivity times the
// misfit, some hundreds of N^2 per N/mm here); with sd = 0.01 N/mm (a curvature of 1e4 per
// (N/mm)^2) the targets move k by a few hundredths of a N/mm from m.
TEST(CalibrationFit, ATightPriorHoldsItsParameterAndLeavesTheOthers) {
  CalibSpec spec = SynthesisedSpec();
  spec.parameters[1].prior_mean = 1.2 * kTruePosterior;
  spec.parameters[1].prior_sd = 0.01;
  const CalibResult r = RunCalibration(spec, 0);
  ASSERT_EQ(r.status_code, kVariantCompleted) << r.reason;
  EXPECT_NEAR(r.values[1], 1.2 * kTruePosterior, 0.1) << r.values[0];
  EXPECT_NEAR(r.values[0], kTrueAnterior, 0.05 * kTrueAnterior) << r.values[1];
  EXPECT_GT(r.prior_cost, 0.0);
  EXPECT_LT(r.prior_cost, r.cost);
  // Without the prior the same fit recovers the truth (CeresRecoversTwoLigamentStiffnesses):
  // the prior, not the data, moved it.
  EXPECT_GT(std::abs(r.values[1] - kTruePosterior), 0.15 * kTruePosterior);
}

}  // namespace
}  // namespace genu
