#include "import/grand_challenge.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "engine/units.h"
#include "import/picked_points.h"
#include "infra/quoting.h"
#include "model/config.h"

namespace genu {
namespace {

constexpr double kReferenceHeight_m = 1.70;  // data/subjects/reference.toml
// Winter 2009 (Biomechanics and Motor Control of Human Movement, table 4.1) segment lengths as
// fractions of height, as the reference subject uses them (docs/reference_subject.md).
constexpr double kThighFraction = 0.245, kShankFraction = 0.246;

std::string Num(double v, int decimals = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s == "-0.00" || s == "-0.0" || s == "-0") s = s.substr(1);
  return s;
}

std::string Mm3(const Eigen::Vector3d& v_m) {
  return "[" + Num(v_m.x() / kMetresPerMm) + ", " + Num(v_m.y() / kMetresPerMm) + ", " +
         Num(v_m.z() / kMetresPerMm) + "]";
}

std::string Require(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw std::runtime_error(path.string() + ": missing (expected in a Grand Challenge data set)");
  }
  return path.string();
}

// The Grand Challenge CT frame (+X posterior, +Y superior, +Z medial, right knee) in genu axes.
Eigen::Vector3d ToGenuAxes(const Eigen::Vector3d& p_ct) { return {-p_ct.x(), p_ct.y(), -p_ct.z()}; }

Eigen::Vector3d InFrame(const ComponentFrame& f, const Eigen::Vector3d& p_G) {
  return f.R_GX.transpose() * (p_G - f.p_GoXo_G);
}

// One bundle per landmark pair: the genu name, the landmark, its bodies and files, MODEL.md 5.1's
// stiffness of the ligament shared evenly among its bundles, the reference subject's strain.
struct BundleSpec {
  const char* name;
  const char* ligament;  // the structure (subject.ligaments.*.ligament)
  const char* landmark;
  const char* origin_body;  // "femur" or "patella"
  const char* insertion_body;
  const char* insertion_file;  // femur, tibia, fibula, patella
  double stiffness_N_per_mm;
  double strain;
};

const BundleSpec kBundles[] = {
    // PCL: anterolateral 90, posteromedial 50 N/mm; strains of the reference subject (Lenhart
    // 2015).
    {"pcl_al", "pcl", "aPCL", "femur", "tibia", "tibia", 90.0, -0.02},
    {"pcl_pm", "pcl", "pPCL", "femur", "tibia", "tibia", 50.0, -0.09},
    // Superficial MCL: anterior 27.9 N/mm over the anterior and central landmarks, posterior 21.1.
    {"mcl_anterior", "mcl", "aMCL", "femur", "tibia", "tibia", 27.9 / 2, 0.04},
    {"mcl_central", "mcl", "cMCL", "femur", "tibia", "tibia", 27.9 / 2, 0.04},
    {"mcl_posterior", "mcl", "pMCL", "femur", "tibia", "tibia", 21.1, 0.05},
    // Deep MCL 72.2 N/mm over the medial capsular landmarks aCM, pCM.
    {"mcl_deep_anterior", "mcl", "aCM", "femur", "tibia", "tibia", 72.2 / 2, 0.02},
    {"mcl_deep_posterior", "mcl", "pCM", "femur", "tibia", "tibia", 72.2 / 2, 0.02},
    // LCL 180 N/mm, femur to fibular head (the fibula is part of genu's tibia body).
    {"lcl_anterior", "lcl", "aLCL", "femur", "tibia", "fibula", 180.0 / 2, 0.03},
    {"lcl_posterior", "lcl", "pLCL", "femur", "tibia", "fibula", 180.0 / 2, 0.03},
    // LPFL 5.4 and MPFL 20.4 N/mm, patella to femur, over their three landmarks each.
    {"lpfl_superior", "other", "sLPFL", "patella", "femur", "femur", 5.4 / 3, -0.04},
    {"lpfl_middle", "other", "mLPFL", "patella", "femur", "femur", 5.4 / 3, -0.04},
    {"lpfl_inferior", "other", "iLPFL", "patella", "femur", "femur", 5.4 / 3, -0.04},
    {"mpfl_superior", "other", "sMPFL", "patella", "femur", "femur", 20.4 / 3, -0.02},
    {"mpfl_middle", "other", "mMPFL", "patella", "femur", "femur", 20.4 / 3, -0.02},
    {"mpfl_inferior", "other", "iMPFL", "patella", "femur", "femur", 20.4 / 3, -0.02},
};

