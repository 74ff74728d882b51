#include "model/implant_parametric.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

#include "engine/units.h"
#include "model/surface_fit.h"

namespace genu {
namespace {

// One (key, member) binding per parameter: the single list that both the config reader and
// ParametricImplantParamKeys() walk.
// The keys the PCR reads, each into its parameter; their ranges are declared in
// data/implants/pcr.toml (model/key_schema.h).
struct NumberKey {
  std::string path;
  std::function<double&(ParametricImplantParams&)> member;
};
struct IntegerKey {
  std::string path;
  std::function<int&(ParametricImplantParams&)> member;
};

#define GENU_KEY(path, field)                                           \
  NumberKey {                                                           \
    path, [](ParametricImplantParams& p) -> double& { return p.field; } \
  }

std::vector<NumberKey> NumberKeys() {
  std::vector<NumberKey> keys = {
      GENU_KEY("implant.femur.distal_radius_mm", femur.distal_radius_mm),
      GENU_KEY("implant.femur.posterior_radius_mm", femur.posterior_radius_mm),
      GENU_KEY("implant.femur.transition_angle_deg", femur.transition_angle_deg),
      GENU_KEY("implant.femur.coronal_radius_mm", femur.coronal_radius_mm),
      GENU_KEY("implant.femur.condylar_separation_mm", femur.condylar_separation_mm),
      GENU_KEY("implant.femur.arc_start_deg", femur.arc_start_deg),
      GENU_KEY("implant.femur.arc_end_deg", femur.arc_end_deg),
      GENU_KEY("implant.femur.coronal_half_angle_deg", femur.coronal_half_angle_deg),
      GENU_KEY("implant.femur.point_spacing_mm", femur.point_spacing_mm),
      GENU_KEY("implant.insert.thickness_mm", insert.thickness_mm),
      GENU_KEY("implant.insert.fit_tolerance_mm", insert.fit_tolerance_mm),
      GENU_KEY("implant.trochlea.axis_ap_mm", trochlea.axis_ap_mm),
      GENU_KEY("implant.trochlea.axis_si_mm", trochlea.axis_si_mm),
      GENU_KEY("implant.trochlea.sulcus_radius_mm", trochlea.sulcus_radius_mm),
      GENU_KEY("implant.trochlea.flange_angle_deg", trochlea.flange_angle_deg),
      GENU_KEY("implant.trochlea.groove_coronal_radius_mm", trochlea.groove_coronal_radius_mm),
      GENU_KEY("implant.trochlea.half_width_mm", trochlea.half_width_mm),
      GENU_KEY("implant.trochlea.angle_start_deg", trochlea.angle_start_deg),
      GENU_KEY("implant.trochlea.angle_end_deg", trochlea.angle_end_deg),
      GENU_KEY("implant.trochlea.fit_tolerance_mm", trochlea.fit_tolerance_mm),
      GENU_KEY("implant.patella.dome_radius_mm", patella.dome_radius_mm),
      GENU_KEY("implant.patella.diameter_mm", patella.diameter_mm),
      GENU_KEY("implant.patella.thickness_mm", patella.thickness_mm),
      GENU_KEY("implant.patella.point_spacing_mm", patella.point_spacing_mm),
      GENU_KEY("implant.patella.reference_si_mm", patella.reference_si_mm),
  };
  for (const char* side : {"lateral", "medial"}) {
    const bool lat = side[0] == 'l';
    auto plateau = [lat](ParametricImplantParams& p) -> ParametricPlateauParams& {
      return lat ? p.insert.lateral : p.insert.medial;
    };
    const std::string prefix = std::string("implant.insert.") + side + ".";
    auto add = [&](const char* leaf, double ParametricPlateauParams::*field) {
      keys.push_back({prefix + leaf, [plateau, field](ParametricImplantParams& p) -> double& {
                        return plateau(p).*field;
                      }});
    };
    add("sagittal_radius_mm", &ParametricPlateauParams::sagittal_radius_mm);
    add("coronal_radius_mm", &ParametricPlateauParams::coronal_radius_mm);
    add("dwell_ap_mm", &ParametricPlateauParams::dwell_ap_mm);
    add("center_ap_mm", &ParametricPlateauParams::center_ap_mm);
    add("ap_length_mm", &ParametricPlateauParams::ap_length_mm);
    add("ml_width_mm", &ParametricPlateauParams::ml_width_mm);
    add("anterior_lip_mm", &ParametricPlateauParams::anterior_lip_mm);
    add("lip_start_mm", &ParametricPlateauParams::lip_start_mm);
  }
  return keys;
}

// A number key of a parameter table (a cam-post pair's, the hinge's): its leaf name under the
// table's prefix, and the member it fills.
template <typename Params>
struct LeafKey {
  const char* leaf;
  double Params::*field;
};

// The number keys of one cam-post pair, implant.cam_post.<name>.<leaf>.
constexpr LeafKey<CamPostParams> kCamPostKeys[] = {
    {"post_ap_mm", &CamPostParams::post_ap_mm},
    {"post_base_si_mm", &CamPostParams::post_base_si_mm},
    {"post_height_mm", &CamPostParams::post_height_mm},
    {"post_width_mm", &CamPostParams::post_width_mm},
    {"post_tilt_deg", &CamPostParams::post_tilt_deg},
    {"post_face_radius_mm", &CamPostParams::post_face_radius_mm},
    {"post_thickness_mm", &CamPostParams::post_thickness_mm},
    {"cam_ap_mm", &CamPostParams::cam_ap_mm},
    {"cam_si_mm", &CamPostParams::cam_si_mm},
    {"cam_radius_mm", &CamPostParams::cam_radius_mm},
    {"cam_width_mm", &CamPostParams::cam_width_mm},
    {"cam_point_spacing_mm", &CamPostParams::cam_point_spacing_mm},
};
constexpr const char* kCamPostFaceKey = "post_face";  // "posterior" or "anterior"

// The number keys of the hinge, implant.hinge.<leaf>.
constexpr LeafKey<HingeParams> kHingeKeys[] = {
    {"pin_ap_mm", &HingeParams::pin_ap_mm},
    {"pin_si_mm", &HingeParams::pin_si_mm},
    {"pin_radius_mm", &HingeParams::pin_radius_mm},
    {"pin_width_mm", &HingeParams::pin_width_mm},
    {"pin_point_spacing_mm", &HingeParams::pin_point_spacing_mm},
    {"clearance_mm", &HingeParams::clearance_mm},
    {"housing_height_mm", &HingeParams::housing_height_mm},
    {"housing_thickness_mm", &HingeParams::housing_thickness_mm},
    {"post_width_mm", &HingeParams::post_width_mm},
    {"post_depth_mm", &HingeParams::post_depth_mm},
    {"box_clearance_mm", &HingeParams::box_clearance_mm},
};

// A cylinder about the ML axis through (cx, cy), ML width w, as a cloud on a (circumference x
// ML) grid of about `spacing`, each point carrying its cell's exact area r dθ dz.
PointCloud CylinderCloud(double cx, double cy, double r, double w, double spacing) {
  const int n_theta = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * r / spacing)));
  const int n_z = std::max(1, static_cast<int>(std::ceil(w / spacing)));
  const double d_theta = 2.0 * M_PI / n_theta, d_z = w / n_z;
  PointCloud cloud;
  for (int i = 0; i < n_theta; ++i) {
    const double theta = (i + 0.5) * d_theta;
    for (int j = 0; j < n_z; ++j) {
      cloud.Add(cx + r * std::cos(theta), cy + r * std::sin(theta), -0.5 * w + (j + 0.5) * d_z,
                r * d_theta * d_z);
    }
  }
  cloud.SortIntoBlocks();
  return cloud;
}

