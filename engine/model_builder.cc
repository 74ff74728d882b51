#include "engine/model_builder.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>

#include "engine/balance.h"
#include "engine/ground_reaction.h"
#include "engine/implant_mesh.h"
#include "engine/implant_pcr.h"
#include "engine/kinematics.h"
#include "engine/small_matrix.h"
#include "engine/trial_table.h"

namespace genu {
namespace {

constexpr double kMm = 1e-3;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kStandardGravity = 9.81;  // m/s^2, as in MODEL.md's body weight

int ParseBody(const Config& c, const std::string& path) {
  const std::string name = c.String(path);
  for (int b = 0; b < kNumBodies; ++b) {
    if (name == BodyName(b)) return b;
  }
  c.Problem(path, "unknown body (valid: foot, tibia, insert, femur, patella, pelvis)");
  return kTibia;
}

MuscleGroup ParseMuscleGroup(const Config& c, const std::string& path) {
  const std::string group = c.String(path);
  if (group == "quadriceps") return MuscleGroup::kQuadriceps;
  if (group == "hamstrings") return MuscleGroup::kHamstrings;
  if (group == "gastrocnemius") return MuscleGroup::kGastrocnemius;
  c.Problem(path, "valid groups are quadriceps, hamstrings, gastrocnemius");
  return MuscleGroup::kQuadriceps;
}

Polynomial ParsePolynomial(const Config& c, const std::string& path) {
  Polynomial p{c.Numbers(path)};
  if (p.c.empty()) {
    c.Problem(path, "needs at least one coefficient");
    p.c = {0.0};
  }
  return p;
}

Eigen::Matrix3d ToEigen(const Mat3<double>& R) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out(i, j) = R.m[i][j];
  }
  return out;
}

void ReadSegments(const Config& c, Model& m) {
  m.subject_name = c.String("subject.name");
  m.body_mass_kg = c.Number("subject.body_mass_kg", 20.0, 300.0);
  c.Number("subject.height_m", 1.0, 2.5);
  m.body_weight_N = m.body_mass_kg * kStandardGravity;
  for (int b = 0; b < kNumBodies; ++b) {
    if (b == kInsert) continue;
    const std::string p = std::string("subject.segments.") + BodyName(b);
    BodyInertia& body = m.bodies[b];
    body.mass_kg = m.body_mass_kg * c.Number(p + ".mass_fraction", 0.0, 1.0);
    body.p_BoBcm_B = c.Vector3(p + ".com_mm") * kMm;
    const Eigen::Vector3d k = c.Vector3(p + ".gyration_radii_mm") * kMm;
    body.inertia_Bcm_B = (body.mass_kg * k.cwiseProduct(k)).asDiagonal();
  }
  m.p_FoHip_F = c.Vector3("subject.landmarks.hip_center_femur_mm") * kMm;
  m.p_ToAnkle_T = c.Vector3("subject.landmarks.ankle_center_tibia_mm") * kMm;
  m.p_FootoGround_Foot = c.Vector3("subject.landmarks.foot_ground_point_foot_mm") * kMm;
  m.p_NoGround_N.setZero();  // ground origin at the foot-ground point
}

// Ligaments the implant family keeps (MODEL.md §6): a PCR knee has no ACL.
bool Retained(const std::string& implant_family, const std::string& bundle) {
  if (implant_family == "pcr") return bundle.rfind("acl_", 0) != 0;
  return true;
}

// The design family of the implant: the type for parametric designs, implant.family for an
// implant given by meshes (engine/implant_mesh.h).
std::string ImplantFamily(const Config& c, const std::string& type) {
  return type == "mesh" ? c.String("implant.family") : type;
}

// The contact geometry of the implant type (checked by BuildModel).
PcrImplantGeometry BuildImplantGeometry(const Config& c) {
  if (c.String("implant.type") == "mesh") {
    return BuildMeshImplant(MeshImplantParamsFromConfig(c)).geometry;
  }
  return BuildPcrImplant(PcrImplantParamsFromConfig(c));
}

void ReadSoftTissue(const Config& c, const std::string& implant_type, Model& m) {
  for (const std::string& name : c.Children("subject.ligaments")) {
    if (!Retained(implant_type, name)) continue;
    const std::string p = "subject.ligaments." + name;
    LigamentBundle lig;
    lig.name = name;
    lig.origin = {ParseBody(c, p + ".origin_body"), c.Vector3(p + ".origin_mm") * kMm};
    lig.insertion = {ParseBody(c, p + ".insertion_body"), c.Vector3(p + ".insertion_mm") * kMm};
    lig.law.stiffness_N_per_m = c.Number(p + ".stiffness_n_per_mm", 0.0, 1e5) / kMm;
    lig.law.reference_strain = c.Number(p + ".e1_strain", 1e-4, 0.5);
    lig.law.damping_s = c.Number(p + ".damping_s", 0.0, 1.0);
    // The reference-pose strain is turned into a slack length once the pose is known.
    lig.law.slack_length_m = c.Number(p + ".reference_pose_strain", -0.9, 0.9);
    m.ligaments.push_back(lig);
  }
  for (const std::string& name : c.Children("subject.muscles")) {
    const std::string p = "subject.muscles." + name;
    MuscleFibre f;
    f.name = name;
    f.group = ParseMuscleGroup(c, p + ".group");
    f.origin = {ParseBody(c, p + ".origin_body"), c.Vector3(p + ".origin_mm") * kMm};
    f.insertion = {ParseBody(c, p + ".insertion_body"), c.Vector3(p + ".insertion_mm") * kMm};
    f.share = c.Number(p + ".share", 0.0, 1.0);
    m.muscles.push_back(f);
  }
  // Wrap cylinders (engine/wrapping.h): every fibre of the named group wraps on its cylinder.
  for (const std::string& name : c.Children("subject.wrapping")) {
    const std::string p = "subject.wrapping." + name;
    if (!c.Bool(p + ".enabled")) continue;
    WrapCylinder cyl;
    cyl.name = name;
    cyl.body = ParseBody(c, p + ".body");
    cyl.p_BoC_B = c.Vector3(p + ".center_mm") * kMm;
    cyl.radius_m = c.Number(p + ".radius_mm", 1.0, 200.0) * kMm;
    const MuscleGroup g = ParseMuscleGroup(c, p + ".group");
    m.wrap_cylinders.push_back(cyl);
    for (MuscleFibre& f : m.muscles) {
      if (f.group == g) f.wrap_cylinder = static_cast<int>(m.wrap_cylinders.size()) - 1;
    }
  }
}

