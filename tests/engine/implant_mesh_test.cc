#include "model/implant_mesh.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "engine/contact.h"
#include "model/implant_parametric.h"
#include "model/model_builder.h"
#include "model/stl.h"
#include "tests/shared_data.h"

namespace genu {
namespace {

constexpr double kMm = 1e-3, kDeg = M_PI / 180.0;

// ---------------------------------------------------------------------------------------------
// A synthetic implant with known frames, written as the Grand Challenge writes its files
// (+X posterior, +Y superior, +Z medial, millimetres here), so that file_axes = "-x +y -z".
//
//   femur: single-radius toroidal condyles, sagittal radius 20 mm about the origin of F,
//          coronal radius 25 mm, at z = +-22 mm; a trochlear groove r = 25 + z^2 / 80 mm about
//          the ML axis through (5, 10) mm; F's origin sits at (-12, -11, 0) mm in genu axes.
//   insert: paraboloid dishes 8 mm above a flat base at y = 0, lowest at (0, 8, +-22) mm.
//   patella: spherical cap of radius 22 mm and base diameter 35 mm, rim on x = 0 of P, whose
//          origin sits at (40, 11, 1) mm.

using Surface = std::function<Eigen::Vector3d(double, double)>;

// Triangulates p(a, b) on an n x m grid, each triangle wound along the outward normal.
void AddGrid(TriangleMesh& mesh, const Surface& p, const Surface& outward, double a0, double a1,
             int n, double b0, double b1, int m) {
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      const double a[2] = {a0 + (a1 - a0) * i / n, a0 + (a1 - a0) * (i + 1) / n};
      const double b[2] = {b0 + (b1 - b0) * j / m, b0 + (b1 - b0) * (j + 1) / m};
      const Eigen::Vector3d c00 = p(a[0], b[0]), c10 = p(a[1], b[0]), c01 = p(a[0], b[1]),
                            c11 = p(a[1], b[1]);
      const Eigen::Vector3d n_out = outward(0.5 * (a[0] + a[1]), 0.5 * (b[0] + b[1]));
      for (const auto& tri : {std::array{c00, c10, c11}, std::array{c00, c11, c01}}) {
        const bool flip = (tri[1] - tri[0]).cross(tri[2] - tri[0]).dot(n_out) < 0.0;
        mesh.corners.push_back(tri[0]);
        mesh.corners.push_back(flip ? tri[2] : tri[1]);
        mesh.corners.push_back(flip ? tri[1] : tri[2]);
      }
    }
  }
}

const Eigen::Vector3d kFemurOrigin_G(-12 * kMm, -11 * kMm, 0.0);
const Eigen::Vector3d kPatellaOrigin_G(40 * kMm, 11 * kMm, 1 * kMm);
constexpr double kCapRadius = 22 * kMm, kCapHalfBase = 17.5 * kMm;

TriangleMesh SyntheticFemur_F() {
  TriangleMesh mesh;
  const double R = 20 * kMm, Rc = 25 * kMm;
  for (double zc : {22 * kMm, -22 * kMm}) {
    auto p = [=](double phi, double psi) {
      const Eigen::Vector3d u(-std::sin(phi), -std::cos(phi), 0.0);
      return Eigen::Vector3d((R - Rc * (1 - std::cos(psi))) * u + Eigen::Vector3d(0, 0, zc) +
                             Eigen::Vector3d(0, 0, Rc * std::sin(psi)));
    };
    auto n = [](double phi, double psi) {
      return Eigen::Vector3d(-std::sin(phi) * std::cos(psi), -std::cos(phi) * std::cos(psi),
                             std::sin(psi));
    };
    AddGrid(mesh, p, n, -30 * kDeg, 150 * kDeg, 120, -30 * kDeg, 30 * kDeg, 24);
  }
  const Eigen::Vector3d axis(5 * kMm, 10 * kMm, 0.0);
  auto p = [=](double theta, double z) {
    const double r = 25 * kMm + z * z / (80 * kMm);
    return Eigen::Vector3d(axis + Eigen::Vector3d(r * std::cos(theta), r * std::sin(theta), z));
  };
  auto n = [](double theta, double) {
    return Eigen::Vector3d(std::cos(theta), std::sin(theta), 0.0);
  };
  AddGrid(mesh, p, n, -80 * kDeg, 30 * kDeg, 90, -15 * kMm, 15 * kMm, 30);
  return mesh;
}