// The reference subject's bundles JW's landmarks lack (scaled by height).
const char* kReferenceBundles[] = {"mpml", "patellar_lateral", "patellar_medial"};

// Settings of the JW mesh implant (docs/jw_subject.md has how they were chosen). The STL files
// are checked under `dir` and written under `written_dir` (the same folder, perhaps named
// relative to the output file).
std::string ImplantToml(const std::string& dir, const std::string& written_dir,
                        double patella_si_mm, double patellar_ligament_mm) {
  const std::filesystem::path d(dir);
  const std::filesystem::path w(written_dir);
  const auto stl = [&](const char* file) {
    Require(d / file);
    return TomlString((w / file).generic_string());
  };
  std::ostringstream s;
  s << "# JW's implant (4th Grand Challenge, cruciate-retaining with the eTibia load-cell tray) "
       "from its STL\n# surfaces (docs/implant_mesh.md, docs/jw_subject.md); written by genu "
       "import-grand-challenge.\n"
    << "[implant]\ntype = \"mesh\"\nfamily = \"pcr\"\nstl_unit = \"m\"\n"
    << "file_axes = \"-x +y -z\"               # CT frame: +X posterior, +Y superior, +Z medial\n"
    << "\n[implant.femur]\nstl_file = " << stl("implant/contact/femoral_component.stl")
    << "\n\n[implant.insert]\nlateral_stl_file = " << stl("implant/contact/insert_lateral.stl")
    << "\nmedial_stl_file = " << stl("implant/contact/insert_medial.stl")
    << "\nbase_stl_file = " << stl("implant/full/tibial_insert.stl")
    << "   # underside = tray plane\n"
    << "fit_height_mm = 2.0     # the dishes; the flat rims 6 mm above the dwell points are left "
       "out\nfit_degree = 8\nfit_tolerance_mm = 0.05\nfit_max_residual_mm = 0.25\n"
    << "\n# Groove: a circle of radius 37.2 mm about (8.1, 18.5) mm in F fits its floor from the "
       "notch (-68 deg)\n# to the flange top (+20 deg); covered to -90 deg for flexion past 90 "
       "deg.\n[implant.trochlea]\naxis_ap_mm = 8.0\naxis_si_mm = 18.5\nangle_start_deg = "
       "-90.0\nangle_end_deg = 25.0\nhalf_width_mm = 18.0\nfit_degree = 10\n"
       "fit_tolerance_mm = 0.1\nfit_max_residual_mm = 0.5\n"
    << "\n[implant.patella]\nstl_file = " << stl("implant/contact/patellar_button.stl")
    << "\nreference_si_mm = " << Num(patella_si_mm, 1) << "     # a "
    << Num(patellar_ligament_mm, 0) << " mm patellar ligament at the reference pose\n"
    << "\n# The bearing couple's friction: cobalt-chromium on UHMWPE, lubricated, at MODEL.md "
       "5.4's value\n# (optional there, mu ~ 0.04). Under the ground-up loading the knee alone "
       "holds the femur's\n# secondary motions, which a frictionless bearing leaves almost "
       "undamped (docs/contact.md).\n[implant.material]\nfriction_coefficient = 0.04\n"
    << "\n# The placement is in the geometry: the meshes and landmarks share the CT's "
       "orientation.\n"
    << "[implant.placement]\ntibial_slope_deg = 0.0\ntibial_varus_deg = 0.0\n"
       "tibial_rotation_deg = 0.0\nfemoral_rotation_deg = 0.0\npatellar_height_mm = 0.0\n";
  return s.str();
}

MeshImplant BuildJwImplant(const std::string& implant_toml) {
  Config c = Config::Defaults();
  c.MergeToml(implant_toml, "implant.toml", /*allow_new_keys=*/false);
  return BuildMeshImplant(MeshImplantParamsFromConfig(c));
}