// What every activity has: co-contraction polynomials, the quadriceps controller's gains, the
// posture moments and the contralateral hip spring.
void ReadMusclesAndController(const Config& c, Model& m) {
  m.hamstrings_force_N = ParsePolynomial(c, "activity.hamstrings_poly_n");
  m.gastrocnemius_force_N = ParsePolynomial(c, "activity.gastrocnemius_poly_n");
  ControllerGains& g = m.controller;
  g.period_s = c.Number("activity.controller.period_s", 1e-5, 0.1);
  g.kp_N_per_deg = c.Number("activity.controller.kp_n_per_deg", 0.0, 1e6);
  g.ki_N_per_deg_s = c.Number("activity.controller.ki_n_per_deg_s", 0.0, 1e6);
  g.kd_N_s_per_deg = c.Number("activity.controller.kd_n_s_per_deg", 0.0, 1e6);
  g.kacc_N_s2_per_deg = c.Number("activity.controller.kacc_n_s2_per_deg", 0.0, 1e6);
  const std::string feedforward = c.String("activity.controller.feedforward");
  if (feedforward != "none" && feedforward != "inverse") {
    c.Problem("activity.controller.feedforward",
              "valid values are \"none\" (the PID alone) and \"inverse\" (the inverse "
              "solution's quadriceps force for the ground-up load, plus the PID)");
  }
  g.feedforward = feedforward == "inverse";
  g.feedforward_time_constant_s =
      c.Number("activity.controller.feedforward_time_constant_s", 0.0, 10.0);
  // Posture moments (docs/posture_moments.md): "static" or "none".
  auto posture = [&](const char* key) {
    const std::string value = c.String(key);
    if (value != "static" && value != "none") {
      c.Problem(key,
                "valid values are \"static\" (the joint's muscles hold the prescribed body) "
                "and \"none\" (the prescription alone holds it)");
    }
    return value == "static";
  };
  m.posture.hip = posture("activity.hip_moment");
  m.posture.ankle = posture("activity.ankle_moment");
  // The contralateral hip (MODEL.md §5.5): an ML spring and damper on the hip centre.
  m.hip_spring.stiffness_N_per_m =
      c.Number("activity.hip_spring.stiffness_n_per_mm", 0.0, 1e4) / kMm;
  m.hip_spring.damping_N_s_per_m =
      c.Number("activity.hip_spring.damping_n_s_per_mm", 0.0, 1e3) / kMm;
}

// A flexion-driven activity (deep knee bend): the ramp and the polynomials of flexion.
void ReadFlexionActivity(const Config& c, Model& m) {
  m.driver = ActivityDriver::kFlexion;
  FlexionProfile& f = m.flexion;
  f.start_deg = c.Number("activity.start_flexion_deg", -10.0, 160.0);
  f.end_deg = c.Number("activity.end_flexion_deg", -10.0, 160.0);
  f.duration_s = c.Number("activity.duration_s", 0.01, 1000.0);
  f.blend_s = c.Number("activity.blend_s", 0.0, f.duration_s / 2);
  PrescribedMotion& pm = m.motion;
  pm.tibia_lean_deg = ParsePolynomial(c, "activity.tibia_lean_poly_deg");
  // The trunk: the polynomial as given, or (balanced) solved once the pose is placed.
  const std::string trunk = c.String("activity.trunk");
  if (trunk != "prescribed" && trunk != "balanced") {
    c.Problem("activity.trunk",
              "valid values are \"prescribed\" (activity.trunk_flexion_poly_deg) and "
              "\"balanced\" (the centre of mass over the midfoot, engine/balance.h)");
  }
  pm.trunk_flexion_deg = ParsePolynomial(c, "activity.trunk_flexion_poly_deg");
  pm.foot_start_flexion_deg = c.Number("activity.foot_start_flexion_deg", -10.0, 160.0);
  pm.foot_rotation_deg[0] = ParsePolynomial(c, "activity.foot_rotation_x_poly_deg");
  pm.foot_rotation_deg[1] = ParsePolynomial(c, "activity.foot_rotation_y_poly_deg");
  pm.foot_rotation_deg[2] = ParsePolynomial(c, "activity.foot_rotation_z_poly_deg");
  ReadMusclesAndController(c, m);
}

// "<source>: <key> = <value>: <rule>" for a key whose value breaks a rule found here.
[[noreturn]] void Reject(const Config& c, const std::string& key, const std::string& rule) {
  throw ConfigError(c.entries().find(key)->second.source + ": " + key + " = " + c.Text(key) + ": " +
                    rule);
}

// A file named by key: relative paths resolve against the directory of the configuration
// file that set the key (against the working directory for --set and the embedded defaults).
std::string ResolvePath(const Config& c, const std::string& key) {
  const std::string value = c.String(key);
  if (value.empty()) Reject(c, key, "a measured activity needs this file");
  const std::filesystem::path path(value);
  if (path.is_absolute()) return value;
  const auto it = c.entries().find(key);
  const std::string& source = it->second.source;
  if (source == "--set" || Config::IsEmbeddedSource(source)) return value;
  return (std::filesystem::path(source).parent_path() / path).lexically_normal().string();
}