#undef GENU_KEY

std::vector<IntegerKey> IntegerKeys() {
  return {
      {"implant.insert.fit_degree",
       [](ParametricImplantParams& p) -> int& { return p.insert.fit_degree; }},
      {"implant.trochlea.fit_degree",
       [](ParametricImplantParams& p) -> int& { return p.trochlea.fit_degree; }},
  };
}

[[noreturn]] void Refuse(const std::string& message) {
  throw ConfigError("parametric implant: " + message);
}

std::string Mm(double v_m) {
  std::ostringstream s;
  s.precision(4);
  s << v_m / kMetresPerMm << " mm";
  return s.str();
}

// ---------------------------------------------------------------------------------------------
// Femoral condyle

struct CrestArc {
  Eigen::Vector2d center;  // sagittal (x, y), m
  double radius;           // m
  double phi0, phi1;       // rad
};

PointCloud BuildCondyle(const ParametricFemurParams& f, double z_c, double* area_m2) {
  const double Rd = f.distal_radius_mm * kMetresPerMm, Rp = f.posterior_radius_mm * kMetresPerMm;
  const double Rc = f.coronal_radius_mm * kMetresPerMm, tt = f.transition_angle_deg * kRadPerDeg;
  const double psi_max = f.coronal_half_angle_deg * kRadPerDeg,
               spacing = f.point_spacing_mm * kMetresPerMm;
  const Eigen::Vector2d c_d = (Rd - Rp) * Eigen::Vector2d(std::sin(tt), std::cos(tt));
  const CrestArc arcs[2] = {{c_d, Rd, f.arc_start_deg * kRadPerDeg, tt},
                            {Eigen::Vector2d::Zero(), Rp, tt, f.arc_end_deg * kRadPerDeg}};
  const int n_psi = std::max(1, static_cast<int>(std::ceil(2.0 * psi_max * Rc / spacing)));
  const double d_psi = 2.0 * psi_max / n_psi;
  PointCloud cloud;
  *area_m2 = 0.0;
  for (const CrestArc& arc : arcs) {
    const double span = arc.phi1 - arc.phi0;
    const int n_phi = std::max(1, static_cast<int>(std::ceil(span * arc.radius / spacing)));
    const double d_phi = span / n_phi;
    *area_m2 += Rc * span * ((arc.radius - Rc) * 2.0 * psi_max + 2.0 * Rc * std::sin(psi_max));
    for (int a = 0; a < n_phi; ++a) {
      const double phi = arc.phi0 + (a + 0.5) * d_phi;
      const Eigen::Vector2d dir(-std::sin(phi), -std::cos(phi));
      for (int b = 0; b < n_psi; ++b) {
        const double psi_a = -psi_max + b * d_psi, psi_b = psi_a + d_psi;
        const double psi = 0.5 * (psi_a + psi_b);
        const double rho = arc.radius - Rc * (1.0 - std::cos(psi));
        const Eigen::Vector2d p = arc.center + rho * dir;
        const double cell_area =
            Rc * d_phi * ((arc.radius - Rc) * d_psi + Rc * (std::sin(psi_b) - std::sin(psi_a)));
        cloud.Add(p.x(), p.y(), z_c + Rc * std::sin(psi), cell_area);
      }
    }
  }
  cloud.SortIntoBlocks();
  return cloud;
}

