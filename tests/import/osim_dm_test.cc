// The OpenSim import (import/osim.cc) on the DM model of the 6th Grand Challenge (shared data),
// through genu's own Model, against an independent computation (tests/import/osim_reference.py,
// numpy + xml.etree) of every ligament's path length at the .osim default pose. Bad input:
// tests/import/osim_test.cc.
#include "import/osim.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "engine/kinematics.h"
#include "engine/workspace.h"
#include "model/config.h"
#include "model/model_builder.h"
#include "tests/shared_data.h"

namespace genu {
namespace {

namespace fs = std::filesystem;

std::string DataDir() { return test::SharedData(); }
std::string DmModel() { return DataDir() + "/gc6-dm/DM.osim"; }

bool PythonWithNumpy() {
  const std::string python = GENU_PYTHON;
  return !python.empty() &&
         std::system((python + " -c 'import numpy' >/dev/null 2>&1").c_str()) == 0;
}

struct ReferenceBundle {
  double length_m, slack_m, wrapped_m;  // straight path, slack, path with its wrap contact
};

// name -> (path length at the default pose, slack length) from the reference script.
std::map<std::string, ReferenceBundle> ReferenceLengths(const std::string& osim) {
  const std::string command = std::string(GENU_PYTHON) + " " + GENU_SOURCE_DIR +
                              "/tests/import/osim_reference.py '" + osim + "'";
  FILE* pipe = popen(command.c_str(), "r");
  std::map<std::string, ReferenceBundle> out;
  if (pipe == nullptr) return out;
  std::string text;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) text.append(buffer, n);
  if (pclose(pipe) != 0) return {};
  std::istringstream lines(text);
  std::string name;
  double length, slack, wrapped;
  while (lines >> name >> length >> slack >> wrapped) out[name] = {length, slack, wrapped};
  return out;
}

// R_TF = R_y(q2) R_x(q1) R_z(q0) of the knee coordinates (docs/frames.md).
Eigen::Matrix3d GroodSuntayRotation(const Eigen::Matrix<double, kNq, 1>& q) {
  return (Eigen::AngleAxisd(q[kKneeRotation], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(q[kKneeAdduction], Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(q[kKneeFlexion], Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

// The DM import, written out and built into genu's Model from its run file (subject and mesh
// implant over the default activity).
struct DmFixture {
  OsimImport imported;
  fs::path dir;
  Model model;
};

DmFixture MakeDm(bool match_wrapped_strain) {
  DmFixture d;
  OsimImportOptions options;
  options.match_wrapped_strain = match_wrapped_strain;
  d.imported = ImportOsim(DmModel(), options);
  d.dir = fs::path(testing::TempDir()) /
          ("osim_import_" + std::to_string(getpid()) + (match_wrapped_strain ? "_strain" : ""));
  WriteOsimImport(d.imported, d.dir.string());
  Config c = Config::Defaults();
  c.MergeFile((d.dir / "run.toml").string());
  d.model = BuildModel(c);
  return d;
}

// The default import (slack lengths kept) and the one that keeps wrapped paths' strains.
const DmFixture& Dm(bool match_wrapped_strain = false) {
  static const DmFixture lengths = MakeDm(false);
  if (!match_wrapped_strain) return lengths;
  static const DmFixture strains = MakeDm(true);
  return strains;
}

#define SKIP_WITHOUT_DM()                                                                       \
  if (!fs::exists(DmModel())) {                                                                 \
    GTEST_SKIP() << DmModel() << " is absent (set GENU_SHARED_DATA to the shared data folder)"; \
  }

TEST(OsimImport, LigamentLengthsAtTheDefaultPoseMatchTheIndependentReference) {
  SKIP_WITHOUT_DM();
  if (!PythonWithNumpy()) GTEST_SKIP() << "GENU_PYTHON ('" << GENU_PYTHON << "') lacks numpy";
  const std::map<std::string, ReferenceBundle> reference = ReferenceLengths(DmModel());
  ASSERT_EQ(reference.size(), 149u) << "the reference script failed or found other bundles";
  for (const bool match_wrapped_strain : {false, true}) {
    SCOPED_TRACE(match_wrapped_strain ? "wrapped strains kept" : "slack lengths kept");
    const DmFixture& dm = Dm(match_wrapped_strain);
    const Model& m = dm.model;
    ASSERT_EQ(m.ligaments.size(), 149u);
    std::map<std::string, const OsimBundle*> imported;
    for (const OsimBundle& b : dm.imported.ligaments) imported[b.name] = &b;

    // genu's kinematics at the reference pose (= the .osim default pose).
    Workspace ws(m);
    ws.q = m.q_reference;
    ws.u.setZero();
    ComputeKinematics(m, ws);
    double worst_mm = 0.0;
    int wrapped = 0;
    for (const LigamentBundle& lig : m.ligaments) {
      ASSERT_TRUE(reference.count(lig.name)) << lig.name;
      ASSERT_TRUE(imported.count(lig.name)) << lig.name;
      const ReferenceBundle& ref = reference.at(lig.name);
      const OsimBundle& b = *imported.at(lig.name);
      const double chord =
          (PointPosition(ws, lig.insertion) - PointPosition(ws, lig.origin)).norm();
      // The straight path (chord plus held parts) is the .osim path through its points.
      EXPECT_NEAR(chord + b.frozen_length_m, ref.length_m, 1e-4) << lig.name;  // 0.1 mm
      worst_mm = std::max(worst_mm, 1e3 * std::abs(chord + b.frozen_length_m - ref.length_m));
      if (ref.wrapped_m == ref.length_m) {
        EXPECT_EQ(b.wrapped_length_m, b.default_length_m) << lig.name;
      } else {
        // In contact with a wrap object: the path around it agrees with the reference's to
        // 0.1 mm. The eight capsule bundles come out at 8.00 % around their cylinder
        // (Capsule_r): the strain their slack lengths were set from, which confirms the
        // estimate on the .osim itself.
        ++wrapped;
        EXPECT_NEAR(b.wrapped_length_m, ref.wrapped_m, 1e-4) << lig.name;
        if (lig.name.rfind("pCAP", 0) == 0) {
          EXPECT_NEAR(ref.wrapped_m / ref.slack_m - 1.0, 0.08, 5e-4) << lig.name;
        }
      }
      EXPECT_EQ(b.strain_matched, match_wrapped_strain && ref.wrapped_m > ref.length_m) << lig.name;
      if (b.strain_matched) {
        // genu's straight bundle carries the wrapped path's strain.
        EXPECT_NEAR(chord / lig.law.slack_length_m - 1.0, ref.wrapped_m / ref.slack_m - 1.0, 2e-6)
            << lig.name;
      } else {
        // The slack length genu derives from the reference-pose strain is the .osim one.
        EXPECT_NEAR(lig.law.slack_length_m + b.frozen_length_m, ref.slack_m, 1e-9) << lig.name;
      }
    }
    EXPECT_EQ(wrapped, 8 + 20 + 15 + 10);  // pCAP, MCLs, lPFL, pMC
    EXPECT_LT(worst_mm, 1e-6);             // in fact the same to round-off
  }
}

// The reference script's composed foot and head-arms-trunk: name -> (mass, COM, inertia diagonal).
std::map<std::string, std::vector<double>> ReferenceSegments(const std::string& osim) {
  const std::string command = std::string(GENU_PYTHON) + " " + GENU_SOURCE_DIR +
                              "/tests/import/osim_reference.py '" + osim + "' --segments";
  FILE* pipe = popen(command.c_str(), "r");
  std::map<std::string, std::vector<double>> out;
  if (pipe == nullptr) return out;
  std::string text;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) text.append(buffer, n);
  if (pclose(pipe) != 0) return {};
  std::istringstream lines(text);
  std::string name;
  while (lines >> name) {
    std::vector<double> v(7);
    for (double& x : v) lines >> x;
    out[name] = v;
  }
  return out;
}

// genu's foot and toes bodies composed, flat, in the foot frame.
BodyInertia WholeFoot(const Model& m) {
  const BodyInertia& f = m.bodies[kFoot];
  const BodyInertia& t = m.bodies[kToes];
  const Eigen::Vector3d c_t = m.p_FootoToes_Foot + t.p_BoBcm_B;
  BodyInertia w;
  w.mass_kg = f.mass_kg + t.mass_kg;
  w.p_BoBcm_B = (f.mass_kg * f.p_BoBcm_B + t.mass_kg * c_t) / w.mass_kg;
  auto point = [](const Eigen::Vector3d& r) {
    return Eigen::Matrix3d(r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  };
  w.inertia_Bcm_B = f.inertia_Bcm_B + f.mass_kg * point(f.p_BoBcm_B - w.p_BoBcm_B) +
                    t.inertia_Bcm_B + t.mass_kg * point(c_t - w.p_BoBcm_B);
  return w;
}

TEST(OsimImport, ComposedSegmentsMatchTheIndependentReference) {
  SKIP_WITHOUT_DM();
  if (!PythonWithNumpy()) GTEST_SKIP() << "GENU_PYTHON ('" << GENU_PYTHON << "') lacks numpy";
  const std::map<std::string, std::vector<double>> ref = ReferenceSegments(DmModel());
  ASSERT_EQ(ref.size(), 2u) << "the reference script failed";
  const Model& m = Dm().model;
  // The foot (talus + calcaneus + toes) in the talus frame: genu's foot and toes bodies
  // together, flat (model/build_segments.cc splits the toes off the segment); the pelvis segment
  // carries half the head-arms-trunk mass with the whole's COM and radii, in the pelvis frame at
  // the hip centre.
  const std::pair<BodyInertia, const char*> segments[] = {{WholeFoot(m), "foot"},
                                                          {m.bodies[kPelvis], "hat"}};
  for (const auto& [body, name] : segments) {
    const std::vector<double>& r = ref.at(name);
    const double share = std::string(name) == "hat" ? 0.5 : 1.0;
    EXPECT_NEAR(body.mass_kg, share * r[0], 1e-9) << name;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(body.p_BoBcm_B[i], r[1 + i], 1e-9) << name << " COM " << i;
      EXPECT_NEAR(body.inertia_Bcm_B(i, i), share * r[4 + i], 1e-9) << name << " inertia " << i;
    }
  }
}

TEST(OsimImport, BundleLawReproducesBlankevoort1991WithTheOsimParameters) {
  SKIP_WITHOUT_DM();
  for (const bool match_wrapped_strain : {false, true}) {
    const DmFixture& dm = Dm(match_wrapped_strain);
    std::map<std::string, const OsimBundle*> imported;
    for (const OsimBundle& b : dm.imported.ligaments) imported[b.name] = &b;
    for (const LigamentBundle& lig : dm.model.ligaments) {
      const OsimBundle& b = *imported.at(lig.name);
      // OpenSim's Blankevoort1991Ligament with its defaults (transition strain 0.06, damping
      // 0.003): k = linear_stiffness / slack_length in N/m, e1 = 0.03.
      BlankevoortBundle osim;
      osim.stiffness_N_per_m = b.linear_stiffness_N / b.slack_length_m;
      osim.slack_length_m = b.slack_length_m;
      osim.reference_strain = 0.03;
      osim.damping_s = 0.003;
      for (const double strain : {-0.02, 0.01, 0.05, 0.08, 0.15}) {
        const double strain_rate = 0.5;  // 1/s
        const double L = b.slack_length_m * (1.0 + strain), rate = b.slack_length_m * strain_rate;
        if (b.strain_matched) {
          // The same strain gives the same force (stiffness per unit strain kept).
          const double L0 = lig.law.slack_length_m;
          EXPECT_NEAR(BlankevoortTension(lig.law, L0 * (1.0 + strain), L0 * strain_rate),
                      BlankevoortTension(osim, L, rate), 1e-9 * (1.0 + b.linear_stiffness_N))
              << lig.name << " at strain " << strain;
        } else {
          // The same length of the whole path gives the same force.
          EXPECT_NEAR(BlankevoortTension(lig.law, L - b.frozen_length_m, rate),
                      BlankevoortTension(osim, L, rate), 1e-9 * (1.0 + b.linear_stiffness_N))
              << lig.name << " at strain " << strain;
        }
      }
    }
  }
}

TEST(OsimImport, SegmentsLandmarksMusclesAndWrapFromTheModel) {
  SKIP_WITHOUT_DM();
  const DmFixture& dm = Dm();
  const Model& m = dm.model;
  // DM.osim: femur_r 9.34239977 kg, tibia_r 2.99427025 kg, patella_r 0.4494863 kg.
  EXPECT_NEAR(m.bodies[kFemur].mass_kg, 9.34239977, 1e-9);
  EXPECT_NEAR(m.bodies[kTibia].mass_kg, 2.99427025, 1e-9);
  EXPECT_NEAR(m.bodies[kPatella].mass_kg, 0.4494863, 1e-9);
  // talus + calcn + toes: genu's foot and toes bodies together.
  EXPECT_NEAR(m.bodies[kFoot].mass_kg + m.bodies[kToes].mass_kg,
              0.04149104 + 1.13869862 + 0.18209958, 1e-9);
  // The femur's own inertia (0.1765, 0.0362015, 0.1765 kg m^2 about its COM, femur_r axes),
  // seen from genu's femoral frame (its diagonal: genu keeps radii of gyration).
  const OsimImport& im = dm.imported;
  const Eigen::Matrix3d I_femur = im.R_JointGenu[kFemur].transpose() *
                                  Eigen::Vector3d(0.1765, 0.0362015, 0.1765).asDiagonal() *
                                  im.R_JointGenu[kFemur];
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(m.bodies[kFemur].inertia_Bcm_B(i, i), I_femur(i, i), 1e-9);
  }
  // genu's frames in the OpenSim joint frames (the mesh implant's component frames).
  auto in_genu = [&](int b, const Eigen::Vector3d& p_joint) {
    return Eigen::Vector3d(im.R_JointGenu[b].transpose() * (p_joint - im.p_JointoGenuo_Joint[b]));
  };
  // Hip centre: minus the knee's femoral offset (-6.33, -426.668, -1.335) mm in the knee frame.
  EXPECT_NEAR((m.p_FoHip_F - in_genu(kFemur, {0.00633, 0.426668, 0.001335})).norm(), 0.0, 1e-12);
  // Ankle: the ankle joint's tibial offset (-10.1, -404, 0) mm.
  EXPECT_NEAR((m.p_ToAnkle_T - in_genu(kTibia, {-0.0101, -0.404, 0.0})).norm(), 0.0, 1e-12);
  // The derived femoral and patellar frames sit close to the joint frames (within 10 mm and
  // 5 deg); the tibia's origin moves down to the tray, about 40 mm below the knee frame.
  for (int b : {kFemur, kPatella}) {
    EXPECT_LT(im.p_JointoGenuo_Joint[b].norm(), 0.01) << BodyName(b);
    EXPECT_LT(Eigen::AngleAxisd(im.R_JointGenu[b]).angle(), 5.0 * M_PI / 180.0) << BodyName(b);
  }
  EXPECT_GT(im.p_JointoGenuo_Joint[kTibia].y(), -0.050);
  EXPECT_LT(im.p_JointoGenuo_Joint[kTibia].y(), -0.030);
  // The tibia keeps the knee frame's axes; the tray's tilt is the placement.
  EXPECT_TRUE(im.R_JointGenu[kTibia].isIdentity(1e-15));
  EXPECT_LT(std::abs(im.tibial_slope_deg), 10.0);
  EXPECT_LT(std::abs(im.tibial_varus_deg), 10.0);
  EXPECT_NE(im.implant_toml.find("tibial_slope_deg = "), std::string::npos);
  // The knee's default coordinates in the joint frames: genu's adduction and rotation are minus
  // OpenSim's knee_add_r and knee_rot_r (the tibia moves on the femur there, the femur on the
  // tibia here). With the derived frames the pose is the same relative pose of other frames:
  // the femur-tibia rotation is the joint's composed with the frame rotations.
  Eigen::Matrix3d R_TF_joint = im.R_JointGenu[kTibia] * GroodSuntayRotation(m.q_reference) *
                               im.R_JointGenu[kFemur].transpose();
  const Eigen::Matrix3d R_FT_osim = (Eigen::AngleAxisd(-3.4697146e-05, Eigen::Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(-0.071510118805, Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(-0.016737044302, Eigen::Vector3d::UnitY()))
                                        .toRotationMatrix();
  EXPECT_LT((R_TF_joint * R_FT_osim - Eigen::Matrix3d::Identity()).norm(), 1e-9);

  // The knee's muscles: four quadriceps, four hamstrings, two gastrocnemius heads; shares
  // from max_isometric_force (vasmed 1443.7 N of 5572.1 N).
  std::map<MuscleGroup, double> share;
  for (const MuscleFibre& f : m.muscles) share[f.group] += f.share;
  EXPECT_EQ(m.muscles.size(), 10u);
  for (const auto& [group, total] : share) EXPECT_NEAR(total, 1.0, 1e-12);
  for (const MuscleFibre& f : m.muscles) {
    if (f.name == "vasmed") {
      EXPECT_NEAR(f.share, 1443.7 / (848.8 + 2255.4 + 1443.7 + 1024.2), 1e-9);
      EXPECT_EQ(f.origin.body, kFemur);
      EXPECT_EQ(f.insertion.body, kPatella);
    }
    if (f.name == "gasmed") {
      EXPECT_EQ(f.insertion.body, kFoot);
    }
    if (f.name == "recfem") {
      EXPECT_EQ(f.origin.body, kPelvis);
    }
  }
  // KnExt_at_fem_r: radius 29.5 mm, at (10.6, -418.8, 0) mm in femur_r.
  ASSERT_EQ(m.wrap_cylinders.size(), 1u);
  EXPECT_NEAR(m.wrap_cylinders[0].radius_m, 0.0295, 1e-12);
  EXPECT_NEAR((m.wrap_cylinders[0].p_BoC_B -
               in_genu(kFemur, {0.0106 + 0.00633, -0.4188 + 0.426668, 0.001335}))
                  .norm(),
              0.0, 1e-12);
}

TEST(OsimImport, EveryElementGenuDoesNotRepresentIsListed) {
  SKIP_WITHOUT_DM();
  const OsimImport& imported = Dm().imported;
  auto listed = [&](const std::string& what) {
    for (const std::string& u : imported.unsupported) {
      if (u.find(what) != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_TRUE(listed("body femur_l"));                  // contralateral leg
  EXPECT_TRUE(listed("muscle sart_r"));                 // crosses the knee, no genu group
  EXPECT_TRUE(listed("ligament ITB_r: 4-point path"));  // held hip segment
  EXPECT_TRUE(listed("ligament MCLs1: wrap objects"));  // ellipsoid wrap
  EXPECT_TRUE(listed("ligament PT1: wrap objects not modelled, straight line: PatTen_r (clear"));
  EXPECT_TRUE(listed("Gastroc_at_Condyles_r"));   // ellipsoid muscle wrap
  EXPECT_TRUE(listed("SpringGeneralizedForce"));  // other forces
  EXPECT_TRUE(listed("markers: 64"));
  // The report file has them all.
  std::ifstream in(Dm().dir / "import_report.txt");
  std::stringstream report;
  report << in.rdbuf();
  for (const std::string& u : imported.unsupported) {
    EXPECT_NE(report.str().find(u), std::string::npos) << u;
  }
  // Meshes: femoral component, two plateaus, the insert's solid, the button.
  EXPECT_EQ(imported.meshes.size(), 5u);
  for (const char* f : {"meshes/femoral_component.stl", "meshes/insert_lateral.stl",
                        "meshes/insert_medial.stl", "meshes/patellar_button.stl"}) {
    EXPECT_TRUE(fs::exists(Dm().dir / f)) << f;
    EXPECT_NE(imported.implant_toml.find(f), std::string::npos) << f;
  }
  EXPECT_NE(imported.implant_toml.find("youngs_modulus_MPa = 46.3"), std::string::npos);
}

TEST(OsimImport, PlateausSplitLateralAndMedialInTheTibiaFrame) {
  SKIP_WITHOUT_DM();
  for (const auto& [name, mesh] : Dm().imported.meshes) {
    if (name != "insert_lateral.stl" && name != "insert_medial.stl") continue;
    double z = 0.0;
    for (const Eigen::Vector3d& c : mesh.corners) z += c.z();
    z /= static_cast<double>(mesh.corners.size());
    if (name == "insert_lateral.stl") {
      EXPECT_GT(z, 0.01) << "lateral = +Z";
    } else {
      EXPECT_LT(z, -0.01) << "medial = -Z";
    }
  }
}

}  // namespace
}  // namespace genu