// A trial column by the name a key maps it to, times `key`_deg_per_unit when the activity has
// that key (the kinematics table's angles), resampled at times t (trial clock) through the
// filtered spline of the column; "" maps to nothing (zeros).
std::vector<double> MappedColumn(const Config& c, const TrialTable& table,
                                 const std::vector<double>& time, const std::string& key,
                                 double cutoff_hz, const std::vector<double>& t) {
  const std::string name = c.String(key);
  if (name.empty()) return std::vector<double>(t.size(), 0.0);
  std::vector<double> y = table.Column(name, key);
  const std::string scale_key = key + "_deg_per_unit";
  if (c.Has(scale_key)) {
    const double scale = c.Number(scale_key, -1e6, 1e6);
    if (scale == 0.0)
      Reject(c, scale_key, "must not be 0 (a sign and a unit factor, e.g. -57.2958)");
    for (double& v : y) v *= scale;
  }
  if (cutoff_hz > 0.0) {
    // The filter assumes uniform sampling: every interval within 1 % of the mean one.
    const double dt = (time.back() - time.front()) / (time.size() - 1);
    for (size_t i = 1; i < time.size(); ++i) {
      if (std::abs(time[i] - time[i - 1] - dt) > 0.01 * dt) {
        std::ostringstream rule;
        rule << "the low-pass filter needs uniformly sampled rows, but " << table.path << " steps "
             << time[i] - time[i - 1] << " s at data row " << i + 1 << " against a mean of " << dt
             << " s (set 0 to turn the filter off)";
        Reject(c, "activity.filter_cutoff_hz", rule.str());
      }
    }
    y = LowPassZeroPhase(y, dt, cutoff_hz);
  }
  const CubicSpline spline(time, y);
  std::vector<double> out(t.size());
  for (size_t i = 0; i < t.size(); ++i) out[i] = spline(t[i]);
  return out;
}

// The measured activity's loading (MODEL.md §7.1, docs/ground_up_loads.md): activity.load is
// "weights" (top-down) or "ground_reaction"; activity.ground_reaction.* names the force plates,
// the foot they load and the registration of the laboratory frame. A trial with plates has its
// ground reaction read (and written out) under either loading.
void ReadGroundLoad(const Config& c, Model& m, double start, double end) {
  const std::string load = c.String("activity.load");
  if (load == "weights") {
    m.load = ActivityLoad::kWeights;
  } else if (load == "ground_reaction") {
    m.load = ActivityLoad::kGroundReaction;
  } else {
    c.Problem("activity.load",
              "valid values are \"weights\" (the segment weights above the knee, top-down) and "
              "\"ground_reaction\" (the measured force plates, from the ground up)");
    return;
  }
  const std::string p = "activity.ground_reaction";
  if (c.String(p + ".csv").empty()) {
    if (m.load == ActivityLoad::kGroundReaction) {
      c.Problem(p + ".csv",
                "activity.load = \"ground_reaction\" needs the trial's force plates "
                "(ground_reaction.csv)");
    }
    return;
  }
  GroundReactionSource src;
  src.key_prefix = p;
  src.csv = ResolvePath(c, p + ".csv");
  src.foot = c.String(p + ".foot");
  if (src.foot != "right" && src.foot != "left") {
    c.Problem(p + ".foot", "valid values are \"right\" and \"left\" (the column prefix)");
    return;
  }
  std::stringstream plates(c.String(p + ".plates"));
  for (std::string plate; std::getline(plates, plate, ',');) {
    plate.erase(0, plate.find_first_not_of(' '));
    plate.erase(plate.find_last_not_of(' ') + 1);
    if (!plate.empty()) src.plates.push_back(plate);
  }
  src.contact_threshold_N = c.Number(p + ".contact_threshold_n", 1.0, 1e4);
  src.filter_cutoff_hz = c.Number("activity.filter_cutoff_hz", 0.0, 1e3);
  if (!c.String(p + ".markers_csv").empty()) src.markers_csv = ResolvePath(c, p + ".markers_csv");
  for (const std::string& key : {p + ".foot_kinematics_csv", std::string("activity.foot.csv")}) {
    if (c.String(key).empty()) continue;
    src.foot_csv = ResolvePath(c, key);
    break;
  }
  src.registration = c.String(p + ".registration");
  src.belt_velocity_lab_m_per_s = c.Vector3(p + ".belt_velocity_lab_m_per_s");
  src.start_s = start;
  src.end_s = end;
  try {
    m.ground_reaction = ReadGroundReaction(src, m);
  } catch (const ConfigError& e) {
    if (!c.collecting()) throw;
    c.Report(e.what());
    return;
  }
  if (m.load == ActivityLoad::kGroundReaction) {
    // The hip closure holds the upper chain: the upper body is no weight on the hip, the hip
    // spring's ML force is part of the measured load, and the hip posture moment passes the
    // muscles' pull on the pelvis on to the femur (docs/ground_up_loads.md).
    m.posture.hip = true;
    m.hip_spring = HipSpring{};
  }
}

// Co-contraction from EMG (activity.emg, docs/ground_up_loads.md): a group with a gain
// (N per volt of envelope) > 0 follows its column's linear envelope, the signal less its mean,
// rectified and passed through the zero-phase low-pass at envelope_cutoff_hz (Winter 2009,
// §9.2), times the gain. The gains are what calibration fits.
void ReadEmgCoContraction(const Config& c, Model& m, double start, double end) {
  const std::string p = "activity.emg";
  const double gains[2] = {c.Number(p + ".hamstrings_n_per_v", 0.0, 1e6),
                           c.Number(p + ".gastrocnemius_n_per_v", 0.0, 1e6)};
  if (gains[0] == 0.0 && gains[1] == 0.0) return;
  if (c.String(p + ".csv").empty()) {
    c.Problem(p + ".csv", "a gain of activity.emg is set, so the EMG table is needed");
    return;
  }
  const TrialTable table = ReadTrialTable(ResolvePath(c, p + ".csv"));
  const std::vector<double>& time = table.TimeColumn("time_s", p + ".csv");
  if (time.front() > start || time.back() < end) {
    Reject(c, p + ".csv",
           "its time_s does not cover the window [activity.start_s, activity.end_s]");
  }
  const double dt = (time.back() - time.front()) / (time.size() - 1);
  const double cutoff = c.Number(p + ".envelope_cutoff_hz", 0.1, 1e3);
  if (cutoff >= 0.5 / dt)
    Reject(c, p + ".envelope_cutoff_hz", "must lie below the Nyquist frequency");
  const char* groups[2] = {"hamstrings", "gastrocnemius"};
  for (int g = 0; g < 2; ++g) {
    if (gains[g] == 0.0) continue;
    const std::string key = p + "." + groups[g] + "_column";
    std::vector<double> y = table.Column(c.String(key), key);
    double mean = 0.0;
    for (double v : y) mean += v;
    mean /= static_cast<double>(y.size());
    for (double& v : y) v = std::abs(v - mean);
    y = LowPassZeroPhase(y, dt, cutoff);
    // Every tenth sample (120 Hz at 1200 Hz) carries the envelope's band in full.
    std::vector<double> t, f;
    for (size_t i = 0; i < y.size(); i += 10) {
      t.push_back(time[i]);
      f.push_back(gains[g] * std::max(0.0, y[i]));
    }
    CubicSpline& out = g == 0 ? m.timed.hamstrings_force_N : m.timed.gastrocnemius_force_N;
    if (!out.empty()) {
      c.Problem(key, std::string("the ") + groups[g] + " follow a time table already (activity." +
                         groups[g] + "_time_table_s_n): one source per group");
      continue;
    }
    out = CubicSpline(t, f);
  }
}