// ---------------------------------------------------------------------------------------------
// Fitted surfaces

// A surface from samples of an exact shape over a hull: least-squares fit, then bounds.
PolynomialSurface FitSurface(PolynomialSurface::Chart chart, const Eigen::Vector3d& p_BoSo_B,
                             const ConvexHull& hull, int degree,
                             const std::function<double(double, double)>& exact, int nu, int nv,
                             SurfaceFitReport* report) {
  std::vector<double> us, vs, hs;
  for (int a = 0; a < nu; ++a) {
    for (int b = 0; b < nv; ++b) {
      const double u = hull.u_min + (hull.u_max - hull.u_min) * a / (nu - 1);
      const double v = hull.v_min + (hull.v_max - hull.v_min) * b / (nv - 1);
      if (!hull.Contains(u, v)) continue;
      us.push_back(u);
      vs.push_back(v);
      hs.push_back(exact(u, v));
    }
  }
  for (int k = 0; k < hull.size(); ++k) {
    us.push_back(hull.u[k]);
    vs.push_back(hull.v[k]);
    hs.push_back(exact(hull.u[k], hull.v[k]));
  }
  const PolynomialFit fit = FitPolynomialSurface(us, vs, hs, degree);
  report->rms_residual_m = fit.rms_residual_m;
  report->max_residual_m = fit.max_residual_m;
  return FittedSurface(chart, p_BoSo_B, fit, hull);
}

