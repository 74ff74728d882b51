#include "model/build_steps.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "engine/ground_reaction.h"
#include "engine/kinematics.h"
#include "engine/small_matrix.h"
#include "model/balance.h"
#include "model/ground_reaction_reader.h"
#include "model/trial_table.h"

namespace genu {
namespace build {
namespace {

[[noreturn]] void Reject(const Config& c, const std::string& key, const std::string& rule);

// A flexion-driven activity (deep knee bend): the ramp and the polynomials of flexion.
void ReadFlexionActivity(const Config& c, Model& m) {
  m.driver = ActivityDriver::kFlexion;
  FlexionProfile& f = m.flexion;
  f.start_deg = c.Number("activity.start_flexion_deg");
  f.end_deg = c.Number("activity.end_flexion_deg");
  f.duration_s = c.Number("activity.duration_s");
  f.turn_around = c.Bool("activity.turn_around");
  f.return_deg = c.Number("activity.return_flexion_deg");
  f.blend_s = c.Number("activity.blend_s", 0.0, f.duration_s / (f.turn_around ? 4 : 2));
  PrescribedMotion& pm = m.motion;
  pm.tibia_lean_deg = ParsePolynomial(c, "activity.tibia_lean_poly_deg");
  // The trunk: the polynomial as given, or (balanced) solved once the pose is placed.
  const std::string trunk = c.String("activity.trunk");
  if (trunk != "prescribed" && trunk != "balanced") {
    c.Problem("activity.trunk",
              "valid values are \"prescribed\" (activity.trunk_flexion_poly_deg) and "
              "\"balanced\" (the centre of mass over the midfoot, model/balance.h)");
  }
  pm.trunk_flexion_deg = ParsePolynomial(c, "activity.trunk_flexion_poly_deg");
  pm.foot_start_flexion_deg = c.Number("activity.foot_start_flexion_deg");
  pm.foot_rotation_deg[0] = ParsePolynomial(c, "activity.foot_rotation_x_poly_deg");
  pm.foot_rotation_deg[1] = ParsePolynomial(c, "activity.foot_rotation_y_poly_deg");
  pm.foot_rotation_deg[2] = ParsePolynomial(c, "activity.foot_rotation_z_poly_deg");
  pm.heel_lift_deg = c.Number("activity.heel_lift.angle_deg");
  pm.heel_lift_start_deg = c.Number("activity.heel_lift.start_flexion_deg");
  pm.heel_lift_full_deg = c.Number("activity.heel_lift.full_flexion_deg");
  if (pm.heel_lift_deg != 0.0 && !(pm.heel_lift_full_deg > pm.heel_lift_start_deg)) {
    Reject(c, "activity.heel_lift.full_flexion_deg",
           "must lie above activity.heel_lift.start_flexion_deg (the lift grows between them)");
  }
  pm.p_FootoForefoot_Foot = c.Vector3("activity.foot.forefoot_point_mm") * kMetresPerMm;
  ReadCoContractionPolynomials(c, m);
  ReadController(c, m);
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
    const double scale = c.Number(scale_key);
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
        Reject(c, "activity.filter_cutoff_Hz", rule.str());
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
  src.contact_threshold_N = c.Number(p + ".contact_threshold_N");
  src.filter_cutoff_Hz = c.Number("activity.filter_cutoff_Hz");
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
// rectified and passed through the zero-phase low-pass at envelope_cutoff_Hz (Winter 2009,
// §9.2), times the gain. The gains are what calibration fits.
void ReadEmgCoContraction(const Config& c, Model& m, double start, double end) {
  const std::string p = "activity.emg";
  const double gains[2] = {c.Number(p + ".hamstrings_N_per_V"),
                           c.Number(p + ".gastrocnemius_N_per_V")};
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
  const double cutoff = c.Number(p + ".envelope_cutoff_Hz");
  if (cutoff >= 0.5 / dt)
    Reject(c, p + ".envelope_cutoff_Hz", "must lie below the Nyquist frequency");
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
                         groups[g] + "_time_table_s_N): one source per group");
      continue;
    }
    out = CubicSpline(t, f);
  }
}

constexpr double kNever = 1e300;  // a switch time that never comes

// The time-driven foot's pivots (TimedMotion): the heel at the ground origin until switch_s
// (activity clock; kNever: no switch), the forefoot from then on, left where the foot puts it
// at the switch (the foot's pose at trial time at_trial_s) so that the pose stays continuous.
// A switch at the start (0) is a forefoot-first contact (stair descent): the forefoot point is
// the pivot at the origin.
void SetFootPivots(const Config& c, double switch_s, double at_trial_s, Model& m) {
  TimedMotion& tm = m.timed;
  tm.p_FootoHeel_Foot = c.Vector3("activity.foot.heel_point_mm") * kMetresPerMm;
  tm.p_FootoForefoot_Foot = c.Vector3("activity.foot.forefoot_point_mm") * kMetresPerMm;
  tm.pivot_switch_s = switch_s;
  if (switch_s <= 0.0) {
    tm.p_WoForefoot_W = m.p_WoGround_W;
    return;
  }
  const Eigen::Matrix3d R_WFoot = ToEigen(RotZ(-tm.foot_heel_rise_deg(at_trial_s) * kRadPerDeg));
  const Eigen::Vector3d p_WoFoot_W = m.p_WoGround_W - R_WFoot * tm.p_FootoHeel_Foot;
  tm.p_WoForefoot_W = p_WoFoot_W + R_WFoot * tm.p_FootoForefoot_Foot;
}

// Upper-body weight shift (MODEL.md §5.5): key holds pairs [start, end, ...] in `unit`; each is
// (value + offset) * scale s of activity time.
void ReadTorsoMass(const Config& c, const std::string& key, const char* unit, double offset,
                   double scale, Model& m) {
  const std::vector<double> windows = c.Numbers(key);
  if (windows.size() % 2 != 0) {
    Reject(c, key, std::string("expected pairs [start, end, start, end, ...] of ") + unit);
  }
  for (size_t i = 0; i < windows.size(); i += 2) {
    if (windows[i + 1] <= windows[i]) Reject(c, key, "every window must end after it starts");
    m.torso_mass.windows_s.push_back(
        {(windows[i] + offset) * scale, (windows[i + 1] + offset) * scale});
  }
  m.torso_mass.factor = c.Number("activity.torso_mass.factor");
  m.torso_mass.ramp_s = c.Number("activity.torso_mass.ramp_s");
}

// A curve over activity %: pairs [pct, value, ...] from 0 to 100 % as a C2 cubic spline of
// activity time (s) through them. It starts at rest (zero slope: the settled start), and ends
// at rest with rest_at_end; otherwise its end is natural.
CubicSpline PctTable(const Config& c, const std::string& key, double duration_s, bool rest_at_end) {
  const std::vector<double> v = c.Numbers(key);
  if (v.size() % 2 != 0 || v.size() < 4) {
    Reject(c, key, "expected pairs [activity %, value, ...], at least two");
  }
  if (v.front() != 0.0 || v[v.size() - 2] != 100.0) {
    Reject(c, key, "the table must run from 0 to 100 % of the activity");
  }
  std::vector<double> t, y;
  for (size_t i = 0; i < v.size(); i += 2) {
    if (!t.empty() && !(v[i] > v[i - 2])) Reject(c, key, "activity % must increase strictly");
    t.push_back(v[i] / 100.0 * duration_s);
    y.push_back(v[i + 1]);
  }
  return CubicSpline(t, y, 0.0, rest_at_end ? 0.0 : std::numeric_limits<double>::quiet_NaN());
}

// A synthetic time-driven activity from tables over activity % (stair descent and ascent,
// gait; docs/activities.md): the desired flexion, the tibia's lean and the trunk's flexion in
// ground, the heel rise, the pelvis's rotation about SI, the co-contraction, the foot's pivots
// and the torso-mass windows. The tibia's lean on the foot is its lean in ground less the heel
// rise, resampled every 0.25 % of the activity.
void ReadTableActivity(const Config& c, Model& m) {
  m.driver = ActivityDriver::kTime;
  TimedMotion& tm = m.timed;
  tm.trial_start_s = 0.0;
  const double T = c.Number("activity.duration_s");
  const bool rest = c.Bool("activity.ends_at_rest");
  auto table = [&](const char* name) {
    return PctTable(c, std::string("activity.") + name, T, rest);
  };
  tm.desired_flexion_deg = table("flexion_table_pct_deg");
  tm.foot_heel_rise_deg = table("heel_rise_table_pct_deg");
  tm.trunk_flexion_deg = table("trunk_flexion_table_pct_deg");  // replaced when balanced
  const std::string trunk = c.String("activity.trunk");
  if (trunk != "prescribed" && trunk != "balanced") {
    c.Problem("activity.trunk",
              "valid values are \"prescribed\" (activity.trunk_flexion_table_pct_deg) and "
              "\"balanced\" (the centre of mass over the midfoot at every instant)");
  }
  if (!c.Numbers("activity.pelvis_rotation_table_pct_deg").empty()) {
    tm.pelvis_rotation_deg = table("pelvis_rotation_table_pct_deg");
  }
  tm.hamstrings_force_N = table("hamstrings_table_pct_N");
  tm.gastrocnemius_force_N = table("gastrocnemius_table_pct_N");
  const CubicSpline lean_in_ground = table("tibia_lean_table_pct_deg");
  constexpr int kSamples = 400;
  std::vector<double> t(kSamples + 1), lean(kSamples + 1);
  for (int i = 0; i <= kSamples; ++i) {
    t[i] = T * i / kSamples;
    lean[i] = lean_in_ground(t[i]) - tm.foot_heel_rise_deg(t[i]);
  }
  const double end_rate = lean_in_ground.Evaluate(T).rate - tm.foot_heel_rise_deg.Evaluate(T).rate;
  tm.tibia_lean_deg = CubicSpline(t, lean, 0.0, end_rate);

  const double pivot_switch_pct = c.Number("activity.foot.pivot_switch_pct");
  const bool switches = pivot_switch_pct >= 0.0 && pivot_switch_pct <= 100.0;
  SetFootPivots(c, switches ? pivot_switch_pct / 100.0 * T : kNever,
                switches ? pivot_switch_pct / 100.0 * T : T, m);
  ReadTorsoMass(c, "activity.torso_mass.windows_pct", "activity %", 0.0, T / 100.0, m);

  m.flexion.start_deg = tm.desired_flexion_deg(0.0);
  m.flexion.end_deg = tm.desired_flexion_deg(T);
  m.flexion.duration_s = T;
  m.flexion.blend_s = 0.0;
  ReadController(c, m);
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
  const double time_scale = c.Number("activity.time_scale_s_per_unit");
  if (!(time_scale > 0.0)) Reject(c, "activity.time_scale_s_per_unit", "must be > 0");
  for (double& t : time) t *= time_scale;
  const double cutoff = c.Number("activity.filter_cutoff_Hz");
  const double dt = (time.back() - time.front()) / (time.size() - 1);
  if (cutoff > 0.0 && cutoff >= 0.5 / dt) {
    std::ostringstream rule;
    rule << "must lie below the Nyquist frequency of " << table.path << " (" << 0.5 / dt << " Hz)";
    Reject(c, "activity.filter_cutoff_Hz", rule.str());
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
    const double offset = c.Number("activity.foot.heel_rise_offset_deg");
    for (double& h : heel) h -= offset;
  }
  // The upper body's centre of mass lies on the pelvis frame's +Y; for a data pelvis frame that
  // is tilted in quiet standing (JW's: -11.7 deg by the chain) the offset stands it upright.
  const double trunk_offset = c.Number("activity.trunk_flexion_offset_deg");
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
  const double pivot_switch = c.Number("activity.foot.pivot_switch_s");
  SetFootPivots(c, pivot_switch > start && pivot_switch <= end ? pivot_switch - start : kNever,
                std::min(pivot_switch, end), m);

  // Upper-body weight shift windows (trial clock in the file, activity clock in the model).
  ReadTorsoMass(c, "activity.torso_mass.windows_s", "trial time, s", -start, 1.0, m);

  // Co-contraction tables [t0, F0, t1, F1, ...] of trial time (s) and force (N).
  for (const char* group : {"hamstrings", "gastrocnemius"}) {
    const std::string key = std::string("activity.") + group + "_time_table_s_N";
    const std::vector<double> table = c.Numbers(key);
    if (table.empty()) continue;
    if (table.size() % 2 != 0 || table.size() < 4) {
      Reject(c, key, "expected pairs [time_s, force_N, ...], at least two");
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
  ReadCoContractionPolynomials(c, m);
  ReadController(c, m);
  ReadGroundLoad(c, m, start, end);
}

}  // namespace

void ReadActivity(const Config& c, Model& m) {
  const std::string driver = c.String("activity.driver");
  if (driver == "measured") {
    ReadMeasuredActivity(c, m);
  } else if (driver == "tables") {
    ReadTableActivity(c, m);
  } else if (driver == "flexion") {
    ReadFlexionActivity(c, m);
  } else {
    c.Problem("activity.driver",
              "valid values are \"flexion\" (a ramp of knee flexion, prescribed motions as "
              "polynomials of it), \"tables\" (curves over activity %) and \"measured\" (a "
              "trial's kinematics); each activity template sets its own");
  }
  if (m.controller.feedforward && m.load != ActivityLoad::kGroundReaction) {
    c.Problem("activity.controller.feedforward",
              "\"inverse\" needs activity.load = \"ground_reaction\" (the knee's load that the "
              "feed-forward balances comes from the force plates)");
  }
}

namespace {

// The balanced trunk (deg) at coordinates q and activity time t, for a centre of mass over the
// midfoot or, where that lies behind it, over the knee's neutral point (joined by a smooth
// minimum kSmoothingM wide); refused, naming `where` (the grid point) and the prescribed
// alternative `prescribed_key`, when no trunk within [-30, 90] deg reaches it.
double BalancedTrunkDeg(const Config& c, const Model& m, const VectorQ& q, double t,
                        const std::string& where, const char* prescribed_key) {
  constexpr double kMinTrunkDeg = -30.0, kMaxTrunkDeg = 90.0, kSmoothingM = 10e-3;
  const double neutral = KneeNeutralCentreOfMass(m, q, t);
  const double target = 0.5 * (neutral - std::hypot(neutral, kSmoothingM));  // min(0, neutral)
  const TrunkBalance balance = SolveBalancedTrunk(m, q, target, t);
  const double trunk = balance.trunk_deg;
  if (!(trunk >= kMinTrunkDeg && trunk <= kMaxTrunkDeg)) {
    std::ostringstream rule;
    rule << "at " << where << " no trunk flexion within [" << kMinTrunkDeg << ", " << kMaxTrunkDeg
         << "] deg brings the centre of mass over the midfoot (";
    if (std::isnan(trunk)) {
      rule << "the upper body's centre of mass would have to lie " << balance.reach_ratio
           << " times its distance from the hip ahead of it";
    } else {
      rule << "it needs " << trunk << " deg";
    }
    rule << "); use \"prescribed\" with " << prescribed_key;
    Reject(c, "activity.trunk", rule.str());
  }
  return trunk;
}

}  // namespace

void SetBalancedTrunk(const Config& c, Model& m) {
  constexpr double kMarginDeg = 5.0, kFitToleranceDeg = 0.1, kMaxFitErrorDeg = 0.5;
  const FlexionProfile& f = m.flexion;
  const double last = f.turn_around ? f.return_deg : f.end_deg;
  const double lo = std::min({f.start_deg, f.end_deg, last}) - kMarginDeg;
  const double hi = std::max({f.start_deg, f.end_deg, last}) + kMarginDeg;
  const int n = static_cast<int>(std::ceil(hi - lo)) + 1;
  std::vector<double> flexion(n), trunk(n);
  VectorQ q = m.q_initial;
  for (int i = 0; i < n; ++i) {
    flexion[i] = lo + (hi - lo) * i / (n - 1);
    q[kKneeFlexion] = flexion[i] * kRadPerDeg;
    std::ostringstream where;
    where << flexion[i] << " deg of knee flexion";
    trunk[i] = BalancedTrunkDeg(c, m, q, 0.0, where.str(), "activity.trunk_flexion_poly_deg");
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

void SetBalancedTimedTrunk(const Config& c, Model& m) {
  constexpr int kSamples = 200;  // every 0.5 % of the activity
  const double T = m.flexion.duration_s;
  std::vector<double> t(kSamples + 1), trunk(kSamples + 1);
  VectorQ q = m.q_initial;
  for (int i = 0; i <= kSamples; ++i) {
    t[i] = T * i / kSamples;
    q[kKneeFlexion] = m.timed.desired_flexion_deg(t[i]) * kRadPerDeg;
    std::ostringstream where;
    where << 100.0 * i / kSamples << " % of the activity";
    trunk[i] = BalancedTrunkDeg(c, m, q, t[i], where.str(), "activity.trunk_flexion_table_pct_deg");
  }
  m.timed.trunk_flexion_deg = CubicSpline(t, trunk);
}

void SetActivityReferences(Model& m) {
  std::array<Mat3<double>, kNumBodies> R;
  std::array<Vec3<double>, kNumBodies> p;
  BodyPoses<double>(m, m.q_initial.data(), 0.0, R, p);
  m.hip_spring.z0_m = p[kPelvis].z;
}

void ReadCoContractionPolynomials(const Config& c, Model& m) {
  m.hamstrings_force_N = ParsePolynomial(c, "activity.hamstrings_poly_N");
  m.gastrocnemius_force_N = ParsePolynomial(c, "activity.gastrocnemius_poly_N");
}

void ReadController(const Config& c, Model& m) {
  ControllerGains& g = m.controller;
  g.period_s = c.Number("activity.controller.period_s");
  g.kp_N_per_deg = c.Number("activity.controller.kp_N_per_deg");
  g.ki_N_per_deg_s = c.Number("activity.controller.ki_N_per_deg_s");
  g.kd_N_s_per_deg = c.Number("activity.controller.kd_N_s_per_deg");
  g.kacc_N_s2_per_deg = c.Number("activity.controller.kacc_N_s2_per_deg");
  const std::string acceleration = c.String("activity.controller.acceleration_error");
  if (acceleration != "state" && acceleration != "rates") {
    c.Problem("activity.controller.acceleration_error",
              "valid values are \"state\" (the state's flexion acceleration at the update) "
              "and \"rates\" (the change of the flexion-rate error over the control period)");
  }
  g.acceleration_from_rates = acceleration == "rates";
  const std::string feedforward = c.String("activity.controller.feedforward");
  if (feedforward != "none" && feedforward != "inverse") {
    c.Problem("activity.controller.feedforward",
              "valid values are \"none\" (the PID alone) and \"inverse\" (the inverse "
              "solution's quadriceps force for the ground-up load, plus the PID)");
  }
  g.feedforward = feedforward == "inverse";
  g.feedforward_time_constant_s = c.Number("activity.controller.feedforward_time_constant_s");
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
      c.Number("activity.hip_spring.stiffness_N_per_mm") / kMetresPerMm;
  m.hip_spring.damping_N_s_per_m =
      c.Number("activity.hip_spring.damping_N_s_per_mm") / kMetresPerMm;
}

}  // namespace build

}  // namespace genu