// A time-driven activity from a measured trial (MODEL.md §7): the knee flexion the controller
// tracks, the tibia's lean on the foot from the ankle angle, the foot's heel rise (optional
// second table) and the pelvis's flexion in ground from the sagittal chain
//   trunk = hip flexion - knee flexion + tibia lean in ground + trunk_flexion_offset_deg,
//   tibia lean in ground = heel rise - ankle plantar flexion,
// all in degrees (docs/activities.md).
void ReadMeasuredActivity(const Config& c, Model& m) {
  m.driver = ActivityDriver::kTime;
  TimedMotion& tm = m.timed;
  const TrialTable table = ReadTrialTable(ResolvePath(c, "activity.kinematics_csv"));
  // The trial's clock in s: the time column times its unit (1 for seconds; a cycle's duration
  // / 100 for a table over % of the cycle).
  std::vector<double> time =
      table.TimeColumn(c.String("activity.columns.time"), "activity.columns.time");
  const double time_scale = c.Number("activity.time_scale_s_per_unit", 0.0, 1e6);
  if (!(time_scale > 0.0)) Reject(c, "activity.time_scale_s_per_unit", "must be > 0");
  for (double& t : time) t *= time_scale;
  const double cutoff = c.Number("activity.filter_cutoff_hz", 0.0, 1e3);
  const double dt = (time.back() - time.front()) / (time.size() - 1);
  if (cutoff > 0.0 && cutoff >= 0.5 / dt) {
    std::ostringstream rule;
    rule << "must lie below the Nyquist frequency of " << table.path << " (" << 0.5 / dt << " Hz)";
    Reject(c, "activity.filter_cutoff_hz", rule.str());
  }
  // The window inside the data, and the mapped columns present: each problem is reported
  // (all of them when the configuration collects problems) before any column is read.
  const size_t problems_before = c.problems().size();
  std::ostringstream range;
  range << "the data of " << table.path << " span [" << time.front() << ", " << time.back()
        << "] s";
  const double start = c.Number("activity.start_s");
  const double end = c.Number("activity.end_s");
  if (start < time.front() || start >= time.back()) {
    c.Problem("activity.start_s", "outside the trial (" + range.str() + ")");
  }
  if (end <= start || end > time.back()) {
    c.Problem("activity.end_s",
              "must lie after activity.start_s and inside the trial (" + range.str() + ")");
  }
  std::string present;
  for (const std::string& n : table.names) present += (present.empty() ? "" : ", ") + n;
  for (const char* key : {"activity.columns.knee_flexion", "activity.columns.hip_flexion",
                          "activity.columns.ankle_plantar_flexion"}) {
    const std::string name = c.String(key);
    if (name.empty() && std::string(key) == "activity.columns.knee_flexion") {
      c.Problem(key, "the knee flexion must be mapped to a column");
    } else if (!name.empty() && !table.HasColumn(name)) {
      c.Problem(key, "no column \"" + name + "\" in " + table.path +
                         " (columns present: " + present + ")");
    }
  }
  if (c.problems().size() > problems_before) return;  // collecting: the rest needs them
  tm.trial_start_s = start;

  const std::vector<double> knee =
      MappedColumn(c, table, time, "activity.columns.knee_flexion", cutoff, time);
  const std::vector<double> hip =
      MappedColumn(c, table, time, "activity.columns.hip_flexion", cutoff, time);
  const std::vector<double> ankle =
      MappedColumn(c, table, time, "activity.columns.ankle_plantar_flexion", cutoff, time);
  // Heel rise from the foot's own table, on the leg table's clock.
  std::vector<double> heel(time.size(), 0.0);
  if (!c.String("activity.foot.csv").empty()) {
    const TrialTable foot = ReadTrialTable(ResolvePath(c, "activity.foot.csv"));
    const std::vector<double>& foot_time =
        foot.TimeColumn(c.String("activity.foot.time_column"), "activity.foot.time_column");
    if (foot_time.front() > start || foot_time.back() < end) {
      std::ostringstream rule;
      rule << "its time column spans [" << foot_time.front() << ", " << foot_time.back()
           << "] s, which does not cover the window [" << start << ", " << end
           << "] s of activity.start_s and activity.end_s";
      Reject(c, "activity.foot.csv", foot.path + ": " + rule.str());
    }
    heel = MappedColumn(c, foot, foot_time, "activity.foot.heel_rise_column", cutoff, time);
    const double offset = c.Number("activity.foot.heel_rise_offset_deg", -90.0, 90.0);
    for (double& h : heel) h -= offset;
  }
  // The upper body's centre of mass lies on the pelvis frame's +Y; for a data pelvis frame that
  // is tilted in quiet standing (JW's: -11.7 deg by the chain) the offset stands it upright.
  const double trunk_offset = c.Number("activity.trunk_flexion_offset_deg", -90.0, 90.0);
  std::vector<double> lean(time.size()), trunk(time.size());
  for (size_t i = 0; i < time.size(); ++i) {
    lean[i] = -ankle[i];
    trunk[i] = hip[i] - knee[i] + heel[i] + lean[i] + trunk_offset;
  }
  tm.desired_flexion_deg = CubicSpline(time, knee);
  tm.foot_heel_rise_deg = CubicSpline(time, heel);
  tm.tibia_lean_deg = CubicSpline(time, lean);
  tm.trunk_flexion_deg = CubicSpline(time, trunk);

  // Foot pivots: the heel at the ground origin, then the forefoot from the switch on.
  tm.p_FootoHeel_Foot = c.Vector3("activity.foot.heel_point_mm") * kMm;
  tm.p_FootoForefoot_Foot = c.Vector3("activity.foot.forefoot_point_mm") * kMm;
  const double pivot_switch = c.Number("activity.foot.pivot_switch_s");
  tm.pivot_switch_s = pivot_switch > start ? pivot_switch - start : 1e300;
  if (pivot_switch > end) tm.pivot_switch_s = 1e300;
  {
    const double heel_rad = -tm.foot_heel_rise_deg(std::min(pivot_switch, end)) * kDeg;
    const Eigen::Matrix3d R_NFoot = ToEigen(RotZ(heel_rad));
    const Eigen::Vector3d p_NoFoot_N = m.p_NoGround_N - R_NFoot * tm.p_FootoHeel_Foot;
    tm.p_NoForefoot_N = p_NoFoot_N + R_NFoot * tm.p_FootoForefoot_Foot;
  }

  // Upper-body weight shift windows (trial clock in the file, activity clock in the model).
  const std::vector<double> windows = c.Numbers("activity.torso_mass.windows_s");
  if (windows.size() % 2 != 0) {
    Reject(c, "activity.torso_mass.windows_s",
           "expected pairs [start, end, start, end, ...] of trial time, s");
  }
  for (size_t i = 0; i < windows.size(); i += 2) {
    if (windows[i + 1] <= windows[i]) {
      Reject(c, "activity.torso_mass.windows_s", "every window must end after it starts");
    }
    m.torso_mass.windows_s.push_back({windows[i] - start, windows[i + 1] - start});
  }
  m.torso_mass.factor = c.Number("activity.torso_mass.factor", 0.0, 10.0);
  m.torso_mass.ramp_s = c.Number("activity.torso_mass.ramp_s", 0.0, 1.0);

  // Co-contraction tables [t0, F0, t1, F1, ...] of trial time (s) and force (N).
  for (const char* group : {"hamstrings", "gastrocnemius"}) {
    const std::string key = std::string("activity.") + group + "_time_table_s_n";
    const std::vector<double> table = c.Numbers(key);
    if (table.empty()) continue;
    if (table.size() % 2 != 0 || table.size() < 4) {
      Reject(c, key, "expected pairs [time_s, force_n, ...], at least two");
    }
    std::vector<double> t, f;
    for (size_t i = 0; i < table.size(); i += 2) {
      if (!t.empty() && !(table[i] > t.back())) Reject(c, key, "times must increase strictly");
      t.push_back(table[i]);
      f.push_back(table[i + 1]);
    }
    if (t.front() > start || t.back() < end) {
      Reject(c, key, "the table's times must cover the window [activity.start_s, activity.end_s]");
    }
    (std::string(group) == "hamstrings" ? tm.hamstrings_force_N : tm.gastrocnemius_force_N) =
        CubicSpline(t, f);
  }

  ReadEmgCoContraction(c, m, start, end);

  // The flexion profile keeps the start flexion (initial pose) and the window's length.
  m.flexion.start_deg = tm.desired_flexion_deg(start);
  m.flexion.end_deg = tm.desired_flexion_deg(end);
  m.flexion.duration_s = end - start;
  m.flexion.blend_s = 0.0;
  ReadMusclesAndController(c, m);
  ReadGroundLoad(c, m, start, end);
}