PolynomialSurface BuildPlateau(const ParametricInsertParams& ins, const ParametricPlateauParams& pl,
                               const std::string& side, double z_c,
                               const ParametricFemurParams& femur, SurfaceFitReport* report) {
  const double R_is = pl.sagittal_radius_mm * kMetresPerMm,
               R_ic = pl.coronal_radius_mm * kMetresPerMm;
  const double a = 0.5 * pl.ap_length_mm * kMetresPerMm, b = 0.5 * pl.ml_width_mm * kMetresPerMm;
  const double u_c = (pl.center_ap_mm - pl.dwell_ap_mm) * kMetresPerMm;
  const std::string key = "implant.insert." + side + ".";
  if (b >= R_ic) {
    Refuse(key + "ml_width_mm / 2 = " + Mm(b) + " must be below " + key +
           "coronal_radius_mm = " + Mm(R_ic));
  }
  if (std::abs(u_c) + a >= R_is - (R_ic - std::sqrt(R_ic * R_ic - b * b))) {
    Refuse(key +
           "ap_length_mm and center_ap_mm - dwell_ap_mm put the outline beyond the dish "
           "of " +
           key + "sagittal_radius_mm");
  }
  if (pl.sagittal_radius_mm <= femur.distal_radius_mm ||
      pl.coronal_radius_mm <= femur.coronal_radius_mm) {
    Refuse(key +
           "sagittal_radius_mm and coronal_radius_mm must exceed the femoral "
           "distal_radius_mm and coronal_radius_mm (a conforming dish, not a tighter one)");
  }
  // Superellipse outline, exponent 4, 64 vertices.
  std::vector<double> hu, hv;
  for (int k = 0; k < 64; ++k) {
    const double t = 2.0 * M_PI * k / 64;
    const double c = std::cos(t), s = std::sin(t);
    hu.push_back(u_c + a * std::copysign(std::sqrt(std::abs(c)), c));
    hv.push_back(b * std::copysign(std::sqrt(std::abs(s)), s));
  }
  const ConvexHull hull = ConvexHullOf(hu, hv);
  const double lip = pl.anterior_lip_mm * kMetresPerMm, x_lip = pl.lip_start_mm * kMetresPerMm;
  const double a_front = u_c + a;
  if (lip > 0.0 && x_lip >= a_front) {
    Refuse(key + "lip_start_mm = " + Mm(x_lip) + " must lie inside the outline (its anterior end " +
           Mm(a_front) + " from the dwell point)");
  }
  auto dish = [R_is, R_ic, lip, x_lip, a_front](double dx, double dz) {
    const double rho = R_is - (R_ic - std::sqrt(R_ic * R_ic - dz * dz));
    double h = R_is - std::sqrt(rho * rho - dx * dx);
    if (lip > 0.0 && dx > x_lip) {
      const double t = std::min(1.0, (dx - x_lip) / (a_front - x_lip));
      h += lip * t * t * (3.0 - 2.0 * t);
    }
    return h;
  };
  const Eigen::Vector3d p_IoSo_I(pl.dwell_ap_mm * kMetresPerMm, ins.thickness_mm * kMetresPerMm,
                                 z_c);
  PolynomialSurface s = FitSurface(PolynomialSurface::Chart::kCartesian, p_IoSo_I, hull,
                                   ins.fit_degree, dish, 61, 61, report);
  if (report->rms_residual_m > ins.fit_tolerance_mm * kMetresPerMm) {
    Refuse("the " + side + " plateau fit's RMS residual " + Mm(report->rms_residual_m) +
           " exceeds implant.insert.fit_tolerance_mm = " + Mm(ins.fit_tolerance_mm * kMetresPerMm) +
           "; raise implant.insert.fit_degree or flatten " + key + "sagittal_radius_mm / " + key +
           "coronal_radius_mm");
  }
  return s;
}

