// Accuracy against cost of the two integrators (docs/integrators.md) on the default deep knee
// bend's first 60 degrees: each run reports its wall time, right-hand-side evaluations, and
// its deviation from a tight-tolerance Dormand-Prince reference in the peak tibiofemoral and
// patellofemoral forces and in the lateral low point's AP path.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/simulate.h"
#include "model/config.h"
#include "model/model_builder.h"

namespace {

genu::Config Base() {
  genu::Config c = genu::Config::Defaults();
  c.Set("activity.end_flexion_deg=60");
  c.Set("activity.duration_s=2.5");
  return c;
}

std::string Text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

genu::SimulationResult RunWith(const std::string& integrator, double rtol, double atol) {
  genu::Config c = Base();
  c.Set("solver.integrator=" + integrator);
  c.Set("solver.relative_tolerance=" + Text(rtol));
  c.Set("solver.absolute_tolerance=" + Text(atol));
  c.Set("solver.absolute_tolerance_speed=" + Text(atol * 1e5));
  return genu::Simulate(genu::BuildModel(c));
}

const genu::SimulationResult& Reference() {
  static const genu::SimulationResult r = RunWith("dormand_prince45", 1e-8, 1e-10);
  return r;
}

double Peak(const genu::SimulationResult& r, const char* channel) {
  const auto& v = r.Find(channel)->values;
  return *std::max_element(v.begin(), v.end());
}

double MaxDifference(const genu::SimulationResult& a, const genu::SimulationResult& b,
                     const char* channel) {
  const auto& x = a.Find(channel)->values;
  const auto& y = b.Find(channel)->values;
  double worst = 0.0;
  for (size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    worst = std::max(worst, std::abs(x[i] - y[i]));
  }
  return worst;
}

void BM_Integrator(benchmark::State& state, const std::string& integrator) {
  const double rtol = std::pow(10.0, -static_cast<double>(state.range(0)));
  const double atol = rtol * 1e-2;
  const genu::SimulationResult& ref = Reference();
  for (auto _ : state) {
    const genu::SimulationResult r = RunWith(integrator, rtol, atol);
    state.counters["completed"] = r.status == genu::RunStatus::kCompleted;
    state.counters["rhs"] = static_cast<double>(r.stats.rhs_evaluations);
    state.counters["steps"] = static_cast<double>(r.stats.steps);
    state.counters["tf_peak_err_pct"] =
        100.0 * std::abs(Peak(r, "tf_total_force_N") / Peak(ref, "tf_total_force_N") - 1.0);
    state.counters["pf_peak_err_pct"] =
        100.0 *
        std::abs(Peak(r, "patellofemoral_force_N") / Peak(ref, "patellofemoral_force_N") - 1.0);
    state.counters["lap_err_mm"] = MaxDifference(r, ref, "lateral_ap_mm");
  }
}
BENCHMARK_CAPTURE(BM_Integrator, rosenbrock2, std::string("rosenbrock2"))
    ->DenseRange(3, 5)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Integrator, dormand_prince45, std::string("dormand_prince45"))
    ->DenseRange(3, 5)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace
