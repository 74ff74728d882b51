// Every parametric implant family (docs/implants.md, data/implants/<family>.toml) in the
// default deep knee bend to 120 deg, from a settled start with the reference subject, and the
// signatures that make each family what it is: its ligaments, its cam-posts, its lip, its
// ball-and-socket.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "engine/simulate.h"
#include "model/config.h"
#include "model/implant_parametric.h"
#include "model/model_builder.h"

namespace genu {
namespace {

Config FamilyConfig(const std::string& family) {
  Config c = Config::Defaults();
  c.Set("implant.type=\"" + family + "\"");
  return c;
}

struct FamilyRun {
  Model model;
  SimulationResult result;
};

const FamilyRun& Family(const std::string& family) {
  static std::map<std::string, FamilyRun> cache;
  auto it = cache.find(family);
  if (it == cache.end()) {
    FamilyRun r;
    r.model = BuildModel(FamilyConfig(family));
    r.result = Simulate(r.model);
    it = cache.emplace(family, std::move(r)).first;
  }
  return it->second;
}

const std::vector<double>& Series(const FamilyRun& r, const std::string& name) {
  const Channel* c = r.result.Find(name);
  if (!c) throw std::logic_error("no channel " + name);
  return c->values;
}

// The channel's value at the sample nearest a flexion.
double At(const FamilyRun& r, const std::string& name, double flexion_deg) {
  const std::vector<double>& f = Series(r, "flexion_deg");
  size_t best = 0;
  for (size_t i = 1; i < f.size(); ++i) {
    if (std::abs(f[i] - flexion_deg) < std::abs(f[best] - flexion_deg)) best = i;
  }
  return Series(r, name)[best];
}

bool HasBundleOf(const Model& m, LigamentStructure s) {
  return std::any_of(m.ligaments.begin(), m.ligaments.end(),
                     [s](const LigamentBundle& b) { return b.structure == s; });
}

class EveryFamily : public testing::TestWithParam<std::string> {};

TEST_P(EveryFamily, RunsTheDeepKneeBendTo120DegFromASettledStart) {
  const FamilyRun& r = Family(GetParam());
  EXPECT_EQ(r.result.status, RunStatus::kCompleted) << r.result.reason;
  EXPECT_EQ(r.result.OutcomeValue("settle_converged"), 1.0);
  EXPECT_GT(r.result.OutcomeValue("max_flexion_deg"), 119.0);
  // The loads stay near MODEL.md §11's plausibility range for a deep bend (3-5.5 BW of
  // quadriceps; the tibiofemoral force between 2.5 and 5 BW) for every family, with room for
  // the default posture's excess (docs/deep_knee_bend.md) and for the rotating hinge, whose
  // axle at the condyles' centre allows no rollback (the reproduced model's was 28 % above its
  // PCR's, 5.3 against 4.15 BW; genu's is 9 % above, docs/implants.md).
  EXPECT_GT(r.result.OutcomeValue("peak_quadriceps_force_BW"), 3.0);
  EXPECT_LT(r.result.OutcomeValue("peak_quadriceps_force_BW"), 7.5);
  EXPECT_GT(r.result.OutcomeValue("peak_tibiofemoral_force_BW"), 2.5);
  EXPECT_LT(r.result.OutcomeValue("peak_tibiofemoral_force_BW"), 5.0);
}

INSTANTIATE_TEST_SUITE_P(Implants, EveryFamily,
                         testing::Values("pcr", "ps", "pcs", "bcs", "bcr", "medial_pivot",
                                         "rotating_hinge", "fixed_hinge"));

// The soft-tissue set follows the family's data (MODEL.md §6's table).
TEST(ImplantFamilies, EachKeepsTheCruciatesItsTableKeeps) {
  const std::map<std::string, std::pair<bool, bool>> acl_pcl = {
      {"pcr", {false, true}},  {"ps", {false, false}}, {"pcs", {false, false}},
      {"bcs", {false, false}}, {"bcr", {true, true}},  {"medial_pivot", {false, false}}};
  for (const auto& [family, kept] : acl_pcl) {
    const Model m = BuildModel(FamilyConfig(family));
    EXPECT_EQ(HasBundleOf(m, LigamentStructure::kAcl), kept.first) << family;
    EXPECT_EQ(HasBundleOf(m, LigamentStructure::kPcl), kept.second) << family;
    EXPECT_TRUE(HasBundleOf(m, LigamentStructure::kMcl)) << family;
    EXPECT_TRUE(HasBundleOf(m, LigamentStructure::kLcl)) << family;
  }
  // The hinges resect every cruciate and collateral.
  for (const char* family : {"rotating_hinge", "fixed_hinge"}) {
    const Model m = BuildModel(FamilyConfig(family));
    for (LigamentStructure s : {LigamentStructure::kAcl, LigamentStructure::kPcl,
                                LigamentStructure::kMcl, LigamentStructure::kLcl}) {
      EXPECT_FALSE(HasBundleOf(m, s)) << family;
    }
  }
  // MODEL.md §6's default slopes.
  EXPECT_EQ(FamilyConfig("pcr").Number("implant.placement.tibial_slope_deg"), 6.0);
  EXPECT_EQ(FamilyConfig("ps").Number("implant.placement.tibial_slope_deg"), 0.0);
  EXPECT_EQ(FamilyConfig("bcs").Number("implant.placement.tibial_slope_deg"), 2.0);
}

// The PS's cam engages the post in mid flexion and carries load to deep flexion; the PCR has
// no such pair.
TEST(ImplantFamilies, ThePosteriorStabilisedCamEngagesInMidFlexion) {
  const FamilyRun& ps = Family("ps");
  const double engaged = ps.result.OutcomeValue("cam_post_engagement_flexion_deg");
  EXPECT_GT(engaged, 40.0);
  EXPECT_LT(engaged, 90.0);
  EXPECT_GT(ps.result.OutcomeValue("peak_cam_post_force_BW"), 0.5);
  EXPECT_LT(At(ps, "cam_post_force_N", 20.0), 1.0);  // free in early flexion
  EXPECT_EQ(Family("pcr").result.Find("cam_post_force_N"), nullptr);
  EXPECT_TRUE(std::isnan(Family("pcr").result.OutcomeValue("cam_post_engagement_flexion_deg")));
}

// The ACL-substituting anterior cam holds the femur near extension and lets go as it flexes.
TEST(ImplantFamilies, TheAnteriorCamOfTheBicruciateStabilisedKneeActsNearExtension) {
  const FamilyRun& bcs = Family("bcs");
  EXPECT_GT(At(bcs, "anterior_cam_post_force_N", 0.0), 10.0);
  EXPECT_LT(At(bcs, "anterior_cam_post_force_N", 40.0), 1.0);
  EXPECT_GT(bcs.result.OutcomeValue("cam_post_engagement_flexion_deg"), 40.0);
}

// The medial pivot's socket holds its medial condyle: the medial low point moves less than in
// the PCR, and less than the lateral one.
TEST(ImplantFamilies, TheMedialPivotHoldsItsMedialCondyle) {
  const FamilyRun& mp = Family("medial_pivot");
  const double medial = std::abs(mp.result.OutcomeValue("medial_ap_excursion_mm"));
  EXPECT_LT(medial, 1.0);
  EXPECT_LT(medial, std::abs(mp.result.OutcomeValue("lateral_ap_excursion_mm")));
}

// The hinges turn: the rotating hinge's insert on the tray (its axle's ring carries the femur's
// axial rotation), the fixed-bearing hinge's pin body inside the tray (its slot's walls carry
// it); each the only one of the two with its coordinate active, and the pin body turning with
// the femur. The slot's free SI travel is ImplantParametric.TheHingeHolds....
TEST(ImplantFamilies, TheHingesTurnOnTheirOwnCoordinates) {
  const FamilyRun& rh = Family("rotating_hinge");
  const FamilyRun& fh = Family("fixed_hinge");
  EXPECT_TRUE(rh.model.active[kBearingRotation]);
  EXPECT_FALSE(rh.model.active[kPinRotation]);
  EXPECT_FALSE(fh.model.active[kBearingRotation]);
  EXPECT_TRUE(fh.model.active[kPinRotation]);
  int on_pin = 0;
  for (const ContactPair& p : fh.model.contacts) on_pin += p.surface_body == kPin;
  EXPECT_EQ(on_pin, 4);  // the slot's two walls and the pin body's two sides
  auto range = [](const std::vector<double>& v) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return *hi - *lo;
  };
  EXPECT_GT(range(Series(rh, "bearing_rotation_deg")), 0.5);
  EXPECT_EQ(range(Series(rh, "pin_rotation_deg")), 0.0);
  EXPECT_GT(range(Series(fh, "pin_rotation_deg")), 0.5);
  EXPECT_EQ(range(Series(fh, "bearing_rotation_deg")), 0.0);
  // The pin body follows the femur's axial rotation within its slot's clearance.
  const std::vector<double>& pin = Series(fh, "pin_rotation_deg");
  const std::vector<double>& femur = Series(fh, "internal_rotation_deg");
  for (size_t i = 0; i < pin.size(); ++i) EXPECT_NEAR(pin[i], femur[i], 1.0) << i;
  EXPECT_GT(Family("rotating_hinge").result.OutcomeValue("peak_quadriceps_force_BW"),
            Family("pcr").result.OutcomeValue("peak_quadriceps_force_BW"));
}

// The raised anterior lip: the fitted plateau rises by the lip's height at the outline's
// anterior edge (the smoothstep reaches H there), within the fit's tolerance, and not at all
// behind its start.
TEST(ImplantFamilies, TheAnteriorLipRaisesThePlateauByItsHeight) {
  ParametricImplantParams flat;
  flat.insert.fit_degree = 8;
  flat.insert.lateral.sagittal_radius_mm = 45.0;
  ParametricImplantParams lipped = flat;
  lipped.insert.lateral.anterior_lip_mm = 4.0;
  lipped.insert.lateral.lip_start_mm = 8.0;
  const ImplantGeometry a = BuildParametricImplant(flat), b = BuildParametricImplant(lipped);
  const PolynomialSurface& pa = a.Of(ContactRole::kTibiofemoralLateral).surface;
  const PolynomialSurface& pb = b.Of(ContactRole::kTibiofemoralLateral).surface;
  const ParametricPlateauParams& pl = flat.insert.lateral;
  const double front = (pl.center_ap_mm - pl.dwell_ap_mm + 0.5 * pl.ap_length_mm) * 1e-3;
  // Each fitted surface is within its largest residual of its exact shape.
  const double tolerance = a.Of(ContactRole::kTibiofemoralLateral).fit.max_residual_m +
                           b.Of(ContactRole::kTibiofemoralLateral).fit.max_residual_m;
  EXPECT_LT(tolerance, 0.5e-3);
  EXPECT_NEAR(pb.Height(front - 1e-4, 0.0) - pa.Height(front - 1e-4, 0.0), 4e-3, tolerance);
  EXPECT_NEAR(pb.Height(-5e-3, 0.0) - pa.Height(-5e-3, 0.0), 0.0, tolerance);
  // Halfway up the ramp the smoothstep gives H / 2.
  const double mid = 0.5 * (8e-3 + front);
  EXPECT_NEAR(pb.Height(mid, 0.0) - pa.Height(mid, 0.0), 2e-3, tolerance);
}

}  // namespace
}  // namespace genu