void ReadActivity(const Config& c, Model& m) {
  const std::string type = c.String("activity.type");
  if (type == "measured") {
    ReadMeasuredActivity(c, m);
  } else {
    ReadFlexionActivity(c, m);
  }
  if (m.controller.feedforward && m.load != ActivityLoad::kGroundReaction) {
    c.Problem("activity.controller.feedforward",
              "\"inverse\" needs activity.load = \"ground_reaction\" (the knee's load that the "
              "feed-forward balances comes from the force plates)");
  }
}

// activity.trunk = "balanced" (engine/balance.h): the trunk flexion that keeps the centre of
// mass over the midfoot, solved at the nominal pose (the initial placement with its flexion
// replaced) on a 1 deg grid of knee flexion over the activity's range and 5 deg beyond it,
// then fitted by the lowest-degree polynomial of flexion (at most 10) within 0.1 deg of every
// grid value, or the closest of them (0.14 deg for the default bend; beyond 0.5 deg: refused).
// Near full extension the knee centre lies behind the midfoot (44 mm standing, reference
// subject), and a centre of mass over the midfoot would hang the weights ahead of the knee,
// extending it with nothing but the quadriceps to hold it: there the target is the knee's
// neutral point (KneeNeutralCentreOfMass), with a smooth minimum of width 10 mm between the
// two. The kinematics reads the fit as the prescribed trunk.
void SetBalancedTrunk(const Config& c, Model& m) {
  constexpr double kMarginDeg = 5.0, kMinTrunkDeg = -30.0, kMaxTrunkDeg = 90.0;
  constexpr double kFitToleranceDeg = 0.1, kMaxFitErrorDeg = 0.5, kSmoothingM = 10e-3;
  const double lo = std::min(m.flexion.start_deg, m.flexion.end_deg) - kMarginDeg;
  const double hi = std::max(m.flexion.start_deg, m.flexion.end_deg) + kMarginDeg;
  const int n = static_cast<int>(std::ceil(hi - lo)) + 1;
  std::vector<double> flexion(n), trunk(n);
  VectorQ q = m.q_initial;
  for (int i = 0; i < n; ++i) {
    flexion[i] = lo + (hi - lo) * i / (n - 1);
    q[kKneeFlexion] = flexion[i] * kDeg;
    const double neutral = KneeNeutralCentreOfMass(m, q);
    const double target = 0.5 * (neutral - std::hypot(neutral, kSmoothingM));  // min(0, neutral)
    const TrunkBalance balance = SolveBalancedTrunk(m, q, target);
    trunk[i] = balance.trunk_deg;
    if (!(trunk[i] >= kMinTrunkDeg && trunk[i] <= kMaxTrunkDeg)) {
      std::ostringstream rule;
      rule << "at " << flexion[i] << " deg of knee flexion no trunk flexion within ["
           << kMinTrunkDeg << ", " << kMaxTrunkDeg
           << "] deg brings the centre of mass over the midfoot (";
      if (std::isnan(trunk[i])) {
        rule << "the upper body's centre of mass would have to lie " << balance.reach_ratio
             << " times its distance from the hip ahead of it";
      } else {
        rule << "it needs " << trunk[i] << " deg";
      }
      rule << "); use \"prescribed\" with activity.trunk_flexion_poly_deg";
      Reject(c, "activity.trunk", rule.str());
    }
  }
  const PolynomialCurveFit fit = FitPolynomialCurve(flexion, trunk, kFitToleranceDeg, 10);
  if (fit.max_error > kMaxFitErrorDeg) {
    std::ostringstream rule;
    rule << "the balanced trunk is not a smooth function of knee flexion: a polynomial misses "
            "it by "
         << fit.max_error << " deg at " << fit.worst_x
         << " deg (a kink in the prescribed foot rotation?); use \"prescribed\"";
    Reject(c, "activity.trunk", rule.str());
  }
  m.motion.trunk_flexion_deg = fit.polynomial;
}