PolynomialSurface BuildTrochlea(const ParametricTrochleaParams& t, SurfaceFitReport* report) {
  const double R_t = t.sulcus_radius_mm * kMetresPerMm,
               R_g = t.groove_coronal_radius_mm * kMetresPerMm;
  const double tau = t.flange_angle_deg * kRadPerDeg, w = t.half_width_mm * kMetresPerMm;
  const double th0 = t.angle_start_deg * kRadPerDeg, th1 = t.angle_end_deg * kRadPerDeg;
  if (th1 + tau >= 80.0 * kRadPerDeg) {
    Refuse(
        "implant.trochlea.angle_end_deg + flange_angle_deg must stay below 80 deg (the flange "
        "radius grows as 1/cos)");
  }
  if (th0 >= -tau) {
    Refuse("implant.trochlea.angle_start_deg must lie below -flange_angle_deg (the distal arc)");
  }
  ConvexHull hull;
  hull.u = {th0, th1, th1, th0};
  hull.v = {-w, -w, w, w};
  hull.UpdateEdges();
  auto groove = [R_t, R_g, tau](double theta, double z) {
    const double sulcus = theta <= -tau ? R_t : R_t / std::cos(theta + tau);
    return sulcus + z * z / (2.0 * R_g);
  };
  const Eigen::Vector3d p_FoSo_F(t.axis_ap_mm * kMetresPerMm, t.axis_si_mm * kMetresPerMm, 0.0);
  PolynomialSurface s = FitSurface(PolynomialSurface::Chart::kCylindrical, p_FoSo_F, hull,
                                   t.fit_degree, groove, 161, 21, report);
  if (report->rms_residual_m > t.fit_tolerance_mm * kMetresPerMm) {
    Refuse("the trochlea fit's RMS residual " + Mm(report->rms_residual_m) +
           " exceeds implant.trochlea.fit_tolerance_mm = " + Mm(t.fit_tolerance_mm * kMetresPerMm) +
           "; raise implant.trochlea.fit_degree or narrow implant.trochlea.angle_start_deg / "
           "angle_end_deg");
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Patellar dome

PointCloud BuildDome(const ParametricPatellaParams& p, double* area_m2) {
  const double R = p.dome_radius_mm * kMetresPerMm, half_base = 0.5 * p.diameter_mm * kMetresPerMm;
  const double spacing = p.point_spacing_mm * kMetresPerMm;
  if (half_base >= R) {
    Refuse("implant.patella.diameter_mm / 2 must be below implant.patella.dome_radius_mm");
  }
  const double alpha_max = std::asin(half_base / R);
  const double cap_height = R - std::sqrt(R * R - half_base * half_base);
  if (cap_height > p.thickness_mm * kMetresPerMm) {
    Refuse("implant.patella.thickness_mm = " + Mm(p.thickness_mm * kMetresPerMm) +
           " is below the dome's cap height " + Mm(cap_height) +
           " (from dome_radius_mm and diameter_mm)");
  }
  const Eigen::Vector3d center(-p.thickness_mm * kMetresPerMm + R, 0.0, 0.0);
  const int n_rings = std::max(1, static_cast<int>(std::ceil(R * alpha_max / spacing)));
  const double d_alpha = alpha_max / n_rings;
  PointCloud cloud;
  for (int j = 0; j < n_rings; ++j) {
    const double a0 = j * d_alpha, a1 = a0 + d_alpha, alpha = 0.5 * (a0 + a1);
    const double ring_area = 2.0 * M_PI * R * R * (std::cos(a0) - std::cos(a1));
    const int n_az =
        std::max(3, static_cast<int>(std::ceil(2.0 * M_PI * R * std::sin(alpha) / spacing)));
    for (int k = 0; k < n_az; ++k) {
      const double beta = 2.0 * M_PI * (k + 0.5 * (j % 2)) / n_az;
      cloud.Add(center.x() - R * std::cos(alpha), R * std::sin(alpha) * std::cos(beta),
                R * std::sin(alpha) * std::sin(beta), ring_area / n_az);
    }
  }
  *area_m2 = 2.0 * M_PI * R * R * (1.0 - std::cos(alpha_max));
  cloud.SortIntoBlocks();
  return cloud;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

ParametricImplantParams ParametricImplantParamsFromConfig(const Config& config) {
  const std::string type = config.String("implant.type");
  if (type == "mesh") {
    throw ConfigError("implant.type = \"mesh\": the parametric builder needs a parametric family");
  }
  ParametricImplantParams p;
  for (const NumberKey& k : NumberKeys()) k.member(p) = config.Number(k.path);
  for (const IntegerKey& k : IntegerKeys()) {
    const double v = config.Number(k.path);
    if (v != std::floor(v)) {
      throw ConfigError(k.path + " = " + std::to_string(v) + ": must be an integer");
    }
    k.member(p) = static_cast<int>(v);
  }
  for (const std::string& name : config.Children("implant.cam_post")) {
    const std::string prefix = "implant.cam_post." + name + ".";
    CamPostParams cp;
    cp.name = name;
    for (const auto& k : kCamPostKeys) cp.*k.field = config.Number(prefix + k.leaf);
    const std::string face = config.String(prefix + kCamPostFaceKey);
    if (face != "posterior" && face != "anterior") {
      config.Problem(prefix + kCamPostFaceKey, "must be \"posterior\" or \"anterior\"");
    }
    cp.anterior_face = face == "anterior";
    p.cam_posts.push_back(cp);
  }
  if (config.Has("implant.hinge.housing")) {
    p.has_hinge = true;
    for (const auto& k : kHingeKeys) {
      p.hinge.*k.field = config.Number(std::string("implant.hinge.") + k.leaf);
    }
    const double degree = config.Number("implant.hinge.fit_degree");
    if (degree != std::floor(degree))
      config.Problem("implant.hinge.fit_degree", "must be an integer");
    p.hinge.fit_degree = static_cast<int>(degree);
    p.hinge.housing = config.String("implant.hinge.housing");
    if (p.hinge.housing != "ring" && p.hinge.housing != "slot") {
      config.Problem("implant.hinge.housing", "must be \"ring\" or \"slot\"");
    }
  }
  return p;
}

std::vector<std::string> ParametricImplantParamKeys(const Config& config) {
  std::vector<std::string> keys = {"implant.type"};
  if (config.Has("implant.base")) keys.push_back("implant.base");
  for (const NumberKey& k : NumberKeys()) keys.push_back(k.path);
  for (const IntegerKey& k : IntegerKeys()) keys.push_back(k.path);
  for (const std::string& name : config.Children("implant.cam_post")) {
    const std::string prefix = "implant.cam_post." + name + ".";
    for (const auto& k : kCamPostKeys) keys.push_back(prefix + k.leaf);
    keys.push_back(prefix + kCamPostFaceKey);
  }
  if (config.Has("implant.hinge.housing")) {
    for (const auto& k : kHingeKeys) keys.push_back(std::string("implant.hinge.") + k.leaf);
    keys.push_back("implant.hinge.fit_degree");
    keys.push_back("implant.hinge.housing");
  }
  return keys;
}

std::vector<Articulation> BuildHinge(const HingeParams& p, const Eigen::Vector3d& c,
                                     int housing_body) {
  const double r = p.pin_radius_mm * kMetresPerMm, w = p.pin_width_mm * kMetresPerMm;
  const double clearance = p.clearance_mm * kMetresPerMm;
  if (p.pin_point_spacing_mm > 0.5 * std::min(p.pin_radius_mm, p.pin_width_mm)) {
    Refuse("implant.hinge.pin_point_spacing_mm must be at most half the pin's radius and width");
  }
  const PointCloud pin = CylinderCloud(p.pin_ap_mm * kMetresPerMm, p.pin_si_mm * kMetresPerMm, r, w,
                                       p.pin_point_spacing_mm * kMetresPerMm);
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY();
  struct Patch {
    const char* name;
    Eigen::Vector3d u, h;  // in the housing body
  };
  std::vector<Articulation> out;
  auto add = [&](const char* name, const Eigen::Vector3d& u, const Eigen::Vector3d& h,
                 const Eigen::Vector3d& origin, PolynomialSurface surface, SurfaceFitReport fit) {
    Articulation a;
    a.name = std::string("hinge_") + name;
    a.role = ContactRole::kHinge;
    a.cloud_body = kFemur;
    a.surface_body = housing_body;
    a.cloud = pin;
    a.surface = std::move(surface);
    a.surface.R_BS = FaceFrame(u, h);
    a.surface.p_BoSo_B = origin;
    a.fit = fit;
    a.layer_thickness_m = p.housing_thickness_mm * kMetresPerMm;
    out.push_back(std::move(a));
  };
  ConvexHull hull;
  if (p.housing == "ring") {
    // Four quarters of the bore, h towards its centre: P = -sqrt(R^2 - u^2).
    const double R = r + clearance, half = R * std::sin(50.0 * kRadPerDeg);
    hull.u = {-half, half, half, -half};
    hull.v = {-0.5 * w, -0.5 * w, 0.5 * w, 0.5 * w};
    hull.UpdateEdges();
    SurfaceFitReport fit;
    const PolynomialSurface quarter = FitSurface(
        PolynomialSurface::Chart::kCartesian, c, hull, p.fit_degree,
        [R](double u, double) { return -std::sqrt(R * R - u * u); }, 41, 9, &fit);
    if (fit.max_residual_m > 0.1 * clearance) {
      Refuse("the ring's fit misses its circle by " + Mm(fit.max_residual_m) +
             ", more than a tenth of implant.hinge.clearance_mm; raise implant.hinge.fit_degree");
    }
    const Patch patches[4] = {
        {"anterior", Y, -X}, {"posterior", Y, X}, {"superior", X, -Y}, {"inferior", X, Y}};
    for (const Patch& q : patches) add(q.name, q.u, q.h, c, quarter, fit);
  } else {
    // Two flat walls `clearance` beyond the axle, anterior and posterior, tall in SI, as wide
    // as the pin body.
    const double half = 0.5 * p.housing_height_mm * kMetresPerMm;
    const double half_width = 0.5 * p.post_width_mm * kMetresPerMm;
    const double half_depth = 0.5 * p.post_depth_mm * kMetresPerMm;
    auto flat = [](double u, double v) {
      PolynomialSurface s;
      s.chart = PolynomialSurface::Chart::kCartesian;
      s.degree = 0;
      s.coefficients = {0.0};
      s.hull.u = {-u, u, u, -u};
      s.hull.v = {-v, -v, v, v};
      s.hull.UpdateEdges();
      s.UpdateBounds();
      return s;
    };
    const double gap = r + clearance;
    add("anterior", Y, -X, c + gap * X, flat(half, half_width), {});
    add("posterior", Y, X, c - gap * X, flat(half, half_width), {});
    // The pin body's sides against the femoral box's walls: discs about the axle, in F, large
    // enough to cover the sides whatever the flexion.
    const Eigen::Vector3d Z = Eigen::Vector3d::UnitZ();
    const double box = half_width + p.box_clearance_mm * kMetresPerMm;
    const double disc = std::hypot(half, half_depth) + 1.0 * kMetresPerMm;
    const double spacing = p.pin_point_spacing_mm * kMetresPerMm;
    const int rings = std::max(1, static_cast<int>(std::ceil(disc / spacing)));
    for (const double side : {1.0, -1.0}) {
      PointCloud wall;
      for (int i = 0; i < rings; ++i) {
        const double r0 = disc * i / rings, r1 = disc * (i + 1) / rings, rm = 0.5 * (r0 + r1);
        const int n = std::max(6, static_cast<int>(std::ceil(2.0 * M_PI * rm / spacing)));
        const double cell = M_PI * (r1 * r1 - r0 * r0) / n;
        for (int k = 0; k < n; ++k) {
          const double a = 2.0 * M_PI * (k + 0.5 * (i % 2)) / n;
          wall.Add(p.pin_ap_mm * kMetresPerMm + rm * std::cos(a),
                   p.pin_si_mm * kMetresPerMm + rm * std::sin(a), side * box, cell);
        }
      }
      wall.SortIntoBlocks();
      add(side > 0 ? "lateral" : "medial", Y, side * Z, c + side * half_width * Z,
          flat(half, half_depth), {});
      out.back().cloud = std::move(wall);
    }
  }
  return out;
}

Articulation BuildCamPost(const CamPostParams& p) {
  const std::string key = "implant.cam_post." + p.name + ".";
  const double r = p.cam_radius_mm * kMetresPerMm, w = p.cam_width_mm * kMetresPerMm;
  const double spacing = p.cam_point_spacing_mm * kMetresPerMm;
  if (p.cam_point_spacing_mm > 0.5 * std::min(p.cam_radius_mm, p.cam_width_mm)) {
    Refuse(key + "cam_point_spacing_mm = " + Mm(spacing) +
           " must be at most half the cam's radius and width");
  }
  Articulation a;
  a.name = CamPostChannel(p.name);
  a.role = ContactRole::kCamPost;
  a.cloud_body = kFemur;
  a.surface_body = kInsert;
  a.cloud = CylinderCloud(p.cam_ap_mm * kMetresPerMm, p.cam_si_mm * kMetresPerMm, r, w, spacing);
  a.layer_thickness_m = p.post_thickness_mm * kMetresPerMm;
  // The post's face: h out of the post, u superior, v = u x h.
  const double sign = p.anterior_face ? 1.0 : -1.0;  // h along sign * X of I
  PolynomialSurface& s = a.surface;
  s.chart = PolynomialSurface::Chart::kCartesian;
  s.R_BS = FaceFrame(Eigen::Vector3d::UnitY(), sign * Eigen::Vector3d::UnitX());
  s.p_BoSo_B = Eigen::Vector3d(p.post_ap_mm, p.post_base_si_mm, 0.0) * kMetresPerMm;
  s.degree = 2;
  s.coefficients.assign(PolynomialSurface::NumCoefficients(2), 0.0);
  s.coefficients[PolynomialSurface::Index(1, 0)] = -std::tan(p.post_tilt_deg * kRadPerDeg);
  s.coefficients[PolynomialSurface::Index(0, 2)] = -0.5 / (p.post_face_radius_mm * kMetresPerMm);
  const double height = p.post_height_mm * kMetresPerMm,
               half_width = 0.5 * p.post_width_mm * kMetresPerMm;
  s.hull.u = {0.0, height, height, 0.0};
  s.hull.v = {-half_width, -half_width, half_width, half_width};
  s.hull.UpdateEdges();
  s.UpdateBounds();
  return a;
}

ImplantGeometry BuildParametricImplant(const ParametricImplantParams& params) {
  const ParametricFemurParams& f = params.femur;
  if (f.distal_radius_mm < f.posterior_radius_mm) {
    Refuse(
        "implant.femur.distal_radius_mm must be at least implant.femur.posterior_radius_mm (a "
        "J-curve, or equal: a single radius)");
  }
  if (f.transition_angle_deg >= f.arc_end_deg) {
    Refuse("implant.femur.transition_angle_deg must lie below implant.femur.arc_end_deg");
  }
  const double psi = f.coronal_half_angle_deg * kRadPerDeg;
  if (f.posterior_radius_mm - f.coronal_radius_mm * (1.0 - std::cos(psi)) <= 0.0) {
    Refuse(
        "implant.femur.coronal_half_angle_deg is too wide for coronal_radius_mm and "
        "posterior_radius_mm (the condyle surface folds over)");
  }
  const double half_sep = 0.5 * f.condylar_separation_mm * kMetresPerMm;
  ImplantGeometry g;
  g.articulations = StandardArticulations();
  Articulation& lateral = g.Of(ContactRole::kTibiofemoralLateral);
  Articulation& medial = g.Of(ContactRole::kTibiofemoralMedial);
  Articulation& pf = g.Of(ContactRole::kPatellofemoral);
  lateral.cloud = BuildCondyle(f, +half_sep, &g.femur_condyle_area_m2);
  medial.cloud = BuildCondyle(f, -half_sep, &g.femur_condyle_area_m2);
  const double Rd = f.distal_radius_mm * kMetresPerMm, Rp = f.posterior_radius_mm * kMetresPerMm;
  const double tt = f.transition_angle_deg * kRadPerDeg;
  const Eigen::Vector2d low((Rd - Rp) * std::sin(tt), (Rd - Rp) * std::cos(tt) - Rd);
  g.lateral_low_point_F = Eigen::Vector3d(low.x(), low.y(), +half_sep);
  g.medial_low_point_F = Eigen::Vector3d(low.x(), low.y(), -half_sep);

  const ParametricInsertParams& ins = params.insert;
  g.insert_thickness_m = ins.thickness_mm * kMetresPerMm;
  lateral.surface = BuildPlateau(ins, ins.lateral, "lateral", +half_sep, f, &lateral.fit);
  medial.surface = BuildPlateau(ins, ins.medial, "medial", -half_sep, f, &medial.fit);
  g.lateral_dwell_point_I = lateral.surface.p_BoSo_B;
  g.medial_dwell_point_I = medial.surface.p_BoSo_B;

  pf.surface = BuildTrochlea(params.trochlea, &pf.fit);
  pf.cloud = BuildDome(params.patella, &g.patella_dome_area_m2);
  g.patella_thickness_m = params.patella.thickness_mm * kMetresPerMm;
  g.patella_reference_si_m = params.patella.reference_si_mm * kMetresPerMm;
  for (const CamPostParams& cp : params.cam_posts) {
    g.articulations.push_back(BuildCamPost(cp));
  }
  if (params.has_hinge) {
    // The housing is centred on the axle where the femur sits on the plateaus at extension.
    const Eigen::Vector3d pin_I =
        ReferencePosesOf(g).p_IoFo_I +
        Eigen::Vector3d(params.hinge.pin_ap_mm, params.hinge.pin_si_mm, 0.0) * kMetresPerMm;
    // The ring turns with the insert; the slot with the hinge pin body, whose frame at zero
    // rotation is the tray's, the insert's at zero bearing rotation (docs/frames.md).
    const int housing_body = params.hinge.housing == "ring" ? kInsert : kPin;
    for (Articulation& a : BuildHinge(params.hinge, pin_I, housing_body)) {
      g.articulations.push_back(std::move(a));
    }
  }
  return g;
}

}  // namespace genu