TriangleMesh SyntheticPlateau_I(double zc) {
  TriangleMesh mesh;
  auto p = [=](double x, double dz) {
    return Eigen::Vector3d(x, 8 * kMm + x * x / (2 * 70 * kMm) + dz * dz / (2 * 35 * kMm), zc + dz);
  };
  auto n = [](double, double) { return Eigen::Vector3d::UnitY(); };
  AddGrid(mesh, p, n, -20 * kMm, 20 * kMm, 40, -14 * kMm, 14 * kMm, 28);
  return mesh;
}

TriangleMesh SyntheticBase_I() {
  TriangleMesh mesh;
  auto p = [](double x, double z) { return Eigen::Vector3d(x, 0.0, z); };
  auto n = [](double, double) { return Eigen::Vector3d(0, -1, 0); };
  AddGrid(mesh, p, n, -25 * kMm, 25 * kMm, 2, -38 * kMm, 38 * kMm, 2);
  return mesh;
}

TriangleMesh SyntheticButton_P() {
  TriangleMesh mesh;
  const double alpha_max = std::asin(kCapHalfBase / kCapRadius);
  const double cx = std::sqrt(kCapRadius * kCapRadius - kCapHalfBase * kCapHalfBase);
  auto n = [](double alpha, double beta) {
    return Eigen::Vector3d(-std::cos(alpha), std::sin(alpha) * std::cos(beta),
                           std::sin(alpha) * std::sin(beta));
  };
  auto p = [=](double alpha, double beta) {
    return Eigen::Vector3d(Eigen::Vector3d(cx, 0, 0) + kCapRadius * n(alpha, beta));
  };
  AddGrid(mesh, p, n, 0.0, alpha_max, 30, 0.0, 2 * M_PI, 90);
  return mesh;
}

// The PS's cam-post as meshes, the parametric defaults' shapes (model/implant_parametric.h,
// CamPostParams): a cylinder of radius 7 mm and width 16 mm about the ML axis through
// (-12, -6) mm of F; a post whose posterior face is the plane x = 2 mm from y = 8 to 26 mm,
// 16 mm wide, with its top and anterior faces (which the face's normal filter must leave out).
TriangleMesh SyntheticCam_F() {
  TriangleMesh mesh;
  auto p = [](double th, double z) {
    return Eigen::Vector3d(-12 * kMm + 7 * kMm * std::cos(th), -6 * kMm + 7 * kMm * std::sin(th),
                           z);
  };
  auto n = [](double th, double) { return Eigen::Vector3d(std::cos(th), std::sin(th), 0.0); };
  AddGrid(mesh, p, n, 0.0, 2 * M_PI, 120, -8 * kMm, 8 * kMm, 16);
  return mesh;
}

TriangleMesh SyntheticPost_I() {
  TriangleMesh mesh;
  auto back = [](double y, double z) { return Eigen::Vector3d(2 * kMm, y, z); };
  AddGrid(
      mesh, back, [](double, double) { return Eigen::Vector3d(-1, 0, 0); }, 8 * kMm, 26 * kMm, 18,
      -8 * kMm, 8 * kMm, 16);
  auto top = [](double x, double z) { return Eigen::Vector3d(x, 26 * kMm, z); };
  AddGrid(
      mesh, top, [](double, double) { return Eigen::Vector3d(0, 1, 0); }, 2 * kMm, 14 * kMm, 12,
      -8 * kMm, 8 * kMm, 16);
  auto front = [](double y, double z) { return Eigen::Vector3d(14 * kMm, y, z); };
  AddGrid(
      mesh, front, [](double, double) { return Eigen::Vector3d(1, 0, 0); }, 8 * kMm, 26 * kMm, 18,
      -8 * kMm, 8 * kMm, 16);
  return mesh;
}

// Into the file: genu axes -> (+X posterior, +Z medial), metres -> millimetres.
std::string WriteFile(const std::string& dir, const std::string& name, TriangleMesh mesh,
                      const Eigen::Vector3d& offset_G) {
  for (Eigen::Vector3d& c : mesh.corners) {
    const Eigen::Vector3d g = c + offset_G;
    c = Eigen::Vector3d(-g.x(), g.y(), -g.z()) / kMm;
  }
  const std::string path = dir + "/" + name;
  WriteBinaryStl(path, mesh);
  return path;
}