// Reference positions the activity needs from the initial pose: the hip spring's rest point.
void SetActivityReferences(Model& m) {
  std::array<Mat3<double>, kNumBodies> R;
  std::array<Vec3<double>, kNumBodies> p;
  BodyPoses<double>(m, m.q_initial.data(), 0.0, R, p);
  m.hip_spring.z0_m = p[kPelvis].z;
}

void ReadSolver(const Config& c, Model& m) {
  SolverSettings& s = m.solver;
  const std::string integrator = c.String("solver.integrator");
  if (integrator == "rosenbrock2") {
    s.integrator = IntegratorKind::kRosenbrock2;
  } else if (integrator == "dormand_prince45") {
    s.integrator = IntegratorKind::kDormandPrince45;
  } else {
    c.Problem("solver.integrator", "valid integrators are rosenbrock2, dormand_prince45");
  }
  s.relative_tolerance = c.Number("solver.relative_tolerance", 1e-12, 0.1);
  s.absolute_tolerance = c.Number("solver.absolute_tolerance", 1e-15, 0.1);
  s.absolute_tolerance_speed = c.Number("solver.absolute_tolerance_speed", 1e-15, 10.0);
  s.max_step_s = c.Number("solver.max_step_s", 1e-7, 1.0);
  s.output_interval_s = c.Number("solver.output_interval_s", 1e-5, 10.0);
  s.settle = c.Bool("solver.settle");
  s.settle_force_tolerance_N = c.Number("solver.settle_force_tolerance_n", 1e-6, 1e3);
  s.settle_moment_tolerance_N_m = c.Number("solver.settle_moment_tolerance_n_m", 1e-6, 1e2);
  s.max_penetration_m = c.Number("solver.guards.max_penetration_mm", 0.01, 100.0) * kMm;
  s.max_flexion_error_deg = c.Number("solver.guards.max_flexion_error_deg", 0.1, 180.0);
  s.max_wall_time_s = c.Number("solver.guards.max_wall_time_s", 0.1, 1e6);
}

// Applies a rigid rotation about the body origin to a cloud and a surface placement.
void RotateCloud(PointCloud& cloud, const Eigen::Matrix3d& R) {
  for (int i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = R * Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]);
    cloud.x[i] = p.x();
    cloud.y[i] = p.y();
    cloud.z[i] = p.z();
  }
  cloud.UpdateBounds();
}

void BuildImplant(const Config& c, Model& m, PcrImplantGeometry& geometry, SharedParts* shared) {
  geometry = shared ? *shared->ImplantGeometry(SharedParts::ImplantGeometryKey(c),
                                               [&] { return BuildImplantGeometry(c); })
                    : BuildImplantGeometry(c);
  // Surgical placement (MODEL.md §6). Tray: internal/external rotation about Y, then
  // varus (+ lowers the medial side, about -X), then posterior slope (+ raises the anterior
  // edge, about +Z). Femoral component: external rotation (+) about -Y.
  const double slope = c.Number("implant.placement.tibial_slope_deg", -20.0, 20.0) * kDeg;
  const double varus = c.Number("implant.placement.tibial_varus_deg", -15.0, 15.0) * kDeg;
  const double tibial_rot = c.Number("implant.placement.tibial_rotation_deg", -30.0, 30.0) * kDeg;
  const double femoral_rot = c.Number("implant.placement.femoral_rotation_deg", -20.0, 20.0) * kDeg;
  m.R_TI = ToEigen(RotY(tibial_rot) * RotX(-varus) * RotZ(slope));
  m.p_ToIo_T.setZero();
  const Eigen::Matrix3d R_FC = ToEigen(RotY(-femoral_rot));

  const double e_mpa = c.Number("implant.material.youngs_modulus_mpa", 1.0, 1e6);
  const double nu = c.Number("implant.material.poisson_ratio", 0.0, 0.499);
  const double damping = c.Number("implant.material.damping_s_per_m", 0.0, 1e3);
  // The polyethylene layer under each contact: the insert for the tibiofemoral pairs, the
  // patellar button for the patellofemoral one.
  ContactMaterial material =
      ContactMaterial::FromLayer(e_mpa * 1e6, nu, geometry.insert_thickness_m, damping);
  ContactMaterial button =
      ContactMaterial::FromLayer(e_mpa * 1e6, nu, geometry.patella_thickness_m, damping);
  // Friction of the bearing couple on every articulation (MODEL.md §5.4, docs/contact.md).
  const double mu = c.Number("implant.material.friction_coefficient", 0.0, 1.0);
  const double v_eps = c.Number("implant.material.friction_velocity_mm_per_s", 1e-3, 1e3) * 1e-3;
  for (ContactMaterial* mat : {&material, &button}) {
    mat->friction_coefficient = mu;
    mat->friction_velocity_m_per_s = v_eps;
  }

  ContactPair lateral{
      "tf_lateral", kFemur, kInsert, geometry.femur_lateral, geometry.plateau_lateral, material};
  ContactPair medial{"tf_medial", kFemur, kInsert, geometry.femur_medial, geometry.plateau_medial,
                     material};
  ContactPair pf{"patellofemoral",      kPatella,          kFemur,
                 geometry.patella_dome, geometry.trochlea, button};
  RotateCloud(lateral.cloud, R_FC);
  RotateCloud(medial.cloud, R_FC);
  pf.surface.R_BS = R_FC * pf.surface.R_BS;
  pf.surface.p_BoSo_B = R_FC * pf.surface.p_BoSo_B;
  m.contacts = {lateral, medial, pf};

  // Insert body: a thin slab on the tray.
  BodyInertia& insert = m.bodies[kInsert];
  insert.mass_kg = 0.0005 * m.body_mass_kg;
  insert.p_BoBcm_B = Eigen::Vector3d(0.0, 0.5 * geometry.insert_thickness_m, 0.0);
  const double r = 0.025;  // m, radius of gyration of a 70 x 50 mm plate
  insert.inertia_Bcm_B = Eigen::Matrix3d::Identity() * insert.mass_kg * r * r;
}