// The femur in the insert frame and the patella in the femur at full extension, as the model
// builder places them ("zero femur height", "zero patella height").
ImplantReferencePoses Poses(const MeshImplant& implant, double patella_si_m) {
  ImplantGeometry g = implant.geometry;  // clouds and surfaces are copied once per call
  g.patella_reference_si_m = patella_si_m;
  return ReferencePosesOf(g);
}

[[noreturn]] void Anatomy(const std::string& what) {
  throw std::runtime_error("JW landmarks fail the anatomical check: " + what +
                           " (is the CT frame +X posterior, +Z medial?)");
}

}  // namespace

GrandChallengeImport ImportGrandChallenge(const std::string& dir_in,
                                          const GrandChallengeOptions& options) {
  const std::string dir = std::filesystem::absolute(dir_in).lexically_normal().string();
  // The data folder as the written files name it: absolute, or relative to the output folder.
  std::string written_dir = dir;
  if (!options.paths_relative_to.empty()) {
    const std::filesystem::path base =
        std::filesystem::absolute(options.paths_relative_to).lexically_normal();
    written_dir = std::filesystem::path(dir).lexically_relative(base).generic_string();
    if (written_dir.empty()) written_dir = dir;  // another root: no relative path exists
  }
  GrandChallengeImport out;
  const double scale = options.height_m / kReferenceHeight_m;

  // The implant first (its frames are the bodies' frames), with a provisional patella height.
  std::string implant_toml = ImplantToml(dir, dir, 20.0, 1e3 * options.patellar_ligament_length_m);
  out.implant = BuildJwImplant(implant_toml);
  const ImplantGeometry& g = out.implant.geometry;

  // Landmarks in genu body frames.
  const std::filesystem::path lm = std::filesystem::path(dir) / "landmarks";
  struct Set {
    std::string file;
    std::vector<PickedPoint> points;
    const ComponentFrame* frame;
  };
  std::map<std::string, Set> sets;
  const std::pair<const char*, const ComponentFrame*> files[] = {{"femur", &out.implant.femur},
                                                                 {"tibia", &out.implant.insert},
                                                                 {"fibula", &out.implant.insert},
                                                                 {"patella", &out.implant.patella}};
  for (const auto& [name, frame] : files) {
    const std::string path = Require(lm / (std::string(name) + "_ligaments.pp"));
    sets[name] = {path, ReadPickedPoints(path), frame};
  }
  auto point = [&](const std::string& file, const std::string& name) {
    const Set& s = sets.at(file);
    return InFrame(*s.frame, ToGenuAxes(FindPickedPoint(s.points, name, s.file).p));
  };
  for (const BundleSpec& b : kBundles) {
    const std::string origin_file = b.origin_body;
    ImportedBundle bundle{b.name,
                          b.ligament,
                          b.landmark,
                          b.origin_body,
                          b.insertion_body,
                          point(origin_file, b.landmark),
                          point(b.insertion_file, b.landmark),
                          b.stiffness_N_per_mm,
                          b.strain};
    out.bundles.push_back(bundle);
  }

  // Patella height: the reference pose at which the patellar ligament (the reference subject's
  // attachments, scaled) is 50 mm long; bisection on the height (the length grows with it).
  const Config reference = Config::Defaults();
  auto ref_mm = [&](const std::string& key) -> Eigen::Vector3d {
    return reference.Vector3(key) * kMetresPerMm * scale;
  };
  const ImplantReferencePoses extension = Poses(out.implant, 0.02);
  out.p_ToFo_T = extension.p_IoFo_I;  // T = I at neutral placement
  auto ligament_length = [&](double si_m, Eigen::Vector3d* p_FoPo_F) {
    *p_FoPo_F = Poses(out.implant, si_m).p_FoPo_F;
    double sum = 0.0;
    for (const char* half : {"patellar_lateral", "patellar_medial"}) {
      const std::string p = std::string("subject.ligaments.") + half;
      const Eigen::Vector3d on_patella = out.p_ToFo_T + *p_FoPo_F + ref_mm(p + ".origin_mm");
      sum += (on_patella - ref_mm(p + ".insertion_mm")).norm();
    }
    return 0.5 * sum;
  };
  double lo = -0.01, hi = 0.05;
  Eigen::Vector3d p_FoPo_F;
  for (int it = 0; it < 30; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ligament_length(mid, &p_FoPo_F) < options.patellar_ligament_length_m ? lo : hi) = mid;
  }
  const double patella_si_m = 0.5 * (lo + hi);
  out.patellar_ligament_length_m = ligament_length(patella_si_m, &out.p_FoPo_F);
  out.implant_toml = ImplantToml(dir, written_dir, patella_si_m / kMetresPerMm,
                                 1e3 * options.patellar_ligament_length_m);

  // Anatomical checks at the reference pose (rotations identity at full extension).
  for (const ImportedBundle& b : out.bundles) {
    const bool femur_tibia = b.origin_body == std::string("femur");
    if (!femur_tibia) continue;
    const Eigen::Vector3d femoral_T = out.p_ToFo_T + b.origin;
    const Eigen::Vector3d tibial_T = b.insertion;
    if (!(tibial_T.y() < femoral_T.y())) {
      Anatomy(b.landmark + std::string(": the tibial end is not below the femoral end"));
    }
    if (b.name.rfind("pcl", 0) == 0 && !(tibial_T.x() < 0.0 && tibial_T.x() < femoral_T.x())) {
      Anatomy(b.landmark + std::string(": the PCL's tibial attachment is not posterior"));
    }
    if (b.name.rfind("mcl", 0) == 0 && !(tibial_T.z() < 0.0 && femoral_T.z() < 0.0)) {
      Anatomy(b.landmark + std::string(": the MCL is not medial"));
    }
    if (b.name.rfind("lcl", 0) == 0 && !(tibial_T.z() > 0.0 && femoral_T.z() > 0.0)) {
      Anatomy(b.landmark + std::string(": the LCL is not lateral"));
    }
  }

  // The subject file.
  std::ostringstream s;
  s << "# Subject JW (4th Grand Challenge; Fregly et al. 2012, J Orthop Res 30:503), right knee, "
       "cruciate-retaining TKA.\n# Written by genu import-grand-challenge from "
    << written_dir << (options.paths_relative_to.empty() ? "" : " (relative to this file)")
    << ".\n# Ligament attachments: the data's landmarks (CT frame -> genu axes -> component "
       "frames); everything\n# else: the reference subject scaled by height "
    << Num(options.height_m) << " / " << Num(kReferenceHeight_m) << " = " << Num(scale, 4)
    << ". docs/jw_subject.md has every choice.\n";
  s << "[subject]\nname = \"" << options.name
    << "\"\nbody_mass_kg = " << Num(options.body_mass_kg, 1)
    << "\nheight_m = " << Num(options.height_m) << "\n";
  const Eigen::Vector3d hip(0.0, kThighFraction * options.height_m, 0.0);
  const Eigen::Vector3d ankle(0.0, -(kShankFraction * options.height_m - out.p_ToFo_T.y()), 0.0);
  s << "\n# Hip: thigh 0.245 H on F's Y; ankle: shank 0.246 H from the femur origin (Winter 2009); "
       "foot-ground point scaled.\n[subject.landmarks]\nhip_center_femur_mm = "
    << Mm3(hip) << "\nankle_center_tibia_mm = " << Mm3(ankle) << "\nfoot_ground_point_foot_mm = "
    << Mm3(ref_mm("subject.landmarks.foot_ground_point_foot_mm"))
    << "\ntoes_joint_foot_mm = " << Mm3(ref_mm("subject.landmarks.toes_joint_foot_mm")) << "\n";
  s << "\n# Segments: the reference subject's mass fractions (MODEL.md 3); COM and radii of "
       "gyration "
       "scaled by height.\n";
  for (const std::string& seg : reference.Children("subject.segments")) {
    const std::string p = "subject.segments." + seg;
    // The toes are a share of the foot (model/build_segments.cc), the others of the body.
    const std::string share = seg == "toes" ? "foot_mass_share" : "mass_fraction";
    s << "[" << p << "]\n"
      << share << " = " << reference.Text(p + "." + share)
      << "\ncom_mm = " << Mm3(ref_mm(p + ".com_mm"))
      << "\ngyration_radii_mm = " << Mm3(ref_mm(p + ".gyration_radii_mm")) << "\n";
  }
  s << "\n# Reference pose of the strains: the zero-height placement at full extension (MODEL.md "
       "6).\n"
       "[subject.reference_pose]\nsource = \"placed\"\nknee_angles_deg = [0.0, 0.0, 0.0]\n"
       "knee_translation_mm = [0.0, 0.0, 0.0]\npf_angles_deg = [0.0, 0.0, 0.0]\n"
       "pf_translation_mm = [0.0, 0.0, 0.0]\n";
  s << "\n# Ligaments from JW's landmarks. Stiffness: MODEL.md 5.1's per ligament, shared evenly "
       "by "
       "its bundles;\n# e1_strain 0.03 and damping 0.003 s: MODEL.md 5.1; reference_pose_strain: "
       "the "
       "reference subject's (Lenhart 2015).\n";
  auto write_bundle = [&s](const std::string& name, const std::string& ligament,
                           const std::string& comment, const std::string& ob,
                           const Eigen::Vector3d& o, const std::string& ib,
                           const Eigen::Vector3d& i, double k, double strain) {
    s << "# " << comment << "\n[subject.ligaments." << name << "]\nligament = \"" << ligament
      << "\"\norigin_body = \"" << ob << "\"\norigin_mm = " << Mm3(o) << "\ninsertion_body = \""
      << ib << "\"\ninsertion_mm = " << Mm3(i) << "\nstiffness_N_per_mm = " << Num(k, 3)
      << "\nreference_pose_strain = " << Num(strain, 3)
      << "\ne1_strain = 0.03\ndamping_s = 0.003\n";
  };
  for (const ImportedBundle& b : out.bundles) {
    write_bundle(b.name, b.ligament, "landmark " + b.landmark, b.origin_body, b.origin,
                 b.insertion_body, b.insertion, b.stiffness_N_per_mm, b.reference_pose_strain);
  }
  for (const char* name : kReferenceBundles) {
    const std::string p = std::string("subject.ligaments.") + name;
    write_bundle(name, reference.String(p + ".ligament"),
                 "not in the data: the reference subject's, scaled",
                 reference.String(p + ".origin_body"), ref_mm(p + ".origin_mm"),
                 reference.String(p + ".insertion_body"), ref_mm(p + ".insertion_mm"),
                 reference.Number(p + ".stiffness_N_per_mm"),
                 reference.Number(p + ".reference_pose_strain"));
  }
  s << "\n# Muscles: not in the data; the reference subject's lines (docs/reference_subject.md) "
       "scaled by height.\n";
  for (const std::string& m : reference.Children("subject.muscles")) {
    const std::string p = "subject.muscles." + m;
    s << "[" << p << "]\ngroup = " << reference.Text(p + ".group")
      << "\norigin_body = " << reference.Text(p + ".origin_body")
      << "\norigin_mm = " << Mm3(ref_mm(p + ".origin_mm"))
      << "\ninsertion_body = " << reference.Text(p + ".insertion_body")
      << "\ninsertion_mm = " << Mm3(ref_mm(p + ".insertion_mm"))
      << "\nshare = " << reference.Text(p + ".share") << "\n";
  }
  // The extensors' wrap cylinder about JW's trochlear axis, 2 mm outside the groove floor (as the
  // reference subject's 25 mm cylinder about the PCR's 23 mm groove).
  const double groove_m =
      g.Of(ContactRole::kPatellofemoral).surface.Height(-30.0 * kRadPerDeg, 0.0);
  s << "\n# Extensor wrap cylinder: about JW's trochlear chart axis, radius = the groove floor at "
       "-30 deg ("
    << Num(groove_m / kMetresPerMm, 1) << " mm) + 2 mm.\n";
  for (const std::string& w : reference.Children("subject.wrapping")) {
    const std::string p = "subject.wrapping." + w;
    s << "[" << p << "]\nenabled = " << reference.Text(p + ".enabled")
      << "\ngroup = " << reference.Text(p + ".group") << "\nbody = " << reference.Text(p + ".body")
      << "\ncenter_mm = " << Mm3(g.Of(ContactRole::kPatellofemoral).surface.p_BoSo_B)
      << "\nradius_mm = " << Num(groove_m / kMetresPerMm + 2.0, 1) << "\n";
  }
  out.subject_toml = s.str();

  // Subject and implant in one file under a header (and the command that regenerates it).
  auto subject_and_implant = [&](const std::string& header) {
    std::ostringstream f;
    f << header;
    if (!options.command.empty()) f << "# Regenerate: " << options.command << "\n";
    f << "\n" << out.subject_toml << "\n" << out.implant_toml;
    return f.str();
  };
  out.run_toml = subject_and_implant(
      "# Run file for JW (genu import-grand-challenge): subject (subject.toml) and implant "
      "(implant.toml)\n# in one configuration over the default activity and solver settings.\n"
      "#   genu simulate run.toml -o jw.h5\n");
  out.subject_implant_toml = subject_and_implant(
      "# Subject JW and its implant in one configuration (genu import-grand-challenge): "
      "layer it first,\n# or include it from a run file: include = [\"jw_subject.toml\"] "
      "(docs/jw_subject.md).\n");

  std::ostringstream r;
  r << "genu import-grand-challenge report for " << dir << "\n";
  r << "implant (mm, genu axes):\n" << DescribeMeshImplant(out.implant);
  const Eigen::Vector3d n = out.implant.insert.R_GX.col(1);
  r << "  tray plane normal " << Num(std::acos(std::min(1.0, n.y())) / kRadPerDeg, 3)
    << " deg from the CT's Y axis; condyle axis "
    << Num(std::acos(std::min(1.0, out.implant.femur.R_GX(2, 2))) / kRadPerDeg, 3)
    << " deg from its Z axis\n";
  r << "reference pose: femur origin in the tibia " << Mm3(out.p_ToFo_T) << " mm, patella origin "
    << "in the femur " << Mm3(out.p_FoPo_F) << " mm, patellar ligament "
    << Num(out.patellar_ligament_length_m / kMetresPerMm, 1) << " mm\n";
  r << "ligament bundles from landmarks (origin, insertion in their bodies, mm; length at the "
       "reference pose):\n";
  for (const ImportedBundle& b : out.bundles) {
    const Eigen::Vector3d o_T = b.origin_body == std::string("femur")
                                    ? Eigen::Vector3d(out.p_ToFo_T + b.origin)
                                    : Eigen::Vector3d(out.p_ToFo_T + out.p_FoPo_F + b.origin);
    const Eigen::Vector3d i_T = b.insertion_body == std::string("tibia")
                                    ? b.insertion
                                    : Eigen::Vector3d(out.p_ToFo_T + b.insertion);
    r << "  " << b.name << " (" << b.landmark << "): " << Mm3(b.origin) << " -> "
      << Mm3(b.insertion) << ", " << Num((i_T - o_T).norm() / kMetresPerMm, 1) << " mm\n";
  }
  r << "landmarks not used (no MODEL.md 5.1 default): aALS, pALS, PFL, mMcap, lMcap, mLcap, "
       "lLcap; wrapping landmark files\n";
  out.report = r.str();
  return out;
}

namespace {

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw std::runtime_error(path + ": cannot write");
}

}  // namespace

void WriteGrandChallengeSubjectFile(const GrandChallengeImport& imported, const std::string& path) {
  WriteText(path, imported.subject_implant_toml);
}

void WriteGrandChallengeImport(const GrandChallengeImport& imported, const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  const std::pair<const char*, const std::string*> files[] = {
      {"subject.toml", &imported.subject_toml},
      {"implant.toml", &imported.implant_toml},
      {"run.toml", &imported.run_toml},
      {"import_report.txt", &imported.report}};
  for (const auto& [name, text] : files) {
    WriteText((std::filesystem::path(out_dir) / name).string(), *text);
  }
}

}  // namespace genu
