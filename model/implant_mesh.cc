#include "model/implant_mesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "model/mesh_steps.h"
#include "model/surface_fit.h"

namespace genu {
namespace {

using namespace mesh_detail;

MeshFileKey FileKey(const Config& c, const std::string& key, bool required) {
  MeshFileKey f;
  f.key = key;
  f.value = c.String(key);
  f.source = c.entries().at(key).source;
  if (f.value.empty()) {
    if (required) {
      throw ConfigError(f.source + ": " + key +
                        " = \"\": must name an STL file (implant.type = \"mesh\")");
    }
    return f;
  }
  std::filesystem::path path(f.value);
  const bool from_file = f.source != "--set" && !Config::IsEmbeddedSource(f.source);
  if (path.is_relative() && from_file) {
    path = std::filesystem::path(f.source).parent_path() / path;
  }
  f.path = path.lexically_normal().string();
  return f;
}

}  // namespace

std::string MeshFileKey::Describe() const {
  std::string s = source + ": " + key + " = \"" + value + "\"";
  if (path != value) s += " (" + path + ")";
  return s;
}

Eigen::Matrix3d ParseFileAxes(const std::string& text) {
  std::istringstream in(text);
  std::string word;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  int row = 0;
  const std::string rule =
      "expected three signed file axes for genu's X, Y, Z, e.g. \"+x +y +z\" or \"-x +y -z\", "
      "forming a right-handed frame";
  while (in >> word) {
    if (row == 3 || word.size() != 2 || (word[0] != '+' && word[0] != '-') || word[1] < 'x' ||
        word[1] > 'z') {
      throw std::invalid_argument(rule);
    }
    A(row++, word[1] - 'x') = word[0] == '+' ? 1.0 : -1.0;
  }
  if (row != 3 || std::abs(A.determinant() - 1.0) > 1e-12) throw std::invalid_argument(rule);
  return A;
}

MeshImplantParams MeshImplantParamsFromConfig(const Config& c) {
  const std::string type = c.String("implant.type");
  if (type != "mesh") {
    throw ConfigError("implant.type = \"" + type + "\": the mesh builder needs \"mesh\"");
  }
  MeshImplantParams p;
  p.family = c.String("implant.family");
  std::vector<std::string> families = Config::TemplateTypes("implant");
  families.erase(std::remove(families.begin(), families.end(), "mesh"), families.end());
  if (std::find(families.begin(), families.end(), p.family) == families.end()) {
    std::string valid;
    for (const std::string& f : families) valid += (valid.empty() ? "" : ", ") + f;
    throw ConfigError(c.entries().at("implant.family").source + ": implant.family = \"" + p.family +
                      "\": not a parametric family (valid: " + valid + ")");
  }
  const auto fail = [&c](const std::string& key, const std::string& rule) {
    throw ConfigError(c.entries().at(key).source + ": " + key + " = " + c.Text(key) + ": " + rule);
  };
  try {
    p.metres_per_unit = MetresPerUnit(c.String("implant.stl_unit"));
  } catch (const std::invalid_argument& e) {
    fail("implant.stl_unit", e.what());
  }
  try {
    p.A_GFile = ParseFileAxes(c.String("implant.file_axes"));
  } catch (const std::invalid_argument& e) {
    fail("implant.file_axes", e.what());
  }
  auto integer = [&](const std::string& key) {
    const double v = c.Number(key);
    if (v != std::floor(v)) fail(key, "must be an integer");
    return static_cast<int>(v);
  };
  p.femur_file = FileKey(c, "implant.femur.stl_file", true);
  p.femur_spacing_mm = c.Number("implant.femur.point_spacing_mm");
  p.arc_start_deg = c.Number("implant.femur.arc_start_deg");
  p.arc_end_deg = c.Number("implant.femur.arc_end_deg");
  p.facet_start_deg = c.Number("implant.femur.facet_start_deg");
  p.facet_end_deg = c.Number("implant.femur.facet_end_deg", p.facet_start_deg + 10.0, 150.0);
  p.lateral_file = FileKey(c, "implant.insert.lateral_stl_file", true);
  p.medial_file = FileKey(c, "implant.insert.medial_stl_file", true);
  p.base_file = FileKey(c, "implant.insert.base_stl_file", false);
  p.insert_fit_height_mm = c.Number("implant.insert.fit_height_mm");
  p.insert_fit_degree = integer("implant.insert.fit_degree");
  p.insert_fit_tolerance_mm = c.Number("implant.insert.fit_tolerance_mm");
  p.insert_fit_max_residual_mm = c.Number("implant.insert.fit_max_residual_mm");
  p.trochlea_axis_ap_mm = c.Number("implant.trochlea.axis_ap_mm");
  p.trochlea_axis_si_mm = c.Number("implant.trochlea.axis_si_mm");
  p.trochlea_angle_start_deg = c.Number("implant.trochlea.angle_start_deg");
  p.trochlea_angle_end_deg = c.Number("implant.trochlea.angle_end_deg");
  p.trochlea_half_width_mm = c.Number("implant.trochlea.half_width_mm");
  p.trochlea_max_slope_deg = c.Number("implant.trochlea.max_slope_deg");
  p.trochlea_fit_degree = integer("implant.trochlea.fit_degree");
  p.trochlea_fit_tolerance_mm = c.Number("implant.trochlea.fit_tolerance_mm");
  p.trochlea_fit_max_residual_mm = c.Number("implant.trochlea.fit_max_residual_mm");
  p.patella_file = FileKey(c, "implant.patella.stl_file", true);
  p.patella_spacing_mm = c.Number("implant.patella.point_spacing_mm");
  p.patella_reference_si_mm = c.Number("implant.patella.reference_si_mm");
  for (const std::string& name : c.Children("implant.cam_post")) {
    const std::string k = "implant.cam_post." + name + ".";
    MeshImplantParams::CamPost cp;
    cp.name = name;
    cp.cam_file = FileKey(c, k + "cam_stl_file", false);
    cp.post_file = FileKey(c, k + "post_stl_file", false);
    if (cp.cam_file.empty() && cp.post_file.empty()) continue;  // the family has no such pair
    if (cp.cam_file.empty() || cp.post_file.empty()) {
      const MeshFileKey& missing = cp.cam_file.empty() ? cp.cam_file : cp.post_file;
      throw ConfigError(missing.source + ": " + missing.key +
                        " = \"\": a cam-post pair needs both its cam's and its post's file");
    }
    const std::string face = c.String(k + "post_face");
    if (face != "posterior" && face != "anterior") {
      fail(k + "post_face", "must be \"posterior\" or \"anterior\"");
    }
    cp.anterior_face = face == "anterior";
    cp.spacing_mm = c.Number(k + "point_spacing_mm");
    cp.post_thickness_mm = c.Number(k + "post_thickness_mm");
    cp.fit_degree = integer(k + "fit_degree");
    cp.fit_tolerance_mm = c.Number(k + "fit_tolerance_mm");
    cp.fit_max_residual_mm = c.Number(k + "fit_max_residual_mm");
    cp.max_slope_deg = c.Number(k + "max_slope_deg");
    p.cam_posts.push_back(cp);
  }
  return p;
}

MeshImplant BuildMeshImplant(const MeshImplantParams& p) {
  MeshImplant out;
  ImplantGeometry& g = out.geometry;
  g.articulations = StandardArticulations();
  Articulation& lateral = g.Of(ContactRole::kTibiofemoralLateral);
  Articulation& medial = g.Of(ContactRole::kTibiofemoralMedial);
  Articulation& pf = g.Of(ContactRole::kPatellofemoral);

  // Femoral component: frame from the flexion facets, then clouds and the trochlea in F.
  const TriangleMesh femur_G = ReadMesh(p.femur_file, p);
  out.femur_mesh_area_m2 = femur_G.TotalArea();
  const double spacing = p.femur_spacing_mm * kMetresPerMm;
  std::vector<Sample> fine_G = SubTriangleSamples(femur_G, 0.5 * spacing);
  OrientNormals(fine_G, -Eigen::Vector3d::UnitY());  // outward: the surface faces distally
  out.femur = FemoralFrame(p, fine_G, out);
  const Eigen::Matrix3d R_FG = out.femur.R_GX.transpose();
  std::vector<Sample> condyles[2];  // lateral, medial; in F
  std::vector<double> tu, tv, th;   // trochlea chart samples
  const Eigen::Vector3d axis_F(p.trochlea_axis_ap_mm * kMetresPerMm,
                               p.trochlea_axis_si_mm * kMetresPerMm, 0.0);
  PolynomialSurface chart;
  chart.chart = PolynomialSurface::Chart::kCylindrical;
  for (const Sample& s : fine_G) {
    const Sample f{R_FG * (s.p - out.femur.p_GoXo_G), R_FG * s.normal, s.area};
    const double phi = PosteriorAngle(f.p.x(), f.p.y());
    if (phi >= p.arc_start_deg * kRadPerDeg && phi <= p.arc_end_deg * kRadPerDeg) {
      condyles[f.p.z() > 0.0 ? 0 : 1].push_back(f);
    }
    const Eigen::Vector3d uvh = chart.Chart_S(f.p - axis_F);
    if (uvh.x() < p.trochlea_angle_start_deg * kRadPerDeg ||
        uvh.x() > p.trochlea_angle_end_deg * kRadPerDeg ||
        std::abs(uvh.y()) > p.trochlea_half_width_mm * kMetresPerMm) {
      continue;
    }
    const Eigen::Vector3d e_r(std::cos(uvh.x()), std::sin(uvh.x()), 0.0);
    if (f.normal.dot(e_r) < std::cos(p.trochlea_max_slope_deg * kRadPerDeg)) continue;
    tu.push_back(uvh.x());
    tv.push_back(uvh.y());
    th.push_back(uvh.z());
  }
  KeepOutermost(tu, tv, th);
  for (int side = 0; side < 2; ++side) {
    if (condyles[side].empty()) {
      Refuse(p.femur_file, std::string("no ") + (side == 0 ? "lateral" : "medial") +
                               " condyle samples between implant.femur.arc_start_deg and "
                               "arc_end_deg");
    }
  }
  // Binned at the cloud spacing, then the usual block structure.
  const std::vector<Sample>* sides[2] = {&condyles[0], &condyles[1]};
  PointCloud* clouds[2] = {&lateral.cloud, &medial.cloud};
  Eigen::Vector3d* lows[2] = {&g.lateral_low_point_F, &g.medial_low_point_F};
  for (int side = 0; side < 2; ++side) {
    *clouds[side] = BinnedCloud(*sides[side], spacing);
    clouds[side]->SortIntoBlocks();
    const PointCloud& c = *clouds[side];
    int low = 0;
    for (int i = 0; i < c.size(); ++i) {
      if (c.y[i] < c.y[low]) low = i;
    }
    *lows[side] = Eigen::Vector3d(c.x[low], c.y[low], c.z[low]);
  }
  g.femur_condyle_area_m2 = 0.5 * (lateral.cloud.TotalArea_m2() + medial.cloud.TotalArea_m2());
  if (tu.size() < 100) {
    Refuse(p.femur_file, "only " + std::to_string(tu.size()) +
                             " samples of the trochlear groove inside implant.trochlea's angle "
                             "and width ranges; check implant.trochlea.axis_ap_mm / axis_si_mm");
  }
  const ConvexHull trochlea_hull = HullOf(tu, tv, p.femur_file);
  pf.surface = MakeSurface(PolynomialSurface::Chart::kCylindrical, axis_F, tu, tv, th,
                           p.trochlea_fit_degree, trochlea_hull, p.femur_file, &pf.fit);
  CheckFit({&p.femur_file, "trochlea", "implant.trochlea.fit_tolerance_mm",
            "implant.trochlea.fit_max_residual_mm", p.trochlea_fit_tolerance_mm * kMetresPerMm,
            p.trochlea_fit_max_residual_mm * kMetresPerMm},
           pf.fit, p.trochlea_fit_degree, "implant.trochlea.fit_degree");

  // Insert: the tray plane and the plateaus' lowest vertices give I; then the fits in I.
  const TriangleMesh lateral_G = ReadMesh(p.lateral_file, p);
  const TriangleMesh medial_G = ReadMesh(p.medial_file, p);
  auto lowest = [](const TriangleMesh& m) {
    Eigen::Vector3d low = m.corners.front();
    for (const Eigen::Vector3d& c : m.corners) {
      if (c.y() < low.y()) low = c;
    }
    return low;
  };
  const Eigen::Vector3d mid = 0.5 * (lowest(lateral_G) + lowest(medial_G));
  Eigen::Vector3d up = Eigen::Vector3d::UnitY(), on_plane = Eigen::Vector3d::Zero();
  if (!p.base_file.empty()) TrayPlane(ReadMesh(p.base_file, p), p.base_file, &up, &on_plane);
  out.insert.R_GX.col(1) = up;
  out.insert.R_GX.col(0) = OrthogonalTo(Eigen::Vector3d::UnitX(), up);
  out.insert.R_GX.col(2) = out.insert.R_GX.col(0).cross(up);
  out.insert.p_GoXo_G = mid - (mid - on_plane).dot(up) * up;
  const TriangleMesh lateral_I = Transformed(lateral_G, out.insert);
  const TriangleMesh medial_I = Transformed(medial_G, out.insert);
  if (lowest(lateral_I).z() <= lowest(medial_I).z()) {
    Refuse(p.lateral_file, "the lateral plateau lies medial of " + p.medial_file.key +
                               " (genu's Z is lateral); check implant.file_axes");
  }
  lateral.surface =
      Plateau(lateral_I, p, p.lateral_file, "lateral", &lateral.fit, &g.lateral_dwell_point_I);
  medial.surface =
      Plateau(medial_I, p, p.medial_file, "medial", &medial.fit, &g.medial_dwell_point_I);
  g.insert_thickness_m = 0.5 * (g.lateral_dwell_point_I.y() + g.medial_dwell_point_I.y());
  if (!(g.insert_thickness_m > 0.5 * kMetresPerMm)) {
    Refuse(p.base_file.empty() ? p.lateral_file : p.base_file,
           "the plateaus' dwell points lie " + Mm(g.insert_thickness_m) +
               " above the tray plane; they must lie above it (check the base mesh or "
               "implant.file_axes)");
  }

  // Patellar button.
  const TriangleMesh button_G = ReadMesh(p.patella_file, p);
  out.patella_mesh_area_m2 = button_G.TotalArea();
  out.patella = PatellarFrame(button_G, p.patella_file);
  const TriangleMesh button_P = Transformed(button_G, out.patella);
  pf.cloud = BinnedCloud(SubTriangleSamples(button_P, 0.5 * p.patella_spacing_mm * kMetresPerMm),
                         p.patella_spacing_mm * kMetresPerMm);
  pf.cloud.SortIntoBlocks();
  g.patella_dome_area_m2 = pf.cloud.TotalArea_m2();
  double apex = 0.0;
  for (int i = 0; i < pf.cloud.size(); ++i) apex = std::min(apex, pf.cloud.x[i]);
  g.patella_thickness_m = -apex;
  if (!(g.patella_thickness_m > 0.5 * kMetresPerMm)) {
    Refuse(p.patella_file, "the dome rises only " + Mm(g.patella_thickness_m) +
                               " above its rim; expected a button");
  }
  g.patella_reference_si_m = p.patella_reference_si_mm * kMetresPerMm;

  // Cam-post pairs: the cam in F, the post's face in I.
  for (const MeshImplantParams::CamPost& cp : p.cam_posts) {
    Articulation a;
    a.name = CamPostChannel(cp.name);
    a.role = ContactRole::kCamPost;
    a.cloud_body = kFemur;
    a.surface_body = kInsert;
    const double s = cp.spacing_mm * kMetresPerMm;
    const TriangleMesh cam_F = Transformed(ReadMesh(cp.cam_file, p), out.femur);
    a.cloud = BinnedCloud(SubTriangleSamples(cam_F, 0.5 * s), s);
    a.cloud.SortIntoBlocks();
    const TriangleMesh post_I = Transformed(ReadMesh(cp.post_file, p), out.insert);
    std::vector<Sample> face = SubTriangleSamples(post_I, 0.5 * s);
    const Eigen::Vector3d out_of_post = (cp.anterior_face ? 1.0 : -1.0) * Eigen::Vector3d::UnitX();
    // The outward normals are the file's (STL winds facets counter-clockwise seen from
    // outside): a whole post has faces both ways, so no orientation can be inferred from sums.
    const double cos_max = std::cos(cp.max_slope_deg * kRadPerDeg);
    face.erase(std::remove_if(face.begin(), face.end(),
                              [&](const Sample& x) { return x.normal.dot(out_of_post) < cos_max; }),
               face.end());
    if (face.size() < 50) {
      Refuse(cp.post_file, "only " + std::to_string(face.size()) + " samples face " +
                               (cp.anterior_face ? "anteriorly" : "posteriorly") +
                               " within implant.cam_post." + cp.name + ".max_slope_deg");
    }
    const Eigen::Matrix3d R_IS = FaceFrame(Eigen::Vector3d::UnitY(), out_of_post);
    Eigen::Vector3d origin(0.0, std::numeric_limits<double>::infinity(), 0.0);
    for (const Sample& x : face) {
      origin.x() += x.p.x() / face.size();
      origin.y() = std::min(origin.y(), x.p.y());
    }
    std::vector<double> us, vs, hs;
    for (const Sample& x : face) {
      const Eigen::Vector3d q = R_IS.transpose() * (x.p - origin);
      us.push_back(q.x());
      vs.push_back(q.z());
      hs.push_back(q.y());
    }
    a.surface = MakeSurface(PolynomialSurface::Chart::kCartesian, origin, us, vs, hs, cp.fit_degree,
                            HullOf(us, vs, cp.post_file), cp.post_file, &a.fit);
    a.surface.R_BS = R_IS;
    const std::string k = "implant.cam_post." + cp.name + ".";
    CheckFit(
        {&cp.post_file, cp.name + " post face", k + "fit_tolerance_mm", k + "fit_max_residual_mm",
         cp.fit_tolerance_mm * kMetresPerMm, cp.fit_max_residual_mm * kMetresPerMm},
        a.fit, cp.fit_degree, k + "fit_degree");
    a.layer_thickness_m = cp.post_thickness_mm * kMetresPerMm;
    g.articulations.push_back(std::move(a));
  }
  return out;
}

std::string DescribeMeshImplant(const MeshImplant& m) {
  const ImplantGeometry& g = m.geometry;
  const Articulation& lateral = g.Of(ContactRole::kTibiofemoralLateral);
  const Articulation& medial = g.Of(ContactRole::kTibiofemoralMedial);
  const Articulation& pf = g.Of(ContactRole::kPatellofemoral);
  std::ostringstream s;
  auto fit = [&](const char* name, const SurfaceFitReport& r, const PolynomialSurface& surface) {
    s << "  " << name << " fit (degree " << surface.degree << "): RMS " << Mm(r.rms_residual_m, 4)
      << ", max " << Mm(r.max_residual_m, 4) << "; hull of " << surface.hull.size()
      << " vertices\n";
  };
  auto vec = [](const Eigen::Vector3d& v) {
    std::ostringstream o;
    o.precision(2);
    o << std::fixed << "(" << v.x() / kMetresPerMm << ", " << v.y() / kMetresPerMm << ", "
      << v.z() / kMetresPerMm << ") mm";
    return o.str();
  };
  fit("lateral plateau", lateral.fit, lateral.surface);
  fit("medial plateau", medial.fit, medial.surface);
  fit("trochlea", pf.fit, pf.surface);
  s << "  femoral frame origin " << vec(m.femur.p_GoXo_G)
    << " in the file (genu axes); facet radii " << Mm(m.lateral_facet_radius_m, 2) << " lateral, "
    << Mm(m.medial_facet_radius_m, 2) << " medial\n";
  s << "  condyle clouds " << lateral.cloud.size() << " + " << medial.cloud.size()
    << " points; low points " << vec(g.lateral_low_point_F) << ", " << vec(g.medial_low_point_F)
    << " in F\n";
  s << "  insert frame origin " << vec(m.insert.p_GoXo_G) << "; dwell points "
    << vec(g.lateral_dwell_point_I) << ", " << vec(g.medial_dwell_point_I) << " in I; thickness "
    << Mm(g.insert_thickness_m, 2) << "\n";
  s << "  patella frame origin " << vec(m.patella.p_GoXo_G) << "; dome " << pf.cloud.size()
    << " points, thickness " << Mm(g.patella_thickness_m, 2) << "\n";
  return s.str();
}

}  // namespace genu
