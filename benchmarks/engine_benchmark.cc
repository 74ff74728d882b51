// The cost of one right-hand-side evaluation (all stages to qacc) and of a whole default deep
// knee bend, on the embedded reference subject and PCR implant.
#include <benchmark/benchmark.h>

#include <string>

#include "engine/forward.h"
#include "engine/simulate.h"
#include "model/config.h"
#include "model/model_builder.h"

namespace {

const genu::Model& DefaultModel() {
  static const genu::Model model = genu::BuildModel(genu::Config::Defaults());
  return model;
}

void BM_RightHandSide(benchmark::State& state) {
  const genu::Model& model = DefaultModel();
  genu::Workspace ws(model);
  genu::Forward(model, ws);  // warm up
  const genu::VectorQ q0 = ws.q;
  for (auto _ : state) {
    ws.q = q0;
    genu::Forward(model, ws);
    benchmark::DoNotOptimize(ws.qacc.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RightHandSide);

void BM_Kinematics(benchmark::State& state) {
  const genu::Model& model = DefaultModel();
  genu::Workspace ws(model);
  for (auto _ : state) {
    genu::ComputeKinematics(model, ws);
    benchmark::DoNotOptimize(ws.body[genu::kFemur].J_o.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Kinematics);

void BM_DeepKneeBend(benchmark::State& state) {
  const genu::Model& model = DefaultModel();
  for (auto _ : state) {
    const genu::SimulationResult r = genu::Simulate(model);
    benchmark::DoNotOptimize(r.outcomes.data());
    state.counters["rhs"] = static_cast<double>(r.stats.rhs_evaluations);
    state.counters["steps"] = static_cast<double>(r.stats.steps);
    state.counters["simulated_s"] = r.Find("time_s")->values.back();
  }
}
BENCHMARK(BM_DeepKneeBend)->Unit(benchmark::kSecond)->Iterations(1);

// Runs the model once per iteration, with its completion, evaluations, steps and simulated
// time as counters.
void SimulateWithCounters(benchmark::State& state, const genu::Model& model) {
  for (auto _ : state) {
    const genu::SimulationResult r = genu::Simulate(model);
    benchmark::DoNotOptimize(r.outcomes.data());
    state.counters["completed"] = r.status == genu::RunStatus::kCompleted;
    state.counters["rhs"] = static_cast<double>(r.stats.rhs_evaluations);
    state.counters["steps"] = static_cast<double>(r.stats.steps);
    state.counters["simulated_s"] = r.Find("time_s")->values.back();
  }
}

// The default bend's first 60 degrees (2.5 s of activity), which runs to completion.
void BM_DeepKneeBendTo60(benchmark::State& state) {
  genu::Config c = genu::Config::Defaults();
  c.Set("activity.end_flexion_deg=60");
  c.Set("activity.duration_s=2.5");
  SimulateWithCounters(state, genu::BuildModel(c));
}
BENCHMARK(BM_DeepKneeBendTo60)->Unit(benchmark::kSecond)->Iterations(3);

// The default deep knee bend to 120 deg with each implant family (docs/implants.md): the
// target is at most 1.5 times the PCR's time, the ratio read from one run of this benchmark.
const char* const kFamilies[] = {
    "pcr", "ps", "pcs", "bcs", "bcr", "medial_pivot", "rotating_hinge", "fixed_hinge"};
void BM_FamilyDeepKneeBend(benchmark::State& state) {
  const std::string family = kFamilies[state.range(0)];
  genu::Config c = genu::Config::Defaults();
  c.Set("implant.type=\"" + family + "\"");
  state.SetLabel(family);
  SimulateWithCounters(state, genu::BuildModel(c));
}
BENCHMARK(BM_FamilyDeepKneeBend)
    ->ArgName("family")
    ->DenseRange(0, 7)
    ->Unit(benchmark::kSecond)
    ->Iterations(3);

}  // namespace