// Mean length (m) of the bundles between the patella and the tibia, the patellar ligament, at
// q; 0 when the subject has none.
double PatellarLigamentLength(const Model& m, const VectorQ& q) {
  std::array<Mat3<double>, kNumBodies> R;
  std::array<Vec3<double>, kNumBodies> p;
  BodyPoses<double>(m, q.data(), 0.0, R, p);
  auto point = [&](const Attachment& a) -> Eigen::Vector3d {
    return Eigen::Vector3d(p[a.body].x, p[a.body].y, p[a.body].z) + ToEigen(R[a.body]) * a.p_B;
  };
  double sum = 0.0;
  int n = 0;
  for (const LigamentBundle& b : m.ligaments) {
    const bool patellar = (b.origin.body == kPatella && b.insertion.body == kTibia) ||
                          (b.origin.body == kTibia && b.insertion.body == kPatella);
    if (!patellar) continue;
    sum += (point(b.insertion) - point(b.origin)).norm();
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

// Zero patella height: the patella translates along its own X (towards the femur is -X)
// until the dome just touches the trochlea.
void TouchTrochlea(const Model& m, VectorQ& q) {
  const ContactPair& pf = m.contacts[2];
  const Eigen::Vector3d x_F =
      Eigen::AngleAxisd(q[kPfFlexion], Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitX();
  for (int it = 0; it < 30; ++it) {
    const double d = DeepestPoint(m, pf, q);
    if (std::abs(d) < 1e-7) break;
    VectorQ qp = q;
    qp.segment<3>(kPfTx) += 1e-6 * x_F;
    const double slope = (DeepestPoint(m, pf, qp) - d) / 1e-6;
    if (slope == 0.0) break;
    q.segment<3>(kPfTx) -= (d / slope) * x_F;
  }
}

// Zero femur height: at the given flexion (rad), with no axial rotation, choose adduction and
// the superior translation so that both condyles just touch their plateaus. Then zero patella
// height. Without `extension` the patella starts at the implant's reference pose on the
// femur, its pose at full extension. With it (settling's first start at a flexed knee) it is
// first carried along the trochlea: turned about the trochlear axis (femoral Z through the
// trochlea's chart origin), as it rides the groove in a bend, by the angle that keeps the
// patellar ligament at its length in the extension placement `extension` (the ligament's
// length changes little from 30 to 110 deg in a weight-bearing lunge in vivo, PubMed Central
// PMC1945121), or the angle that comes closest to it within the knee's flexion. The patella turns
// with its orbit, so it starts over-flexed (by ~30 deg at 90 deg) and settling turns it back. Deep
// in flexion the extension pose leaves the patella tens of millimetres from the groove it should
// sit in.
VectorQ PlaceComponents(const Config& c, const PcrImplantGeometry& geometry, const Model& m,
                        double flexion, const VectorQ* extension) {
  VectorQ q = VectorQ::Zero();
  q[kKneeFlexion] = flexion;
  const PcrReferencePoses poses = PcrImplantReferencePoses(geometry);
  const Eigen::Vector3d p_IF = poses.p_IoFo_I;
  const Eigen::Vector3d p_TF = m.p_ToIo_T + m.R_TI * p_IF;
  q[kKneeTx] = p_TF.x();
  q[kKneeTy] = p_TF.y();
  q[kKneeTz] = p_TF.z();
  q[kPfTx] = poses.p_FoPo_F.x();
  q[kPfTy] = poses.p_FoPo_F.y() + c.Number("implant.placement.patellar_height_mm", -30, 30) * kMm;
  q[kPfTz] = poses.p_FoPo_F.z();

  const ContactPair& lat = m.contacts[0];
  const ContactPair& med = m.contacts[1];
  // Newton on (lateral depth, medial depth) = 0 over (adduction, ty), finite differences.
  for (int it = 0; it < 30; ++it) {
    const double dl = DeepestPoint(m, lat, q), dm = DeepestPoint(m, med, q);
    if (std::abs(dl) < 1e-7 && std::abs(dm) < 1e-7) break;
    Eigen::Matrix2d J;
    const double h[2] = {1e-5, 1e-6};
    const int idx[2] = {kKneeAdduction, kKneeTy};
    for (int j = 0; j < 2; ++j) {
      VectorQ qp = q;
      qp[idx[j]] += h[j];
      J(0, j) = (DeepestPoint(m, lat, qp) - dl) / h[j];
      J(1, j) = (DeepestPoint(m, med, qp) - dm) / h[j];
    }
    const Eigen::Vector2d step = J.fullPivLu().solve(Eigen::Vector2d(-dl, -dm));
    q[kKneeAdduction] += step[0];
    q[kKneeTy] += step[1];
  }
  const double target = extension ? PatellarLigamentLength(m, *extension) : 0.0;
  if (!extension || target == 0.0 || flexion == 0.0) {
    TouchTrochlea(m, q);
    return q;
  }
  // The patella on the groove at patellar flexion phi (rad, negative as the knee flexes).
  const Eigen::Vector3d axis = geometry.trochlea.p_BoSo_B;
  const Eigen::Vector3d p0 = extension->segment<3>(kPfTx);
  auto on_groove = [&](double phi) {
    VectorQ g = q;
    g.segment<3>(kPfTx) = axis + Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()) * (p0 - axis);
    g[kPfFlexion] = phi;
    TouchTrochlea(m, g);
    return g;
  };
  // From phi = 0 towards -|flexion| in 1 deg steps, the first step at which the ligament is no
  // longer longer than at extension, then bisection within that step. The length is not
  // monotonic in phi everywhere (the dome meets the trochlea's edges), hence the scan. Where it
  // never gets that short, the step of the smallest difference.
  const double step = kDeg, span = std::abs(flexion);
  const int steps = static_cast<int>(std::ceil(span / step));
  double best_phi = 0.0, best_gap = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= steps; ++k) {
    const double phi = -std::min(k * step, span);
    const double gap = PatellarLigamentLength(m, on_groove(phi)) - target;
    if (std::abs(gap) < best_gap) {
      best_gap = std::abs(gap);
      best_phi = phi;
    }
    if (gap > 0.0 || k == 0) continue;
    double lo = phi, hi = -std::min((k - 1) * step, span);  // L(lo) <= target < L(hi)
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (PatellarLigamentLength(m, on_groove(mid)) > target ? hi : lo) = mid;
    }
    return on_groove(0.5 * (lo + hi));
  }
  return on_groove(best_phi);
}

