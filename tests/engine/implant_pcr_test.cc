#include "model/implant_pcr.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

namespace genu {
namespace {

constexpr double kMm = 1e-3, kDeg = M_PI / 180.0;
const Eigen::Matrix3d kI = Eigen::Matrix3d::Identity();
const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

// Built once: the default geometry and its reference poses.
const ImplantGeometry& Default() {
  static const ImplantGeometry g = BuildPcrImplant(PcrImplantParams{});
  return g;
}
const ImplantReferencePoses& Poses() {
  static const ImplantReferencePoses p = ReferencePosesOf(Default());
  return p;
}

ContactMaterial Uhmwpe(double thickness_m) {
  return ContactMaterial::FromLayer(463e6, 0.46, thickness_m, 0.0);
}

ContactResult Tibiofemoral(const PointCloud& condyle, const PolynomialSurface& plateau,
                           const Eigen::Matrix3d& R_IF, const Eigen::Vector3d& p_IoFo_I) {
  ContactScratch scratch(condyle);
  return EvaluateContact(condyle, plateau, Uhmwpe(Default().insert_thickness_m), R_IF, p_IoFo_I,
                         kZero, kZero, scratch);
}

ContactResult Patellofemoral(const PointCloud& dome, const PolynomialSurface& trochlea,
                             const Eigen::Matrix3d& R_FP, const Eigen::Vector3d& p_FoPo_F) {
  ContactScratch scratch(dome);
  return EvaluateContact(dome, trochlea, Uhmwpe(Default().patella_thickness_m), R_FP, p_FoPo_F,
                         kZero, kZero, scratch);
}

// The patella pose rolled about the trochlear axis by `roll` (rad), slid along its own -X until
// the dome touches the trochlea, then pressed `press` further: position in F.
Eigen::Vector3d PatellaOnGroove(const Eigen::Matrix3d& R_FP, double roll, double press) {
  const ImplantGeometry& g = Default();
  const Eigen::Vector3d axis = g.Of(ContactRole::kPatellofemoral).surface.p_BoSo_B;
  const Eigen::Vector3d start =
      axis + Eigen::AngleAxisd(-roll, Eigen::Vector3d::UnitZ()) * (Poses().p_FoPo_F - axis);
  const Eigen::Vector3d towards = -(R_FP * Eigen::Vector3d::UnitX());
  // In touch (some point inside the hull and below the surface) is DeepestPenetration > 0;
  // the kernel answers it faster.
  auto depth = [&](double s) {
    return Patellofemoral(g.Of(ContactRole::kPatellofemoral).cloud,
                          g.Of(ContactRole::kPatellofemoral).surface, R_FP, start + s * towards)
                       .points_in_contact > 0
               ? 1.0
               : -1.0;
  };
  double lo = -20 * kMm, hi = 20 * kMm;  // apart .. pressed
  EXPECT_LE(depth(lo), 0.0) << roll;
  EXPECT_GT(depth(hi), 0.0) << roll;
  for (int it = 0; it < 36; ++it) {  // to 1e-12 m
    const double mid = 0.5 * (lo + hi);
    (depth(mid) > 0.0 ? hi : lo) = mid;
  }
  return start + (hi + press) * towards;
}

TEST(ImplantPcr, LowAndDwellPointsByHand) {
  const ImplantGeometry& g = Default();
  // Low point: c_d + R_d (0, -1), c_d = (R_d - R_p)(sin θ_t, cos θ_t) = 20 mm (sin 15°, cos 15°).
  const double x = 20.0 * std::sin(15 * kDeg), y = 20.0 * std::cos(15 * kDeg) - 40.0;
  EXPECT_NEAR(g.lateral_low_point_F.x() / kMm, x, 1e-12);  // 5.1764 mm
  EXPECT_NEAR(g.lateral_low_point_F.y() / kMm, y, 1e-12);  // -20.6815 mm
  EXPECT_NEAR(g.lateral_low_point_F.z() / kMm, 22.0, 1e-12);
  EXPECT_NEAR(g.medial_low_point_F.z() / kMm, -22.0, 1e-12);
  // The cloud's lowest point lies at the low point (to within the cell-centre offset).
  const auto lowest = std::min_element(g.Of(ContactRole::kTibiofemoralLateral).cloud.y.begin(),
                                       g.Of(ContactRole::kTibiofemoralLateral).cloud.y.end());
  EXPECT_NEAR(*lowest / kMm, y, 0.01);
  // Dwell points: (dwell_ap, thickness, ±separation/2), and the fitted plateau is lowest there.
  EXPECT_TRUE(g.lateral_dwell_point_I.isApprox(Eigen::Vector3d(2.0, 10.0, 22.0) * kMm));
  EXPECT_TRUE(g.medial_dwell_point_I.isApprox(Eigen::Vector3d(2.0, 10.0, -22.0) * kMm));
  const PolynomialSurface& p = g.Of(ContactRole::kTibiofemoralLateral).surface;
  EXPECT_NEAR(p.Height(0.0, 0.0), 0.0, 0.005 * kMm);
  for (double du : {-5.0, 5.0}) {
    EXPECT_GT(p.Height(du * kMm, 0.0), p.Height(0.0, 0.0));
    EXPECT_GT(p.Height(0.0, du * kMm), p.Height(0.0, 0.0));
  }
  // Dish depth 15 mm posterior of the dwell point: R_is - sqrt(R_is^2 - 15^2) = 1.6255 mm.
  EXPECT_NEAR(p.Height(-15 * kMm, 0.0) / kMm, 70.0 - std::sqrt(70.0 * 70.0 - 225.0), 0.005);
}

TEST(ImplantPcr, AreaWeightsSumToTheAnalyticAreaOfTheSampledPatches) {
  const ImplantGeometry& g = Default();
  // Condyle: sum over the two arcs of R_c Δφ (2Ψ (R - R_c) + 2 R_c sin Ψ), Ψ = 30°.
  const double Rc = 25.0, psi = 30 * kDeg;
  auto arc = [&](double R, double dphi_deg) {
    return Rc * dphi_deg * kDeg * (2 * psi * (R - Rc) + 2 * Rc * std::sin(psi));
  };
  const double condyle_mm2 = arc(40.0, 15.0 + 20.0) + arc(20.0, 140.0 - 15.0);
  EXPECT_NEAR(g.Of(ContactRole::kTibiofemoralLateral).cloud.TotalArea_m2() / (kMm * kMm),
              condyle_mm2, 0.01 * condyle_mm2);
  EXPECT_NEAR(g.Of(ContactRole::kTibiofemoralMedial).cloud.TotalArea_m2() / (kMm * kMm),
              condyle_mm2, 0.01 * condyle_mm2);
  // Dome: 2 π R^2 (1 - cos α), sin α = 17.5 / 22.
  const double dome_mm2 = 2 * M_PI * 22.0 * 22.0 * (1 - std::cos(std::asin(17.5 / 22.0)));
  EXPECT_NEAR(g.Of(ContactRole::kPatellofemoral).cloud.TotalArea_m2() / (kMm * kMm), dome_mm2,
              0.01 * dome_mm2);
  // Every dome point lies on the sphere, apex at (-9, 0, 0) mm.
  for (int i = 0; i < g.Of(ContactRole::kPatellofemoral).cloud.size(); ++i) {
    const Eigen::Vector3d p(g.Of(ContactRole::kPatellofemoral).cloud.x[i],
                            g.Of(ContactRole::kPatellofemoral).cloud.y[i],
                            g.Of(ContactRole::kPatellofemoral).cloud.z[i]);
    EXPECT_NEAR((p - Eigen::Vector3d(13.0, 0.0, 0.0) * kMm).norm() / kMm, 22.0, 1e-9);
    EXPECT_LE(p.x(), -0.33 * kMm);  // the cap stops short of the 9 mm thick button's base
  }
}

TEST(ImplantPcr, FitResidualsAreWithinTheirTolerances) {
  const ImplantGeometry& g = Default();
  EXPECT_LT(g.Of(ContactRole::kTibiofemoralLateral).fit.rms_residual_m, 0.05 * kMm);
  EXPECT_LT(g.Of(ContactRole::kTibiofemoralMedial).fit.rms_residual_m, 0.05 * kMm);
  EXPECT_LT(g.Of(ContactRole::kPatellofemoral).fit.rms_residual_m, 0.05 * kMm);
  EXPECT_GT(g.Of(ContactRole::kPatellofemoral).fit.max_residual_m, 0.0);
  // The trochlea follows its definition: r = R_t on the distal arc, R_t / cos θ on the flange.
  const PolynomialSurface& t = g.Of(ContactRole::kPatellofemoral).surface;
  EXPECT_NEAR(t.Height(-90 * kDeg, 0.0) / kMm, 23.0, 0.05);
  EXPECT_NEAR(t.Height(45 * kDeg, 0.0) / kMm, 23.0 / std::cos(45 * kDeg), 0.1);
  EXPECT_NEAR(t.Height(-90 * kDeg, 10 * kMm) / kMm, 23.0 + 100.0 / 60.0, 0.05);
}

TEST(ImplantPcr, ReferencePosesPutTheComponentsInTouch) {
  const ImplantGeometry& g = Default();
  const ImplantReferencePoses& r = Poses();
  // Femur origin over the insert: x = dwell - low = 2 - 5.176 mm; y = 10 + 20.68 mm.
  EXPECT_NEAR(r.p_IoFo_I.x() / kMm, 2.0 - 20.0 * std::sin(15 * kDeg), 1e-9);
  EXPECT_NEAR(r.p_IoFo_I.y() / kMm, 10.0 + 40.0 - 20.0 * std::cos(15 * kDeg), 0.01);
  EXPECT_EQ(r.p_IoFo_I.z(), 0.0);
  const Eigen::Vector3d e(0.0, 0.01 * kMm, 0.0);
  for (const auto& [cloud, plateau] :
       {std::pair(&g.Of(ContactRole::kTibiofemoralLateral).cloud,
                  &g.Of(ContactRole::kTibiofemoralLateral).surface),
        std::pair(&g.Of(ContactRole::kTibiofemoralMedial).cloud,
                  &g.Of(ContactRole::kTibiofemoralMedial).surface)}) {
    const ContactResult pressed = Tibiofemoral(*cloud, *plateau, kI, r.p_IoFo_I - e);
    EXPECT_GT(pressed.points_in_contact, 0);
    EXPECT_LT(pressed.max_depth_m, 0.05 * kMm);
    EXPECT_NEAR(pressed.max_depth_m, 0.01 * kMm, 1e-9);
    EXPECT_EQ(Tibiofemoral(*cloud, *plateau, kI, r.p_IoFo_I + e).points_in_contact, 0);
  }
  // Patella: about (40, 11, 0) mm, the dome apex on the flange.
  EXPECT_NEAR(r.p_FoPo_F.x() / kMm, 40.0, 0.5);
  EXPECT_NEAR(r.p_FoPo_F.y() / kMm, 11.0, 1e-12);
  const Eigen::Vector3d ex(0.01 * kMm, 0.0, 0.0);
  const ContactResult pf =
      Patellofemoral(g.Of(ContactRole::kPatellofemoral).cloud,
                     g.Of(ContactRole::kPatellofemoral).surface, kI, r.p_FoPo_F - ex);
  EXPECT_GT(pf.points_in_contact, 0);
  EXPECT_LT(pf.max_depth_m, 0.05 * kMm);
  EXPECT_EQ(Patellofemoral(g.Of(ContactRole::kPatellofemoral).cloud,
                           g.Of(ContactRole::kPatellofemoral).surface, kI, r.p_FoPo_F + ex)
                .points_in_contact,
            0);
}

// The default geometry with half the default cloud spacings, built once.
const ImplantGeometry& HalfSpacing() {
  static const ImplantGeometry g = [] {
    PcrImplantParams p;
    p.femur.point_spacing_mm /= 2;
    p.patella.point_spacing_mm /= 2;
    return BuildPcrImplant(p);
  }();
  return g;
}

// |F(default spacing) - F(half spacing)| / F(half spacing) for a force evaluated on a geometry.
double RelativeChangeOnHalvingTheSpacing(
    const std::function<double(const ImplantGeometry&)>& force) {
  const double coarse = force(Default()), fine = force(HalfSpacing());
  EXPECT_GT(fine, 0.0);
  return std::abs(coarse - fine) / fine;
}

TEST(ImplantPcr, HalvingTheCondyleSpacingChangesTheForceByLessThanTwoPercent) {
  const ImplantReferencePoses& r = Poses();
  // Light (10 N) and heavy (about 1 kN per condyle) loads at extension, and at 90° flexion
  // on the posterior arc (origin R_p + thickness above the plateau, low point then at x = 0).
  for (double depth_mm : {0.012, 0.12}) {
    const double change = RelativeChangeOnHalvingTheSpacing([&](const auto& g) {
      return Tibiofemoral(g.Of(ContactRole::kTibiofemoralLateral).cloud,
                          g.Of(ContactRole::kTibiofemoralLateral).surface, kI,
                          r.p_IoFo_I - Eigen::Vector3d(0, depth_mm * kMm, 0))
          .normal_force_N;
    });
    EXPECT_LT(change, 0.02) << depth_mm;
  }
  const Eigen::Matrix3d R_IF = Eigen::AngleAxisd(90 * kDeg, Eigen::Vector3d::UnitZ()).matrix();
  const double change = RelativeChangeOnHalvingTheSpacing([&](const auto& g) {
    return Tibiofemoral(g.Of(ContactRole::kTibiofemoralLateral).cloud,
                        g.Of(ContactRole::kTibiofemoralLateral).surface, R_IF,
                        Eigen::Vector3d(2.0, 10.0 + 20.0 - 0.1, 0.0) * kMm)
        .normal_force_N;
  });
  EXPECT_LT(change, 0.02);
}

TEST(ImplantPcr, HalvingTheDomeSpacingChangesTheForceByLessThanTwoPercent) {
  const ImplantReferencePoses& r = Poses();
  // 15 N and 1.35 kN on the flange.
  for (double depth_mm : {0.02, 0.2}) {
    const double change = RelativeChangeOnHalvingTheSpacing([&](const auto& g) {
      return Patellofemoral(g.Of(ContactRole::kPatellofemoral).cloud,
                            g.Of(ContactRole::kPatellofemoral).surface, kI,
                            r.p_FoPo_F - Eigen::Vector3d(depth_mm * kMm, 0, 0))
          .normal_force_N;
    });
    EXPECT_LT(change, 0.02) << depth_mm;
  }
}

TEST(ImplantPcr, PatellaStaysOnTheTrochleaFromExtensionTo130Degrees) {
  // Roll the reference patella pose about the trochlear axis by the knee flexion (a patella
  // flexing with the knee is the deepest it can go round the groove), then slide it along its
  // own -X until the dome touches: it must find the groove, with the contact inside the hull
  // and in the sulcus, all the way from extension to 130°.
  const ImplantGeometry& g = Default();
  for (double flexion_deg = 0.0; flexion_deg <= 130.0; flexion_deg += 10.0) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(-flexion_deg * kDeg, Eigen::Vector3d::UnitZ()).matrix();
    const ContactResult c = Patellofemoral(g.Of(ContactRole::kPatellofemoral).cloud,
                                           g.Of(ContactRole::kPatellofemoral).surface, R,
                                           PatellaOnGroove(R, flexion_deg * kDeg, 0.1 * kMm));
    EXPECT_GT(c.points_in_contact, 10) << flexion_deg;
    const Eigen::Vector3d uvh =
        g.Of(ContactRole::kPatellofemoral)
            .surface.Chart_S(c.mean_contact_point_B -
                             g.Of(ContactRole::kPatellofemoral).surface.p_BoSo_B);
    EXPECT_GT(uvh.x(), g.Of(ContactRole::kPatellofemoral).surface.hull.u_min + 10 * kDeg)
        << flexion_deg;
    EXPECT_LT(std::abs(uvh.y()), 1 * kMm) << flexion_deg;
  }
}

TEST(ImplantPcr, BroadPhaseNeverDropsAPointInContact) {
  // Random poses about the reference ones (flexion 0..130°, small rotations, ±1 mm): the
  // kernel with its broad phase and without it find the same points and forces.
  const ImplantGeometry& g = Default();
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), flex(0.0, 130.0);
  auto compare = [](const PointCloud& cloud, const PolynomialSurface& surface,
                    const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
    PolynomialSurface all = surface;
    all.bounds.valid = false;
    ContactScratch s1(cloud), s2(cloud);
    const ContactMaterial m = Uhmwpe(0.01);
    const ContactResult a = EvaluateContact(cloud, surface, m, R, p, kZero, kZero, s1);
    const ContactResult b = EvaluateContact(cloud, all, m, R, p, kZero, kZero, s2);
    EXPECT_EQ(a.points_in_contact, b.points_in_contact);
    EXPECT_NEAR(a.normal_force_N, b.normal_force_N, 1e-9 * b.normal_force_N);
    return b.points_in_contact;
  };
  int tf_hits = 0, pf_hits = 0;
  for (int k = 0; k < 80; ++k) {
    const double f = flex(rng) * kDeg;
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(f, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(0.05 * unit(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(0.1 * unit(rng), Eigen::Vector3d::UnitY()))
                                  .matrix();
    // Femur: rolling about its origin, the posterior arc keeps the origin R_p above the
    // plateau in flexion; pick the height between the extension and flexion ones.
    const double y = (f > 15 * kDeg ? 30.0 : Poses().p_IoFo_I.y() / kMm) + 0.5 * unit(rng) - 0.3;
    const Eigen::Vector3d p_IF(2.0 + unit(rng) * 4.0, y, unit(rng));
    tf_hits += compare(g.Of(ContactRole::kTibiofemoralLateral).cloud,
                       g.Of(ContactRole::kTibiofemoralLateral).surface, R, p_IF * kMm) > 0;
    tf_hits += compare(g.Of(ContactRole::kTibiofemoralMedial).cloud,
                       g.Of(ContactRole::kTibiofemoralMedial).surface, R, p_IF * kMm) > 0;
    // Patella: flexed by 0.75 x knee flexion with small tilt and spin, on the groove, pressed
    // by up to 0.6 mm and shifted by up to ±1 mm.
    const Eigen::Matrix3d Rp = (Eigen::AngleAxisd(-0.75 * f, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(0.1 * unit(rng), Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(0.1 * unit(rng), Eigen::Vector3d::UnitY()))
                                   .matrix();
    const Eigen::Vector3d pp = PatellaOnGroove(Rp, 0.75 * f, (0.3 + 0.3 * unit(rng)) * kMm) +
                               Eigen::Vector3d(0, 0, unit(rng)) * kMm;
    pf_hits += compare(g.Of(ContactRole::kPatellofemoral).cloud,
                       g.Of(ContactRole::kPatellofemoral).surface, Rp, pp) > 0;
  }
  EXPECT_GT(tf_hits, 40);
  EXPECT_GT(pf_hits, 40);
}

TEST(ImplantPcr, ConfigDefaultsAreTheStructDefaultsAndEveryKeyIsRead) {
  const Config c = Config::Defaults();
  const PcrImplantParams a = PcrImplantParamsFromConfig(c), b;
  const std::vector<std::pair<double, double>> same = {
      {a.femur.distal_radius_mm, b.femur.distal_radius_mm},
      {a.femur.posterior_radius_mm, b.femur.posterior_radius_mm},
      {a.femur.transition_angle_deg, b.femur.transition_angle_deg},
      {a.femur.coronal_radius_mm, b.femur.coronal_radius_mm},
      {a.femur.condylar_separation_mm, b.femur.condylar_separation_mm},
      {a.femur.arc_start_deg, b.femur.arc_start_deg},
      {a.femur.arc_end_deg, b.femur.arc_end_deg},
      {a.femur.coronal_half_angle_deg, b.femur.coronal_half_angle_deg},
      {a.femur.point_spacing_mm, b.femur.point_spacing_mm},
      {a.insert.thickness_mm, b.insert.thickness_mm},
      {double(a.insert.fit_degree), double(b.insert.fit_degree)},
      {a.insert.fit_tolerance_mm, b.insert.fit_tolerance_mm},
      {a.insert.lateral.sagittal_radius_mm, b.insert.lateral.sagittal_radius_mm},
      {a.insert.lateral.coronal_radius_mm, b.insert.lateral.coronal_radius_mm},
      {a.insert.lateral.dwell_ap_mm, b.insert.lateral.dwell_ap_mm},
      {a.insert.lateral.center_ap_mm, b.insert.lateral.center_ap_mm},
      {a.insert.lateral.ap_length_mm, b.insert.lateral.ap_length_mm},
      {a.insert.lateral.ml_width_mm, b.insert.lateral.ml_width_mm},
      {a.insert.medial.sagittal_radius_mm, b.insert.medial.sagittal_radius_mm},
      {a.insert.medial.coronal_radius_mm, b.insert.medial.coronal_radius_mm},
      {a.insert.medial.dwell_ap_mm, b.insert.medial.dwell_ap_mm},
      {a.insert.medial.center_ap_mm, b.insert.medial.center_ap_mm},
      {a.insert.medial.ap_length_mm, b.insert.medial.ap_length_mm},
      {a.insert.medial.ml_width_mm, b.insert.medial.ml_width_mm},
      {a.trochlea.axis_ap_mm, b.trochlea.axis_ap_mm},
      {a.trochlea.axis_si_mm, b.trochlea.axis_si_mm},
      {a.trochlea.sulcus_radius_mm, b.trochlea.sulcus_radius_mm},
      {a.trochlea.flange_angle_deg, b.trochlea.flange_angle_deg},
      {a.trochlea.groove_coronal_radius_mm, b.trochlea.groove_coronal_radius_mm},
      {a.trochlea.half_width_mm, b.trochlea.half_width_mm},
      {a.trochlea.angle_start_deg, b.trochlea.angle_start_deg},
      {a.trochlea.angle_end_deg, b.trochlea.angle_end_deg},
      {double(a.trochlea.fit_degree), double(b.trochlea.fit_degree)},
      {a.trochlea.fit_tolerance_mm, b.trochlea.fit_tolerance_mm},
      {a.patella.dome_radius_mm, b.patella.dome_radius_mm},
      {a.patella.diameter_mm, b.patella.diameter_mm},
      {a.patella.thickness_mm, b.patella.thickness_mm},
      {a.patella.point_spacing_mm, b.patella.point_spacing_mm},
      {a.patella.reference_si_mm, b.patella.reference_si_mm},
  };
  for (size_t k = 0; k < same.size(); ++k) EXPECT_EQ(same[k].first, same[k].second) << k;
  // Every implant key outside placement, material, the family's soft-tissue rule (read by
  // the soft-tissue builder) and the turning parts every template shares (read by
  // model/build_bearing.cc) is one the reader reads, and vice versa.
  std::set<std::string> in_file, read;
  for (const auto& [path, entry] : c.entries()) {
    if (path.rfind("implant.", 0) != 0 || path.rfind("implant.placement.", 0) == 0 ||
        path.rfind("implant.material.", 0) == 0 ||
        path.rfind("implant.retained_ligaments.", 0) == 0 ||
        path.rfind("implant.bearing.", 0) == 0 || path.rfind("implant.pin.", 0) == 0 ||
        path.rfind("implant.ml_spring.", 0) == 0) {
      continue;
    }
    in_file.insert(path);
  }
  for (const std::string& k : PcrImplantParamKeys()) read.insert(k);
  EXPECT_EQ(in_file, read);
  EXPECT_EQ(read.size(), same.size() + 1);  // + implant.type
}

TEST(ImplantPcr, OutOfRangeParameterIsAConfigErrorNamingTheKey) {
  Config c = Config::Defaults();
  c.Set("implant.femur.distal_radius_mm=5");
  try {
    PcrImplantParamsFromConfig(c);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("implant.femur.distal_radius_mm"), std::string::npos)
        << e.what();
  }
}

TEST(ImplantPcr, FitBeyondToleranceIsRefusedNamingTheParameters) {
  PcrImplantParams p;
  p.insert.fit_degree = 2;
  p.insert.fit_tolerance_mm = 0.001;
  try {
    BuildPcrImplant(p);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("implant.insert.fit_tolerance_mm"), std::string::npos) << what;
    EXPECT_NE(what.find("implant.insert.fit_degree"), std::string::npos) << what;
  }
}

TEST(ImplantPcr, InconsistentParametersAreRefused) {
  PcrImplantParams p;
  p.femur.distal_radius_mm = 18.0;  // below the posterior radius
  EXPECT_THROW(BuildPcrImplant(p), ConfigError);
  p = PcrImplantParams{};
  p.insert.lateral.coronal_radius_mm = 20.0;  // tighter than the 25 mm condyle
  EXPECT_THROW(BuildPcrImplant(p), ConfigError);
  p = PcrImplantParams{};
  p.patella.thickness_mm = 5.0;  // below the cap height
  EXPECT_THROW(BuildPcrImplant(p), ConfigError);
}

}  // namespace
}  // namespace genu