// The synthetic files in one temporary directory per process (ctest runs the cases of this
// file as concurrent processes), written once.
const std::string& SyntheticDir() {
  static const std::string dir = [] {
    const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                    ("genu_mesh_implant_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    WriteFile(d, "femur.stl", SyntheticFemur_F(), kFemurOrigin_G);
    WriteFile(d, "lateral.stl", SyntheticPlateau_I(22 * kMm), zero);
    WriteFile(d, "medial.stl", SyntheticPlateau_I(-22 * kMm), zero);
    WriteFile(d, "base.stl", SyntheticBase_I(), zero);
    WriteFile(d, "button.stl", SyntheticButton_P(), kPatellaOrigin_G);
    WriteFile(d, "cam.stl", SyntheticCam_F(), kFemurOrigin_G);
    WriteFile(d, "post.stl", SyntheticPost_I(), zero);
    return d.string();
  }();
  return dir;
}

// The implant section of a configuration file that uses the synthetic files by relative names.
std::string SyntheticImplantToml() {
  return "[implant]\ntype = \"mesh\"\nstl_unit = \"mm\"\nfile_axes = \"-x +y -z\"\n"
         "[implant.femur]\nstl_file = \"femur.stl\"\n"
         "[implant.insert]\nlateral_stl_file = \"lateral.stl\"\nmedial_stl_file = \"medial.stl\"\n"
         "base_stl_file = \"base.stl\"\n"
         "[implant.trochlea]\naxis_ap_mm = 5.0\naxis_si_mm = 10.0\nangle_start_deg = -80.0\n"
         "angle_end_deg = 30.0\nhalf_width_mm = 8.0\n"
         "[implant.patella]\nstl_file = \"button.stl\"\n";
}

// The defaults with a configuration file (in the synthetic directory) layered on, then
// --set assignments.
Config SyntheticConfig(const std::vector<std::string>& sets = {}) {
  const std::string path = SyntheticDir() + "/implant.toml";
  std::ofstream(path) << SyntheticImplantToml();
  Config c = Config::Defaults();
  c.MergeFile(path);
  for (const std::string& s : sets) c.Set(s);
  return c;
}

const MeshImplant& Synthetic() {
  static const MeshImplant m = BuildMeshImplant(MeshImplantParamsFromConfig(SyntheticConfig()));
  return m;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ImplantMesh, RelativePathsResolveAgainstTheConfigFilesDirectory) {
  const MeshImplantParams p = MeshImplantParamsFromConfig(SyntheticConfig());
  EXPECT_EQ(p.femur_file.path, SyntheticDir() + "/femur.stl");
  EXPECT_EQ(p.femur_file.source, SyntheticDir() + "/implant.toml");
  EXPECT_EQ(p.patella_file.path, SyntheticDir() + "/button.stl");
  EXPECT_DOUBLE_EQ(p.metres_per_unit, 1e-3);
}

TEST(ImplantMesh, FemoralFrameIsTheCentreOfTheFlexionFacetsAndTheCondyleAxis) {
  const MeshImplant& m = Synthetic();
  EXPECT_LT((m.femur.p_GoXo_G - kFemurOrigin_G).norm(), 0.02 * kMm) << m.femur.p_GoXo_G / kMm;
  EXPECT_LT((m.femur.R_GX - Eigen::Matrix3d::Identity()).norm(), 1e-4);
  // Area-weighted mean distance from the centre over the facet's coronal arc |psi| <= a = 30
  // deg, with rho = R - Rc (1 - cos psi) and dA ~ rho dpsi: int rho^2 / int rho = 18.93 mm.
  const double a = M_PI / 6, R = 20, Rc = 25;
  const double int_rho = 2 * a * (R - Rc) + 2 * Rc * std::sin(a);
  const double int_rho2 = 2 * a * (R - Rc) * (R - Rc) + 4 * (R - Rc) * Rc * std::sin(a) +
                          Rc * Rc * (a + 0.5 * std::sin(2 * a));
  const double mean_radius = int_rho2 / int_rho * kMm;
  EXPECT_NEAR(m.lateral_facet_radius_m, mean_radius, 0.01 * kMm);
  EXPECT_NEAR(m.medial_facet_radius_m, mean_radius, 0.01 * kMm);
  // Low points: the crest's distal point (0, -20, +-22) mm, within a cloud spacing.
  EXPECT_LT((m.geometry.lateral_low_point_F - Eigen::Vector3d(0, -20, 22) * kMm).norm(),
            0.75 * kMm);
  EXPECT_LT((m.geometry.medial_low_point_F - Eigen::Vector3d(0, -20, -22) * kMm).norm(),
            0.75 * kMm);
  EXPECT_NEAR(m.geometry.lateral_low_point_F.y(), -20 * kMm, 0.01 * kMm);
}

TEST(ImplantMesh, InsertFrameSitsOnTheTrayPlaneUnderTheDwellPoints) {
  const MeshImplant& m = Synthetic();
  EXPECT_LT(m.insert.p_GoXo_G.norm(), 1e-9);
  EXPECT_LT((m.insert.R_GX - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((m.geometry.lateral_dwell_point_I - Eigen::Vector3d(0, 8, 22) * kMm).norm(), 0.1 * kMm);
  EXPECT_LT((m.geometry.medial_dwell_point_I - Eigen::Vector3d(0, 8, -22) * kMm).norm(), 0.1 * kMm);
  EXPECT_NEAR(m.geometry.insert_thickness_m, 8 * kMm, 0.005 * kMm);  // dwell on a 0.1 mm grid
  // The paraboloid is a polynomial of degree 2: the fit reproduces the mesh to its faceting.
  EXPECT_LT(m.geometry.Of(ContactRole::kTibiofemoralLateral).fit.rms_residual_m, 0.002 * kMm);
  EXPECT_LT(m.geometry.Of(ContactRole::kTibiofemoralMedial).fit.max_residual_m, 0.01 * kMm);
}

TEST(ImplantMesh, TrochleaFitFollowsTheGroove) {
  const MeshImplant& m = Synthetic();
  const PolynomialSurface& s = m.geometry.Of(ContactRole::kPatellofemoral).surface;
  EXPECT_LT(m.geometry.Of(ContactRole::kPatellofemoral).fit.rms_residual_m, 0.01 * kMm);
  for (double theta : {-60.0, -20.0, 0.0, 20.0}) {
    for (double z : {-7.0, 0.0, 7.0}) {
      EXPECT_NEAR(s.Height(theta * kDeg, z * kMm), (25 + z * z / 80) * kMm, 0.02 * kMm)
          << theta << " " << z;
    }
  }
}

TEST(ImplantMesh, PatellarFrameIsTheRimCentreWithXOutOfTheBone) {
  const MeshImplant& m = Synthetic();
  EXPECT_LT((m.patella.p_GoXo_G - kPatellaOrigin_G).norm(), 1e-6);
  EXPECT_LT((m.patella.R_GX - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  const double cap_height =
      kCapRadius - std::sqrt(kCapRadius * kCapRadius - kCapHalfBase * kCapHalfBase);
  EXPECT_NEAR(m.geometry.patella_thickness_m, cap_height, 0.01 * kMm);
}

TEST(ImplantMesh, CloudAreasSumToTheSampledMeshArea) {
  const MeshImplant& m = Synthetic();
  EXPECT_NEAR(m.geometry.Of(ContactRole::kPatellofemoral).cloud.TotalArea_m2(),
              m.patella_mesh_area_m2, 1e-12 * m.patella_mesh_area_m2);
  // Spacing: about one point per spacing^2 of area (binning of a curved surface adds some).
  const double per_point = m.geometry.Of(ContactRole::kPatellofemoral).cloud.TotalArea_m2() /
                           m.geometry.Of(ContactRole::kPatellofemoral).cloud.size();
  EXPECT_GT(per_point, 0.4 * 0.4 * kMm * kMm * 0.4);
  EXPECT_LT(per_point, 0.4 * 0.4 * kMm * kMm * 1.01);
}

// Lateral condyle pressed 0.3 mm into its plateau (the bodies' frames aligned): the elastic
// foundation's force against the closed form, and its change when the cloud spacing halves.
TEST(ImplantMesh, CondyleForceMatchesTheClosedFormAndConvergesWithTheSpacing) {
  const MeshImplant fine = BuildMeshImplant(
      MeshImplantParamsFromConfig(SyntheticConfig({"implant.femur.point_spacing_mm=0.375"})));
  const double depth = 0.3 * kMm, thickness = 8 * kMm;
  const ContactMaterial material = ContactMaterial::FromLayer(463e6, 0.46, thickness, 0.0);
  // Touching: the low point (0, -20, 22) mm of F over the dwell point (0, 8, 22) mm of I.
  const Eigen::Vector3d p_IoFo_I(0.0, 28 * kMm - depth, 0.0);
  auto force = [&](const MeshImplant& m) {
    ContactScratch scratch(m.geometry.Of(ContactRole::kTibiofemoralLateral).cloud);
    return EvaluateContact(m.geometry.Of(ContactRole::kTibiofemoralLateral).cloud,
                           m.geometry.Of(ContactRole::kTibiofemoralLateral).surface, material,
                           Eigen::Matrix3d::Identity(), p_IoFo_I, Eigen::Vector3d::Zero(),
                           Eigen::Vector3d::Zero(), scratch)
        .normal_force_N;
  };
  // The gap between the torus (sagittal 20 mm, coronal 25 mm) and the paraboloid (70 mm, 35 mm)
  // is x^2 / 2 Rx + z^2 / 2 Rz with 1/Rx = 1/20 - 1/70, 1/Rz = 1/25 - 1/35 (per mm); the
  // foundation's force over the overlap is K pi depth^2 sqrt(Rx Rz).
  const double Rx = 1.0 / (1.0 / 20 - 1.0 / 70) * kMm, Rz = 1.0 / (1.0 / 25 - 1.0 / 35) * kMm;
  const double expected =
      material.foundation_modulus_N_per_m3 * M_PI * depth * depth * std::sqrt(Rx * Rz);
  const double coarse_N = force(Synthetic()), fine_N = force(fine);
  // 3 623 and 3 627 N against 3 745 N: the mesh's facets lie inside the torus by up to 6 um
  // (2.5 deg coronal steps of 25 mm), 2 % of the depth, which the force feels twice.
  EXPECT_NEAR(coarse_N, expected, 0.05 * expected);
  EXPECT_NEAR(fine_N, expected, 0.05 * expected);
  EXPECT_LT(std::abs(fine_N - coarse_N), 0.02 * coarse_N) << coarse_N << " " << fine_N;
}

TEST(ImplantMesh, BuildIsDeterministic) {
  const MeshImplant again = BuildMeshImplant(MeshImplantParamsFromConfig(SyntheticConfig()));
  EXPECT_EQ(again.geometry.Of(ContactRole::kTibiofemoralLateral).cloud.x,
            Synthetic().geometry.Of(ContactRole::kTibiofemoralLateral).cloud.x);
  EXPECT_EQ(again.geometry.Of(ContactRole::kPatellofemoral).cloud.area,
            Synthetic().geometry.Of(ContactRole::kPatellofemoral).cloud.area);
  EXPECT_EQ(again.geometry.Of(ContactRole::kPatellofemoral).surface.coefficients,
            Synthetic().geometry.Of(ContactRole::kPatellofemoral).surface.coefficients);
}

TEST(ImplantMesh, ModelBuildsWithTheSyntheticImplantAndThePcrPlacementKeys) {
  const Model m = BuildModel(SyntheticConfig({"implant.placement.tibial_slope_deg=3"}));
  ASSERT_EQ(m.contacts.size(), 3u);
  EXPECT_NEAR(std::asin(m.R_TI(1, 0)) / kDeg, 3.0, 1e-9);
  // Zero femur height: the condyles just touch the plateaus at the initial pose.
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(DeepestPoint(m, m.contacts[k], m.q_initial), 0, 1e-6);
  for (const LigamentBundle& l : m.ligaments) EXPECT_NE(l.name.rfind("acl_", 0), 0u) << l.name;
}

// A stabilised family from meshes: the PS's cam and post as STL files go through the mesh path
// and give the articulation the parametric builder gives for the same shapes. The cam meets
// the post at the same flexion (femur turning about its origin held in the insert frame, as in
// ImplantParametric.TheCamMeetsThePostAtTheHandCalculatedFlexion), within the two samplings'
// 0.2 deg, and the family's soft-tissue rule holds: the PS resects the PCL.
TEST(ImplantMesh, APosteriorStabilisedCamAndPostFromMeshesMatchTheParametricPair) {
  const std::vector<std::string> ps = {
      "implant.family=\"ps\"", "implant.retained_ligaments.pcl=false",
      "implant.cam_post.posterior.cam_stl_file=\"" + SyntheticDir() + "/cam.stl\"",
      "implant.cam_post.posterior.post_stl_file=\"" + SyntheticDir() + "/post.stl\""};
  const MeshImplant m = BuildMeshImplant(MeshImplantParamsFromConfig(SyntheticConfig(ps)));
  ASSERT_EQ(m.geometry.articulations.size(), 4u);
  const Articulation& mesh = m.geometry.Of(ContactRole::kCamPost);
  EXPECT_EQ(mesh.name, "cam_post");
  EXPECT_LT(mesh.fit.max_residual_m, 1e-6);  // a plane
  EXPECT_DOUBLE_EQ(mesh.layer_thickness_m, 12 * kMm);
  const Articulation parametric = BuildCamPost(CamPostParams{});
  const Eigen::Vector3d p0(-3 * kMm, 30 * kMm, 0.0);
  auto engagement = [&](const Articulation& a) {
    auto depth = [&](double th) {
      return DeepestPenetration(a.cloud, a.surface,
                                Eigen::AngleAxisd(th, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                                p0);
    };
    double lo = 0.0, hi = 120 * kDeg;
    for (int it = 0; it < 50; ++it) {
      const double mid = 0.5 * (lo + hi);
      (depth(mid) > 0.0 ? hi : lo) = mid;
    }
    return lo / kDeg;
  };
  EXPECT_NEAR(engagement(mesh), engagement(parametric), 0.2);
  const Model model = BuildModel(SyntheticConfig(ps));
  EXPECT_GE(model.ContactIndex(ContactRole::kCamPost), 0);
  for (const LigamentBundle& l : model.ligaments) {
    EXPECT_NE(l.structure, LigamentStructure::kPcl) << l.name;
  }
  // The family's rule: a PS from meshes keeping the PCL is refused, naming the family's file.
  const std::string kept = ErrorOf([] { BuildModel(SyntheticConfig({"implant.family=\"ps\""})); });
  EXPECT_NE(kept.find("implant.retained_ligaments.pcl = true: fixed at false by "
                      "data/implants/ps.toml for implant.family = \"ps\""),
            std::string::npos)
      << kept;
  const std::string unknown =
      ErrorOf([] { MeshImplantParamsFromConfig(SyntheticConfig({"implant.family=\"xyz\""})); });
  EXPECT_NE(unknown.find("not a parametric family (valid: "), std::string::npos) << unknown;
  const std::string half = ErrorOf([] {
    MeshImplantParamsFromConfig(
        SyntheticConfig({"implant.cam_post.posterior.cam_stl_file=\"cam.stl\""}));
  });
  EXPECT_NE(half.find("needs both its cam's and its post's file"), std::string::npos) << half;
}

TEST(ImplantMesh, MissingFileIsAConfigErrorNamingTheKeyAndTheFile) {
  const std::string missing = ErrorOf([] {
    BuildMeshImplant(MeshImplantParamsFromConfig(
        SyntheticConfig({"implant.patella.stl_file=/nonexistent/button.stl"})));
  });
  EXPECT_NE(missing.find("implant.patella.stl_file = \"/nonexistent/button.stl\""),
            std::string::npos)
      << missing;
  EXPECT_NE(missing.find("cannot read"), std::string::npos) << missing;
}

TEST(ImplantMesh, CorruptFileIsAConfigErrorNamingTheKeyAndTheFile) {
  const std::string corrupt = SyntheticDir() + "/corrupt.stl";
  std::filesystem::copy_file(SyntheticDir() + "/lateral.stl", corrupt,
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(corrupt, std::filesystem::file_size(corrupt) - 7);
  const std::string bad = ErrorOf([&] {
    BuildMeshImplant(MeshImplantParamsFromConfig(
        SyntheticConfig({"implant.insert.lateral_stl_file=" + corrupt})));
  });
  EXPECT_NE(bad.find("implant.insert.lateral_stl_file"), std::string::npos) << bad;
  EXPECT_NE(bad.find("corrupt.stl: truncated or corrupt binary STL"), std::string::npos) << bad;
}

// Millimetre files read as metres: every component 1000 times its size, refused at once with
// the unit that would fit.
TEST(ImplantMesh, AComponentInTheWrongUnitIsRefusedWithTheUnitThatFits) {
  const std::string e = ErrorOf([] {
    BuildMeshImplant(MeshImplantParamsFromConfig(SyntheticConfig({"implant.stl_unit=m"})));
  });
  EXPECT_NE(e.find("femur.stl"), std::string::npos) << e;
  EXPECT_NE(e.find("outside the 5 mm to 300 mm of a knee component"), std::string::npos) << e;
  EXPECT_NE(e.find("are the units mm? set implant.stl_unit = \"mm\""), std::string::npos) << e;
}

TEST(ImplantMesh, EmptyFileKeyIsRefused) {
  const std::string e = ErrorOf(
      [] { MeshImplantParamsFromConfig(SyntheticConfig({"implant.femur.stl_file=\"\""})); });
  EXPECT_NE(e.find("implant.femur.stl_file = \"\": must name an STL file"), std::string::npos) << e;
}

TEST(ImplantMesh, FitWorseThanItsToleranceIsRefusedWithResidualAndTolerance) {
  // A degree-2 polynomial cannot follow the groove's quartic-in-angle shape over 110 deg to
  // 0.0001 mm.
  const std::string e = ErrorOf([] {
    BuildMeshImplant(MeshImplantParamsFromConfig(SyntheticConfig(
        {"implant.trochlea.fit_degree=2", "implant.trochlea.fit_tolerance_mm=0.0001"})));
  });
  EXPECT_NE(e.find("implant.femur.stl_file"), std::string::npos) << e;
  EXPECT_NE(e.find("femur.stl"), std::string::npos) << e;
  EXPECT_NE(e.find("trochlea fit's RMS residual"), std::string::npos) << e;
  EXPECT_NE(e.find("exceeds implant.trochlea.fit_tolerance_mm = 0.000 mm"), std::string::npos) << e;
}

TEST(ImplantMesh, WrongFileAxesAreRefusedWithTheRule) {
  EXPECT_THROW(ParseFileAxes("+x +y"), std::invalid_argument);
  EXPECT_THROW(ParseFileAxes("+x +x +z"), std::invalid_argument);
  EXPECT_THROW(ParseFileAxes("-x +y +z"), std::invalid_argument);  // left-handed
  EXPECT_EQ(ParseFileAxes("+z +x +y"), (Eigen::Matrix3d() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished());
  const std::string e = ErrorOf(
      [] { MeshImplantParamsFromConfig(SyntheticConfig({"implant.file_axes=\"x y z\""})); });
  EXPECT_NE(e.find("implant.file_axes = 'x y z': expected three signed file axes"),
            std::string::npos)
      << e;
  // With the axes not mapped, the lateral plateau lies medially: refused.
  const std::string mirrored = ErrorOf([] {
    BuildMeshImplant(
        MeshImplantParamsFromConfig(SyntheticConfig({"implant.file_axes=\"+x +y +z\""})));
  });
  EXPECT_FALSE(mirrored.empty());
}

// ---------------------------------------------------------------------------------------------
// The Grand Challenge JW implant (../shared/data/gc4-jw).

std::string JwDir() {
  const std::filesystem::path root(test::SharedData());
  const std::filesystem::path dir = root / "gc4-jw";
  return std::filesystem::exists(dir / "implant" / "contact") ? dir.lexically_normal().string()
                                                              : "";
}

TEST(ImplantMeshJw, EveryComponentFileImports) {
  const std::string dir = JwDir();
  if (dir.empty()) GTEST_SKIP() << "../shared/data/gc4-jw is absent (set GENU_SHARED_DATA)";
  struct Expected {
    const char* file;
    int triangles;
    double area_mm2;
  };
  // Triangle counts from the files' headers; areas from an independent reading (Python).
  for (const Expected& e :
       {Expected{"femoral_component.stl", 28615, 7835}, Expected{"insert_lateral.stl", 3184, 1639},
        Expected{"insert_medial.stl", 3341, 1640}, Expected{"patellar_button.stl", 3586, 1713}}) {
    const TriangleMesh m = ReadStl(dir + "/implant/contact/" + e.file);
    EXPECT_EQ(m.num_triangles(), e.triangles) << e.file;
    EXPECT_NEAR(m.TotalArea() / (kMm * kMm), e.area_mm2, 1.0) << e.file;
  }
}

}  // namespace
}  // namespace genu