// The pose at which the reference-pose strains hold (subject.reference_pose): the placement at
// full extension (placed = true), whatever the activity's initial flexion, so that a subject's
// slack lengths do not depend on the activity; or coordinates given in the configuration.
struct ReferencePoseSpec {
  bool placed = true;
  VectorQ q = VectorQ::Zero();
};

ReferencePoseSpec ReadReferencePose(const Config& c) {
  const std::string p = "subject.reference_pose";
  ReferencePoseSpec spec;
  const std::string source = c.String(p + ".source");
  if (source != "placed" && source != "given") {
    c.Problem(p + ".source", "valid sources are placed, given");
  }
  spec.placed = source != "given";
  const Eigen::Vector3d knee_deg = c.Vector3(p + ".knee_angles_deg");
  const Eigen::Vector3d knee_mm = c.Vector3(p + ".knee_translation_mm");
  const Eigen::Vector3d pf_deg = c.Vector3(p + ".pf_angles_deg");
  const Eigen::Vector3d pf_mm = c.Vector3(p + ".pf_translation_mm");
  spec.q.segment<3>(kKneeFlexion) = knee_deg * kDeg;
  spec.q.segment<3>(kKneeTx) = knee_mm * kMm;
  spec.q.segment<3>(kPfFlexion) = pf_deg * kDeg;
  spec.q.segment<3>(kPfTx) = pf_mm * kMm;
  return spec;
}

// Slack lengths from the strains at the reference pose.
void SetSlackLengths(Model& m) {
  Workspace ws(m);
  ws.q = m.q_reference;
  ws.u.setZero();
  ComputeKinematics(m, ws);
  for (LigamentBundle& lig : m.ligaments) {
    const double strain = lig.law.slack_length_m;  // held the reference-pose strain
    const double length = (PointPosition(ws, lig.insertion) - PointPosition(ws, lig.origin)).norm();
    lig.law.slack_length_m = SlackLengthFromReferenceStrain(length, strain);
  }
}

}  // namespace

const char* BodyName(int body) {
  static const char* names[kNumBodies] = {"foot", "tibia", "insert", "femur", "patella", "pelvis"};
  return names[body];
}

const char* CoordinateName(int coordinate) {
  static const char* names[kNq] = {"knee_flexion", "knee_adduction", "knee_rotation", "knee_tx",
                                   "knee_ty",      "knee_tz",        "pf_flexion",    "pf_tilt",
                                   "pf_spin",      "pf_tx",          "pf_ty",         "pf_tz"};
  return names[coordinate];
}

double DeepestPoint(const Model& model, const ContactPair& pair, const VectorQ& q) {
  std::array<Mat3<double>, kNumBodies> R;
  std::array<Vec3<double>, kNumBodies> p;
  BodyPoses<double>(model, q.data(), 0.0, R, p);
  const Eigen::Matrix3d R_NB = ToEigen(R[pair.surface_body]);
  const Eigen::Matrix3d R_NC = ToEigen(R[pair.cloud_body]);
  const Eigen::Vector3d p_NB(p[pair.surface_body].x, p[pair.surface_body].y,
                             p[pair.surface_body].z);
  const Eigen::Vector3d p_NC(p[pair.cloud_body].x, p[pair.cloud_body].y, p[pair.cloud_body].z);
  const Eigen::Matrix3d R_BC = R_NB.transpose() * R_NC;
  const Eigen::Vector3d p_BoCo_B = R_NB.transpose() * (p_NC - p_NB);
  return DeepestPenetration(pair.cloud, pair.surface, R_BC, p_BoCo_B);
}

Model BuildModel(const Config& c, SharedParts* shared) {
  Model m;
  try {
    ReadSegments(c, m);
    const std::string type = c.String("implant.type");
    ReadSoftTissue(c, ImplantFamily(c, type), m);
    const ReferencePoseSpec reference_pose = ReadReferencePose(c);
    ReadActivity(c, m);
    ReadSolver(c, m);
    if (type != "pcr" && type != "mesh") {
      c.Problem("implant.type", "only \"pcr\" and \"mesh\" are implemented");
    }
    // Geometry and placement need valid values: stop here with every problem found so far.
    c.ThrowIfProblems();
    PcrImplantGeometry geometry;
    BuildImplant(c, m, geometry, shared);
    m.q_extension = PlaceComponents(c, geometry, m, 0.0, nullptr);
    m.q_initial = PlaceComponents(c, geometry, m, m.flexion.start_deg * kDeg, nullptr);
    m.q_initial_on_groove =
        PlaceComponents(c, geometry, m, m.flexion.start_deg * kDeg, &m.q_extension);
    m.q_reference = reference_pose.placed ? m.q_extension : reference_pose.q;
    if (m.driver == ActivityDriver::kFlexion && c.String("activity.trunk") == "balanced") {
      SetBalancedTrunk(c, m);
    }
    SetSlackLengths(m);
    SetActivityReferences(m);
  } catch (const ConfigError& e) {
    if (!c.collecting()) throw;
    c.Report(e.what());  // the problems thrown above, or one found beyond the value checks
  }
  c.ThrowIfProblems();
  return m;
}

}  // namespace genu
