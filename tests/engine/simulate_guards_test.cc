// The run's guards against a broken integration (engine/simulate.cc, engine/integrator.h's
// StepStatus), each provoked through the configuration of the default bend:
//   - a massless patella (mass fraction 0, so no inertia either): the mass matrix is singular,
//     the accelerations are not finite from the first evaluation, and the integrator refuses
//     to start (non-finite, at t = 0);
//   - a patella of 1e-30 of the body mass under the explicit method: on an 8e-29 kg body the
//     patellar ligament and the contact make modes so stiff that every trial step overflows,
//     down to steps below 1e-10 s (non-finite);
//   - a patella of 1e-20 of the body mass under the default ROS2: what settling leaves on it
//     (0.4 N and 1e-3 N m, within its tolerances) accelerates an 8e-19 kg body at up to
//     1e19 rad/s^2, and the error control asks for steps below 1e-12 s (step too small;
//     without the guard the step recovers and the run completes).
// Each run settles first, so the failure is the integration's. Each ends with its status, a
// reason that names the guard and the time, and the results up to there.
//
// simulate.cc's own check of the state (q or u not finite at a period's start) cannot be
// reached from an input: the integrator accepts no step to a non-finite state, a failed
// integration ends the run, and settling keeps the last finite state. It is a backstop.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "engine/simulate.h"
#include "model/config.h"
#include "model/model_builder.h"

namespace genu {
namespace {

SimulationResult RunWith(const std::vector<std::string>& overrides) {
  Config c = Config::Defaults();
  for (const std::string& s : overrides) c.Set(s);
  return Simulate(BuildModel(c));
}

// The time a reason names ("... at t = 1.2e-10 s"); NaN when it names none.
double ReasonTime(const std::string& reason) {
  const size_t at = reason.rfind("at t = ");
  if (at == std::string::npos) return std::nan("");
  const char* begin = reason.c_str() + at + 7;
  char* end = nullptr;
  const double t = std::strtod(begin, &end);
  return end != begin && std::string(end) == " s" ? t : std::nan("");
}

// What every guarded run keeps: a settled start, the failed status among the outcomes, and the
// samples recorded before the guard tripped (the first one at t = 0).
void ExpectKeptUpToTheGuard(const SimulationResult& r) {
  EXPECT_TRUE(r.settle.converged) << r.settle.message;
  EXPECT_EQ(r.OutcomeValue("status"), 1.0);
  const Channel* time = r.Find("time_s");
  ASSERT_NE(time, nullptr);
  ASSERT_FALSE(time->values.empty());
  EXPECT_EQ(time->values.front(), 0.0);
}

TEST(SimulateGuards, AMasslessPatellaEndsTheRunAsNonFiniteAtTheStart) {
  const SimulationResult r = RunWith({"subject.segments.patella.mass_fraction=0"});
  EXPECT_STREQ(RunStatusName(r.status), "non_finite") << r.reason;
  EXPECT_NE(r.reason.find("non-finite"), std::string::npos) << r.reason;
  // Refused before the first step: at t = 0 itself, not at a trial step after it.
  EXPECT_EQ(ReasonTime(r.reason), 0.0) << r.reason;
  EXPECT_EQ(r.stats.steps, 0);
  ExpectKeptUpToTheGuard(r);
}

TEST(SimulateGuards, AnExplicitStepThatBlowsUpEndsTheRunAsNonFinite) {
  const SimulationResult r = RunWith(
      {"subject.segments.patella.mass_fraction=1e-30", "solver.integrator=\"dormand_prince45\""});
  EXPECT_STREQ(RunStatusName(r.status), "non_finite") << r.reason;
  EXPECT_NE(r.reason.find("non-finite"), std::string::npos) << r.reason;
  // Within the first step, which shrank to below 1e-10 s.
  const double t = ReasonTime(r.reason);
  EXPECT_GT(t, 0.0) << r.reason;
  EXPECT_LT(t, 1e-9) << r.reason;
  EXPECT_GT(r.stats.rejected, 0);
  ExpectKeptUpToTheGuard(r);
}

TEST(SimulateGuards, AStepSizeThatCollapsesEndsTheRunAsStepTooSmall) {
  const SimulationResult r = RunWith({"subject.segments.patella.mass_fraction=1e-20"});
  EXPECT_STREQ(RunStatusName(r.status), "step_too_small") << r.reason;
  EXPECT_NE(r.reason.find("step size collapsed"), std::string::npos) << r.reason;
  const double t = ReasonTime(r.reason);
  EXPECT_GE(t, 0.0) << r.reason;
  EXPECT_LT(t, 1e-9) << r.reason;
  EXPECT_GT(r.stats.rejected, 0);
  ExpectKeptUpToTheGuard(r);
}

}  // namespace
}  // namespace genu
