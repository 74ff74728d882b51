// Contact kernel throughput: cloud points per second of EvaluateContact for the condyle on
// the plateau (Cartesian chart) and the patellar dome on the trochlea (cylindrical chart),
// over cloud spacings x {apart: culled by the whole-cloud test; in contact: per-block culling;
// in contact with the broad phase off: every point through the four passes}.
#include <benchmark/benchmark.h>

#include "model/implant_parametric.h"

namespace {

using genu::ContactMaterial;
using genu::ContactResult;
using genu::ContactScratch;
using genu::ImplantGeometry;
using genu::ParametricImplantParams;

enum Mode { kApart = 0, kInContact = 1, kNoBroadPhase = 2 };

void Run(benchmark::State& state, bool patellofemoral) {
  const double spacing_mm = state.range(0) / 100.0;
  const Mode mode = static_cast<Mode>(state.range(1));
  ParametricImplantParams params;
  params.femur.point_spacing_mm = spacing_mm;
  params.patella.point_spacing_mm = spacing_mm;
  const ImplantGeometry g = genu::BuildParametricImplant(params);
  const genu::ImplantReferencePoses poses = genu::ReferencePosesOf(g);
  const genu::PointCloud& cloud = patellofemoral
                                      ? g.Of(genu::ContactRole::kPatellofemoral).cloud
                                      : g.Of(genu::ContactRole::kTibiofemoralLateral).cloud;
  genu::PolynomialSurface surface = patellofemoral
                                        ? g.Of(genu::ContactRole::kPatellofemoral).surface
                                        : g.Of(genu::ContactRole::kTibiofemoralLateral).surface;
  if (mode == kNoBroadPhase) surface.bounds.valid = false;
  const ContactMaterial material = ContactMaterial::FromLayer(463e6, 0.46, 0.01, 0.3);
  // About 1 kN: 0.12 mm into the plateau, 0.18 mm into the trochlea; apart: 5 mm away.
  const Eigen::Vector3d press =
      patellofemoral ? Eigen::Vector3d(-0.18e-3, 0, 0) : Eigen::Vector3d(0, -0.12e-3, 0);
  const Eigen::Vector3d apart = press.normalized() * -5e-3;
  const Eigen::Vector3d p0 = patellofemoral ? poses.p_FoPo_F : poses.p_IoFo_I;
  const Eigen::Vector3d p = p0 + (mode == kApart ? apart : press);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d v(0.01, -0.02, 0.0), w(0.0, 0.0, 0.5);
  ContactScratch scratch(cloud);
  ContactResult r;
  for (auto _ : state) {
    r = genu::EvaluateContact(cloud, surface, material, R, p, v, w, scratch);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * cloud.size());
  state.counters["points"] = cloud.size();
  state.counters["blocks_evaluated"] = scratch.blocks_evaluated;
  state.counters["blocks"] = cloud.num_blocks();
  state.counters["force_N"] = r.normal_force_N;
}

void BM_CondyleOnPlateau(benchmark::State& state) { Run(state, false); }
void BM_DomeOnTrochlea(benchmark::State& state) { Run(state, true); }

// Arguments: spacing in 1/100 mm, mode.
BENCHMARK(BM_CondyleOnPlateau)
    ->ArgsProduct({{100, 75, 50, 35}, {kApart, kInContact, kNoBroadPhase}})
    ->ArgNames({"spacing_cmm", "mode"});
BENCHMARK(BM_DomeOnTrochlea)
    ->ArgsProduct({{60, 40, 30}, {kApart, kInContact, kNoBroadPhase}})
    ->ArgNames({"spacing_cmm", "mode"});

}  // namespace
