#include "model/implant_parametric.h"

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
  static const ImplantGeometry g = BuildParametricImplant(ParametricImplantParams{});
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

TEST(ImplantParametric, LowAndDwellPointsByHand) {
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

TEST(ImplantParametric, AreaWeightsSumToTheAnalyticAreaOfTheSampledPatches) {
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

TEST(ImplantParametric, FitResidualsAreWithinTheirTolerances) {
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

TEST(ImplantParametric, ReferencePosesPutTheComponentsInTouch) {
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
    ParametricImplantParams p;
    p.femur.point_spacing_mm /= 2;
    p.patella.point_spacing_mm /= 2;
    return BuildParametricImplant(p);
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

TEST(ImplantParametric, HalvingTheCondyleSpacingChangesTheForceByLessThanTwoPercent) {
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

TEST(ImplantParametric, HalvingTheDomeSpacingChangesTheForceByLessThanTwoPercent) {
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

TEST(ImplantParametric, PatellaStaysOnTheTrochleaFromExtensionTo130Degrees) {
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

TEST(ImplantParametric, BroadPhaseNeverDropsAPointInContact) {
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

TEST(ImplantParametric, ConfigDefaultsAreTheStructDefaultsAndEveryKeyIsRead) {
  const Config c = Config::Defaults();
  const ParametricImplantParams a = ParametricImplantParamsFromConfig(c), b;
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
      {a.insert.lateral.anterior_lip_mm, b.insert.lateral.anterior_lip_mm},
      {a.insert.lateral.lip_start_mm, b.insert.lateral.lip_start_mm},
      {a.insert.medial.anterior_lip_mm, b.insert.medial.anterior_lip_mm},
      {a.insert.medial.lip_start_mm, b.insert.medial.lip_start_mm},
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
  for (const std::string& k : ParametricImplantParamKeys(c)) read.insert(k);
  EXPECT_EQ(in_file, read);
  EXPECT_EQ(read.size(), same.size() + 1);  // + implant.type
}

// The cam meets the post at the flexion a hand calculation gives. The femur turns about its
// origin (flexion = rotation about +Z of the insert) held at p0 in the insert frame; the cam's
// most anterior point, p0.x + c_x cos θ - c_y sin θ + r, reaches the flat posterior face at
// x = post_ap: with A = c_x, B = -c_y, C = post_ap - p0.x - r, A cos θ + B sin θ = C gives
// θ* = atan2(B, A) - acos(C / sqrt(A² + B²)) (the root below the cam's most anterior angle).
// The discrete cloud's circumferential spacing (0.107 rad at r = 7 mm) puts its most anterior
// point up to r (1 - cos(0.054)) = 0.010 mm behind the circle: 0.05 deg at this geometry.
TEST(ImplantParametric, TheCamMeetsThePostAtTheHandCalculatedFlexion) {
  CamPostParams p;  // the PS defaults of the struct: post face at 2 mm, cam at (-12, -6) mm
  const Articulation a = BuildCamPost(p);
  EXPECT_EQ(a.name, "cam_post");
  EXPECT_EQ(a.role, ContactRole::kCamPost);
  const Eigen::Vector3d p0(-3.0 * kMm, 30.0 * kMm, 0.0);
  auto depth = [&](double theta) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return DeepestPenetration(a.cloud, a.surface, R, p0);
  };
  const double A = p.cam_ap_mm, B = -p.cam_si_mm, C = p.post_ap_mm - p0.x() / kMm - p.cam_radius_mm;
  const double expected =
      std::atan2(B, A) + (A < 0 ? 2 * M_PI : 0) - std::acos(C / std::hypot(A, B));
  // The flexion of first contact by bisection on the deepest penetration (negative before).
  double lo = 0.0, hi = 120.0 * kDeg;
  ASSERT_LT(depth(lo), 0.0);
  ASSERT_GT(depth(hi), 0.0);
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (depth(mid) > 0.0 ? hi : lo) = mid;
  }
  EXPECT_NEAR(lo / kDeg, std::remainder(expected, 2 * M_PI) / kDeg, 0.06);
  EXPECT_GT(lo / kDeg, 30.0);  // a real engagement, not contact from the start
  // The contact point lies on the face, within the post's height.
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(hi + 2 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ContactScratch scratch(a.cloud);
  const ContactResult r = EvaluateContact(a.cloud, a.surface, Uhmwpe(a.layer_thickness_m), R, p0,
                                          kZero, kZero, scratch);
  ASSERT_GT(r.points_in_contact, 0);
  EXPECT_NEAR(r.mean_contact_point_B.x(), p.post_ap_mm * kMm, 0.5 * kMm);  // the points in it
  EXPECT_LT(r.force_on_cloud_B.x(), 0.0);  // the post pushes the cam (the femur) posteriorly
}

// The post's force for a sphere pressed by d into a face rounded coronally with radius R_c
// (a parabolic cylinder about the SI axis): the elastic foundation's force is K times the
// overlap volume, K ∫ (d - α u² - β v²) dA over the ellipse where it is positive, with
// α = 1 / (2 R_s) and β = (1 / R_s + 1 / R_c) / 2: F = K π d² / (2 sqrt(α β)). Hand value for
// R_s = 10 mm, R_c = 20 mm, d = 0.05 mm; the paraboloid and projected-area approximations are
// O(d / R_s) = 0.5 %.
TEST(ImplantParametric, ThePostForceOfASphereOnACylindricalFaceIsTheHandValue) {
  CamPostParams p;
  p.post_face_radius_mm = 20.0;
  const Articulation post = BuildCamPost(p);
  const double Rs = 10.0 * kMm, d = 0.05 * kMm, Rc = 20.0 * kMm, spacing = 0.02 * kMm;
  // A spherical cap about -X of the insert (towards the posterior face), 8 deg half-angle,
  // on rings of equal polar step, each ring's exact area shared by its points.
  PointCloud sphere;
  const double cap = 8.0 * kDeg;
  const int rings = static_cast<int>(std::ceil(Rs * cap / spacing));
  for (int j = 0; j < rings; ++j) {
    const double a0 = cap * j / rings, a1 = cap * (j + 1) / rings, al = 0.5 * (a0 + a1);
    const double ring = 2 * M_PI * Rs * Rs * (std::cos(a0) - std::cos(a1));
    const int n = std::max(3, static_cast<int>(std::ceil(2 * M_PI * Rs * std::sin(al) / spacing)));
    for (int k = 0; k < n; ++k) {
      const double b = 2 * M_PI * (k + 0.5) / n;
      sphere.Add(Rs * std::cos(al), Rs * std::sin(al) * std::cos(b),
                 Rs * std::sin(al) * std::sin(b), ring / n);
    }
  }
  sphere.SortIntoBlocks();
  // Sphere centre Rs - d behind the face, mid-height of the post, on its ML centre.
  const Eigen::Vector3d centre(p.post_ap_mm * kMm - Rs + d,
                               (p.post_base_si_mm + 0.5 * p.post_height_mm) * kMm, 0.0);
  // The cap points towards +X (the face): the cloud frame is the insert's, shifted.
  const ContactMaterial m = Uhmwpe(post.layer_thickness_m);
  ContactScratch scratch(sphere);
  const ContactResult r =
      EvaluateContact(sphere, post.surface, m, kI, centre, kZero, kZero, scratch);
  const double alpha = 1.0 / (2 * Rs), beta = 0.5 * (1.0 / Rs + 1.0 / Rc);
  const double expected =
      m.foundation_modulus_N_per_m3 * M_PI * d * d / (2 * std::sqrt(alpha * beta));
  EXPECT_NEAR(r.normal_force_N, expected, 0.01 * expected);
  EXPECT_NEAR(r.force_on_cloud_B.x(), -expected, 0.01 * expected);  // pushed posteriorly, out
  EXPECT_NEAR(r.max_depth_m, d, 1e-3 * d);
  // The layer is the post's thickness, as the data file says.
  EXPECT_DOUBLE_EQ(post.layer_thickness_m, p.post_thickness_mm * kMm);
}

// The hinge holds its axle: centred in the ring, every patch clears it by the clearance; moved
// by δ towards a patch, that patch's depth is δ - clearance and the opposite one's clears by
// δ + clearance; turning the femur about the axle (flexion) changes nothing. The slot holds the
// axle AP and lets it slide in SI.
TEST(ImplantParametric, TheHingeHoldsItsAxleWithinItsClearance) {
  HingeParams p;  // ring, axle radius 6 mm, clearance 0.25 mm
  const Eigen::Vector3d pin_F(p.pin_ap_mm * kMm, p.pin_si_mm * kMm, 0.0);
  const Eigen::Vector3d c(1.0 * kMm, 30.0 * kMm, 0.0);  // the housing's centre in I
  const std::vector<Articulation> ring = BuildHinge(p, c, kInsert);
  ASSERT_EQ(ring.size(), 4u);
  auto depth = [&](const Articulation& a, const Eigen::Vector3d& shift, double flexion) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(flexion, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return DeepestPenetration(a.cloud, a.surface, R, c - R * pin_F + shift);
  };
  const double clear = p.clearance_mm * kMm, delta = 0.5 * kMm;
  // The cloud's facets sit up to r (1 - cos(dθ / 2)) = 0.002 mm inside the circle, the fit
  // within a tenth of the clearance: 0.03 mm in all.
  const double tol = 0.03 * kMm;
  const Eigen::Vector3d towards[4] = {{delta, 0, 0}, {-delta, 0, 0}, {0, delta, 0}, {0, -delta, 0}};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(ring[k].role, ContactRole::kHinge);
    EXPECT_NEAR(depth(ring[k], kZero, 0.0), -clear, tol) << ring[k].name;
    EXPECT_NEAR(depth(ring[k], towards[k], 0.0), delta - clear, tol) << ring[k].name;
    EXPECT_NEAR(depth(ring[k], towards[k], 70.0 * kDeg), delta - clear, tol) << ring[k].name;
    EXPECT_NEAR(depth(ring[k], towards[k ^ 1], 0.0), -delta - clear, tol) << ring[k].name;
  }
  p.housing = "slot";
  const std::vector<Articulation> slot = BuildHinge(p, c, kPin);
  ASSERT_EQ(slot.size(), 4u);  // the AP walls, then the sides against the femoral box
  EXPECT_EQ(slot[0].surface_body, kPin);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(depth(slot[k], towards[k], 0.0), delta - clear, tol) << slot[k].name;
    // Free in SI: 8 mm up or down, still the same AP clearance, never the other wall.
    for (double si : {-8.0, 8.0}) {
      EXPECT_NEAR(depth(slot[k], Eigen::Vector3d(0, si * kMm, 0), 0.0), -clear, tol);
    }
    EXPECT_LT(depth(slot[k], towards[k ^ 1], 0.0), -clear);
  }
  // The sides: the femur moved medially by δ meets the lateral side by δ - box clearance (and
  // laterally, the medial one); tilted in varus-valgus by α about the axle, the box wall meets
  // the side's edge h/2 above or below the axle: depth w/2 - (w/2 + c) cos α + (h/2) sin α.
  const double box = p.box_clearance_mm * kMm, half_w = 0.5 * p.post_width_mm * kMm;
  EXPECT_EQ(slot[2].name, "hinge_lateral");
  EXPECT_NEAR(depth(slot[2], kZero, 0.0), -box, tol);
  EXPECT_NEAR(depth(slot[2], Eigen::Vector3d(0, 0, -delta), 0.0), delta - box, tol);
  EXPECT_NEAR(depth(slot[3], Eigen::Vector3d(0, 0, delta), 0.0), delta - box, tol);
  EXPECT_NEAR(depth(slot[2], Eigen::Vector3d(0, 5 * kMm, -delta), 60 * kDeg), delta - box, tol);
  const double alpha = 2.0 * kDeg, half_h = 0.5 * p.housing_height_mm * kMm;
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (int k : {2, 3}) {
    const double d = DeepestPenetration(slot[k].cloud, slot[k].surface, tilt, c - tilt * pin_F);
    EXPECT_NEAR(d, half_w - (half_w + box) * std::cos(alpha) + half_h * std::sin(alpha), tol)
        << slot[k].name;
  }
}

TEST(ImplantParametric, OutOfRangeParameterIsAConfigErrorNamingTheKey) {
  Config c = Config::Defaults();
  c.Set("implant.femur.distal_radius_mm=5");
  try {
    ParametricImplantParamsFromConfig(c);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("implant.femur.distal_radius_mm"), std::string::npos)
        << e.what();
  }
}

TEST(ImplantParametric, FitBeyondToleranceIsRefusedNamingTheParameters) {
  ParametricImplantParams p;
  p.insert.fit_degree = 2;
  p.insert.fit_tolerance_mm = 0.001;
  try {
    BuildParametricImplant(p);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("implant.insert.fit_tolerance_mm"), std::string::npos) << what;
    EXPECT_NE(what.find("implant.insert.fit_degree"), std::string::npos) << what;
  }
}

TEST(ImplantParametric, InconsistentParametersAreRefused) {
  ParametricImplantParams p;
  p.femur.distal_radius_mm = 18.0;  // below the posterior radius
  EXPECT_THROW(BuildParametricImplant(p), ConfigError);
  p = ParametricImplantParams{};
  p.insert.lateral.coronal_radius_mm = 20.0;  // tighter than the 25 mm condyle
  EXPECT_THROW(BuildParametricImplant(p), ConfigError);
  p = ParametricImplantParams{};
  p.patella.thickness_mm = 5.0;  // below the cap height
  EXPECT_THROW(BuildParametricImplant(p), ConfigError);
}

}  // namespace
}  // namespace genu
