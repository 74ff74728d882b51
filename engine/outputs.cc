// (workspace) => one sample of every output channel; (channels) => derived outcomes.
// One list of channels (ForEachChannel) serves both declaring and recording, so names,
// units and values can never drift apart.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "engine/controller.h"
#include "engine/forward.h"
#include "engine/ground_reaction.h"
#include "engine/inverse.h"
#include "engine/kinematics.h"
#include "engine/simulate.h"
#include "engine/units.h"

namespace genu {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

using ChannelVisitor = std::function<void(const std::string& name, const char* units,
                                          const std::string& description, double value)>;

// Axial rotation (deg) from the condylar AP positions: + when the lateral condyle is more
// posterior than the medial one (tibial internal rotation relative to the femur).
double AxialRotationDeg(double lap_m, double map_m, double lat_z_m, double med_z_m) {
  return std::atan2(map_m - lap_m, lat_z_m - med_z_m) * kDegPerRad;
}

// Visits every channel; with ws == nullptr the values are NaN (declaration only).
void ForEachChannel(const Model& m, const Workspace* ws, const ChannelVisitor& out) {
  auto val = [&](auto f) { return ws ? f(*ws) : kNan; };
  // The knee's loads and the measured ground reaction of this sample, once for every channel
  // that reads them: as the model's knee-crossing elements carry it, and bottom-up from the
  // plates.
  const KneeLoad forward_knee = ws ? KneeLoadFromForces(*ws) : KneeLoad{};
  GroundReaction::Sample grf;
  KneeLoad ground_up_knee;
  if (ws && !m.ground_reaction.empty()) {
    grf = m.ground_reaction.At(m.timed.trial_start_s + ws->time_s);
    ground_up_knee = KneeLoadFromGround(m, *ws, grf);
  }
  const double bw = m.body_weight_N;
  out("time_s", "s", "simulation time", val([](const Workspace& w) { return w.time_s; }));
  out("trial_time_s", "s", "time on the measured trial's clock (time-driven activities)",
      val([&](const Workspace& w) {
        return w.time_s + (m.driver == ActivityDriver::kTime ? m.timed.trial_start_s : 0.0);
      }));
  out("activity_pct", "%", "activity progress (time over duration)",
      val([&](const Workspace& w) { return 100.0 * w.time_s / m.flexion.duration_s; }));
  out("flexion_deg", "deg", "knee flexion (Grood-Suntay, femur relative to tibia)",
      val([](const Workspace& w) { return w.q[kKneeFlexion] * kDegPerRad; }));
  out("flexion_desired_deg", "deg", "desired knee flexion of the activity",
      val([&](const Workspace& w) { return DesiredFlexion(m, w.time_s).flexion_deg; }));
  out("varus_deg", "deg", "knee varus (+) / valgus (-) of the femur relative to the tibia",
      val([](const Workspace& w) { return -w.q[kKneeAdduction] * kDegPerRad; }));
  out("internal_rotation_deg", "deg",
      "internal (+) rotation of the femur relative to the tibia about the tibial axis",
      val([](const Workspace& w) { return w.q[kKneeRotation] * kDegPerRad; }));

  // The mobile bearing's and the hinge pin's rotations on the tray (0 while held), and the
  // elements that act on them.
  out("bearing_rotation_deg", "deg",
      "insert rotation relative to the tray about the tray's SI axis (+ = about +Y, the insert's "
      "front turned medially in a right knee)",
      val([](const Workspace& w) { return w.q[kBearingRotation] * kDegPerRad; }));
  out("pin_rotation_deg", "deg", "hinge pin rotation relative to the tray about the tray's SI axis",
      val([](const Workspace& w) { return w.q[kPinRotation] * kDegPerRad; }));
  out("bearing_torque_N_m", "N m",
      "torque of the tray on the insert about the tray's SI axis: the bearing's stop plus friction",
      val([](const Workspace& w) {
        return w.bearing_stop_torque_N_m + w.bearing_friction_torque_N_m;
      }));
  out("ml_spring_force_N", "N",
      "ML spring force on the femur along the insert's ML axis (+ lateral; rotating hinge)",
      val([](const Workspace& w) { return w.ml_spring_force_N; }));

  // Femoral component relative to the insert, and the condylar low points (LAP, MAP).
  for (int axis = 0; axis < 3; ++axis) {
    static const char* names[3] = {"femur_ap_mm", "femur_si_mm", "femur_ml_mm"};
    out(names[axis], "mm", "femoral origin relative to the insert, in the insert frame",
        val([&](const Workspace& w) {
          const BodyKinematics& i = w.body[kInsert];
          const Eigen::Vector3d p = i.R_WB.transpose() * (w.body[kFemur].p_WoBo_W - i.p_WoBo_W);
          return 1e3 * p[axis];
        }));
  }
  Eigen::Vector3d lat = Eigen::Vector3d::Constant(kNan), med = lat;
  if (ws) {
    lat = CondyleLowPoint_I(m, *ws, m.ContactIndex(ContactRole::kTibiofemoralLateral));
    med = CondyleLowPoint_I(m, *ws, m.ContactIndex(ContactRole::kTibiofemoralMedial));
  }
  out("lateral_ap_mm", "mm",
      "AP position (+ anterior) of the lateral femoral low point on the tray", 1e3 * lat.x());
  out("medial_ap_mm", "mm", "AP position (+ anterior) of the medial femoral low point on the tray",
      1e3 * med.x());
  out("axial_rotation_deg", "deg",
      "tibial internal (+) rotation from the condylar low points (lateral more posterior)",
      AxialRotationDeg(lat.x(), med.x(), lat.z(), med.z()));

  // Patellar kinematics relative to the femoral component.
  out("patella_flexion_deg", "deg", "patellar flexion relative to the femur",
      val([](const Workspace& w) { return w.q[kPfFlexion] * kDegPerRad; }));
  out("patella_tilt_deg", "deg", "patellar tilt relative to the femur",
      val([](const Workspace& w) { return w.q[kPfTilt] * kDegPerRad; }));
  out("patella_spin_deg", "deg", "patellar spin relative to the femur",
      val([](const Workspace& w) { return w.q[kPfSpin] * kDegPerRad; }));
  out("patella_ap_mm", "mm", "patellar origin AP in the femur frame",
      val([](const Workspace& w) { return 1e3 * w.q[kPfTx]; }));
  out("patella_si_mm", "mm", "patellar origin SI in the femur frame",
      val([](const Workspace& w) { return 1e3 * w.q[kPfTy]; }));
  out("patella_ml_shift_mm", "mm", "patellar ML shift (+ lateral) in the femur frame",
      val([](const Workspace& w) { return 1e3 * w.q[kPfTz]; }));

  // Contact forces and average contact points.
  for (size_t i = 0; i < m.contacts.size(); ++i) {
    const std::string& n = m.contacts[i].name;
    const std::string frame = BodyName(m.contacts[i].surface_body);
    out(n + "_force_N", "N", n + " contact force (magnitude of the resultant)",
        val([&](const Workspace& w) { return w.contact[i].force_on_cloud_B.norm(); }));
    for (int axis = 0; axis < 3; ++axis) {
      static const char* xyz[3] = {"x", "y", "z"};
      out(n + "_point_" + xyz[axis] + "_mm", "mm",
          n + " average contact point in the " + frame + " frame", val([&](const Workspace& w) {
            return w.contact[i].points_in_contact > 0
                       ? 1e3 * w.contact[i].mean_contact_point_B[axis]
                       : kNan;
          }));
    }
    out(n + "_max_depth_mm", "mm", n + " deepest penetration",
        val([&](const Workspace& w) { return 1e3 * std::max(0.0, w.contact[i].max_depth_m); }));
  }
  // The tibiofemoral resultant: every femur-insert pair (lateral, medial, a cam-post), summed
  // in the order of Model::contacts.
  auto tf_total = [&m](const Workspace& w) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < m.contacts.size(); ++i) {
      if (IsTibiofemoral(m.contacts[i].role)) f += w.contact[i].force_on_cloud_B;
    }
    return f.norm();
  };
  const bool cam_post = m.ContactIndex(ContactRole::kCamPost) >= 0;
  out("tf_total_force_N", "N",
      cam_post ? "total tibiofemoral force (lateral + medial + cam-post resultant)"
               : "total tibiofemoral force (lateral + medial resultant)",
      val(tf_total));
  out("tf_total_force_BW", "BW", "total tibiofemoral force in body weights",
      val([tf_total, bw](const Workspace& w) { return tf_total(w) / bw; }));

  // Soft tissue.
  for (size_t i = 0; i < m.ligaments.size(); ++i) {
    const std::string& n = m.ligaments[i].name;
    out("ligament_" + n + "_length_mm", "mm", n + " bundle length",
        val([&](const Workspace& w) { return 1e3 * w.bundle_length_m[i]; }));
    out("ligament_" + n + "_strain", "1", n + " bundle strain (L - L0) / L0",
        val([&](const Workspace& w) { return w.bundle_strain[i]; }));
    out("ligament_" + n + "_force_N", "N", n + " bundle tension",
        val([&](const Workspace& w) { return w.bundle_force_N[i]; }));
  }
  const bool any_tagged = AnyTaggedPatellarLigament(m);
  out("patellar_ligament_length_mm", "mm",
      "mean length of the patellar ligament bundles (IsPatellarLigament, engine/inverse.h)",
      val([&, any_tagged](const Workspace& w) {
        double sum = 0.0;
        int n = 0;
        for (size_t i = 0; i < m.ligaments.size(); ++i) {
          if (IsPatellarLigament(m.ligaments[i], any_tagged)) {
            sum += w.bundle_length_m[i];
            ++n;
          }
        }
        return n ? 1e3 * sum / n : kNan;
      }));
  for (size_t i = 0; i < m.muscles.size(); ++i) {
    const std::string& n = m.muscles[i].name;
    out("muscle_" + n + "_force_N", "N", n + " fibre force",
        val([&](const Workspace& w) { return w.fibre_force_N[i]; }));
    out("muscle_" + n + "_length_mm", "mm", n + " path length, origin to insertion over its wrap",
        val([&](const Workspace& w) { return 1e3 * w.fibre_length_m[i]; }));
    if (m.muscles[i].wrap_cylinder >= 0) {
      out("muscle_" + n + "_wrap_deg", "deg",
          n + " angle wrapped on its cylinder (0: straight line, not wrapping)",
          val([&](const Workspace& w) { return w.fibre_wrap_angle_rad[i] * kDegPerRad; }));
    }
  }
  out("quadriceps_force_N", "N", "total quadriceps force F_Q from the controller",
      val([](const Workspace& w) { return w.quadriceps_force_N; }));
  out("hamstrings_force_N", "N", "total hamstring force",
      val([](const Workspace& w) { return w.hamstrings_force_N; }));
  out("gastrocnemius_force_N", "N", "total gastrocnemius force",
      val([](const Workspace& w) { return w.gastrocnemius_force_N; }));
  if (m.controller.feedforward) {
    out("controller_feedforward_N", "N",
        "the quadriceps force's feed-forward part (inverse solution for the ground-up load)",
        val([](const Workspace& w) { return w.controller.feedforward_N; }));
  }
  out("controller_e_p_deg", "deg", "controller flexion error (actual - desired)",
      val([](const Workspace& w) { return w.controller.e_p; }));
  out("controller_e_i_deg_s", "deg s", "controller integral error",
      val([](const Workspace& w) { return w.controller.e_i; }));
  out("controller_e_d_deg_per_s", "deg/s", "controller derivative error",
      val([](const Workspace& w) { return w.controller.e_d; }));
  out("controller_e_acc_deg_per_s2", "deg/s^2", "controller acceleration error",
      val([](const Workspace& w) { return w.controller.e_acc; }));

  // The sagittal-plane geometry and loads of the inverse solution (MODEL.md §9,
  // docs/inverse.md), with the knee's load taken from the wrenches that cross it: genu inverse
  // solves §9 from these channels. Positions in ground W (X forward, Y up), lines as a point and
  // the force per newton of the member.
  {
    SagittalInverseInput sagittal;
    if (ws) sagittal = SagittalInputFromState(m, *ws, forward_knee);
    for (const SagittalChannel& c : SagittalInputChannels()) {
      if (c.declared_elsewhere) continue;
      out(c.name, c.units, c.description, ws ? c.get(sagittal) : kNan);
    }
    // With a measured ground reaction, the shank's external load from it as well (genu inverse
    // --knee-load ground_up).
    if (!m.ground_reaction.empty()) {
      SagittalInverseInput ground_up;
      if (ws) ground_up = SagittalInputFromState(m, *ws, ground_up_knee);
      out("sagittal_external_ground_up_force_x_N", "N",
          "shank's external load bottom-up from the measured ground reaction, ground X",
          ws ? ground_up.external_force_N.x() : kNan);
      out("sagittal_external_ground_up_force_y_N", "N",
          "shank's external load bottom-up from the measured ground reaction, ground Y",
          ws ? ground_up.external_force_N.y() : kNan);
      out("sagittal_external_ground_up_moment_N_m", "N m",
          "shank's external moment about the knee centre bottom-up from the measured ground "
          "reaction, + about ground Z (extends)",
          ws ? ground_up.external_moment_N_m : kNan);
    }
  }

  // Generalised forces on knee flexion by source (what extends and what flexes the knee).
  out("knee_flexion_gravity_N_m", "N m", "generalised force of gravity on knee flexion",
      val([](const Workspace& w) { return w.qfrc_gravity[kKneeFlexion]; }));
  out("knee_flexion_ligament_N_m", "N m", "generalised force of the ligaments on knee flexion",
      val([](const Workspace& w) { return w.qfrc[kLigamentForce][kKneeFlexion]; }));
  out("knee_flexion_muscle_N_m", "N m", "generalised force of the muscles on knee flexion",
      val([](const Workspace& w) { return w.qfrc[kMuscleForce][kKneeFlexion]; }));
  out("knee_flexion_contact_N_m", "N m", "generalised force of the contacts on knee flexion",
      val([](const Workspace& w) { return w.qfrc[kContactForce][kKneeFlexion]; }));
  out("knee_flexion_posture_N_m", "N m",
      "generalised force of the hip and ankle posture moments on knee flexion",
      val([](const Workspace& w) { return w.qfrc[kPostureForce][kKneeFlexion]; }));
  out("knee_flexion_weights_N_m", "N m",
      "load of the body's weight on knee flexion: gravity plus the posture moments' share that "
      "holds the weights (their share that holds the muscles' pull on pelvis and foot left out)",
      val([&](const Workspace& w) {
        return w.qfrc_gravity[kKneeFlexion] + PostureWeightsForce(m, w)[kKneeFlexion];
      }));

  // Reactions, in ground.
  auto vec3 = [&](const std::string& base, const char* units, const std::string& desc, auto get) {
    static const char* xyz[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      out(base + "_" + xyz[a] + "_" + units, units, desc + " (ground frame)",
          val([&](const Workspace& w) { return get(w)[a]; }));
    }
  };
  vec3("hip_force", "N", "hip joint force on the pelvis",
       [](const Workspace& w) { return w.hip_force_on_pelvis_N; });
  vec3("pelvis_holding_moment", "N_m",
       "moment holding the pelvis on its prescribed orientation beyond the hip moment",
       [](const Workspace& w) { return w.pelvis_holding_moment_N_m; });
  vec3("hip_moment", "N_m", "hip posture moment on the pelvis from the femur",
       [](const Workspace& w) { return w.hip_moment_N_m; });
  vec3("ankle_moment", "N_m", "ankle posture moment on the tibia from the foot",
       [](const Workspace& w) { return w.ankle_moment_N_m; });
  vec3("ground_force", "N",
       "ground reaction force on the foot, top-down from the model's masses and motion",
       [](const Workspace& w) { return w.ground_force_N; });
  // The knee's external load (the negative of what the thigh side exerts on the shank side),
  // on the tibia's axes (engine/ground_reaction.h): as the forward model carries it, and, with
  // a measured ground reaction, bottom-up from the plates through the foot and shank.
  auto knee_load = [&](const std::string& suffix, const std::string& how, const KneeLoad& load) {
    auto get = [&](const Workspace&) -> const KneeLoad& { return load; };
    static const char* axes[3] = {"ap", "si", "ml"};
    for (int a = 0; a < 3; ++a) {
      out(std::string("knee_external_force_") + axes[a] + suffix + "_N", "N",
          "knee's external force on the tibia's axes (X anterior, Y superior, Z lateral), " + how,
          val([&](const Workspace& w) { return get(w).external_force_T_N[a]; }));
    }
    out("knee_external_flexion_moment" + suffix + "_N_m", "N m",
        "knee's external flexion moment (+ flexes), " + how,
        val([&](const Workspace& w) { return get(w).external_flexion_moment_N_m; }));
    out("knee_external_adduction_moment" + suffix + "_N_m", "N m",
        "knee's external adduction (varus +) moment, " + how,
        val([&](const Workspace& w) { return get(w).external_adduction_moment_N_m; }));
    out("knee_external_rotation_moment" + suffix + "_N_m", "N m",
        "knee's external moment turning the tibia internally (+), " + how,
        val([&](const Workspace& w) { return get(w).external_rotation_moment_N_m; }));
  };
  knee_load("", "carried by the model's knee-crossing elements", forward_knee);
  if (!m.ground_reaction.empty()) {
    auto measured = [&](const Workspace&) -> const GroundReaction::Sample& { return grf; };
    knee_load("_ground_up", "bottom-up from the measured ground reaction", ground_up_knee);
    vec3("grf_measured", "N", "measured ground reaction force on the operated foot",
         [&](const Workspace& w) { return measured(w).force_N; });
    for (int a = 0; a < 3; ++a) {
      static const char* names[3] = {"cop_x_mm", "cop_y_mm", "cop_z_mm"};
      out(names[a], "mm", "measured centre of pressure in ground (registered; NaN out of contact)",
          val([&](const Workspace& w) { return 1e3 * measured(w).cop_W[a]; }));
    }
    out("grf_free_moment_N_m", "N m", "measured free moment about the vertical at the CoP",
        val([&](const Workspace& w) { return measured(w).free_moment_N_m; }));
    if (m.load == ActivityLoad::kGroundReaction) {
      vec3("hip_closure_force", "N",
           "hip closure force on the femur at the hip centre (ground-up loading)",
           [](const Workspace& w) { return w.hip_closure_force_N; });
      vec3("hip_closure_moment", "N_m",
           "hip closure moment on the femur about the hip centre (ground-up loading)",
           [](const Workspace& w) { return w.hip_closure_moment_N_m; });
    }
  }
  out("centre_of_mass_ap_mm", "mm",
      "model's centre of mass (its share of the upper body included) ahead of the foot-ground "
      "point (the subject's midfoot point, on the foot), along ground X: near 0 while the "
      "stance is balanced over the midfoot",
      val([&](const Workspace& w) {
        // On the foot, not the ground origin: a measured activity puts its pivot (the heel
        // or the forefoot) at the ground origin.
        const BodyKinematics& foot = w.body[kFoot];
        const double midfoot_x = (foot.p_WoBo_W + foot.R_WB * m.p_FootoGround_Foot).x();
        double mass = 0.0, moment = 0.0;
        for (int b = 0; b < kNumBodies; ++b) {
          const double mb =
              (b == kPelvis ? m.torso_mass.Factor(w.time_s) : 1.0) * m.bodies[b].mass_kg;
          mass += mb;
          moment += mb * w.body[b].p_WoBcm_W.x();
        }
        return 1e3 * (moment / mass - midfoot_x);
      }));
  out("hip_spring_force_z_N", "N", "contralateral hip spring force on the pelvis (ground Z)",
      val([](const Workspace& w) { return w.wrench[kHipSpringForce].force_N[kPelvis].z(); }));
  vec3("tray_force", "N", "force of the tray on the insert",
       [](const Workspace& w) { return w.tray_force_on_insert_N; });
  vec3("tray_moment", "N_m", "moment of the tray on the insert about the insert origin",
       [](const Workspace& w) { return w.tray_moment_on_insert_N_m; });
}

}  // namespace

Eigen::Vector3d CondyleLowPoint_I(const Model& m, const Workspace& ws, int contact_index) {
  const ContactPair& pair = m.contacts[contact_index];
  const BodyKinematics& kf = ws.body[pair.cloud_body];
  const BodyKinematics& ki = ws.body[kInsert];
  const Eigen::Matrix3d R_IF = ki.R_WB.transpose() * kf.R_WB;
  const Eigen::Vector3d p_IF = ki.R_WB.transpose() * (kf.p_WoBo_W - ki.p_WoBo_W);
  const PointCloud& c = pair.cloud;
  double y_min = std::numeric_limits<double>::infinity();
  for (int i = 0; i < c.size(); ++i) {
    y_min = std::min(y_min, R_IF.row(1).dot(Eigen::Vector3d(c.x[i], c.y[i], c.z[i])));
  }
  constexpr double kScale = 1e-4;  // m: the soft-minimum length scale
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weight = 0.0;
  for (int i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d p = R_IF * Eigen::Vector3d(c.x[i], c.y[i], c.z[i]);
    const double w = std::exp(-(p.y() - y_min) / kScale);
    if (w < 1e-12) continue;
    sum += w * p;
    weight += w;
  }
  return p_IF + sum / weight;
}

std::vector<Channel> DeclareChannels(const Model& model) {
  std::vector<Channel> channels;
  ForEachChannel(model, nullptr,
                 [&](const std::string& name, const char* units, const std::string& desc, double) {
                   channels.push_back({name, units, desc, {}});
                 });
  return channels;
}

void RecordSample(const Model& model, const Workspace& ws, std::vector<Channel>& channels) {
  size_t i = 0;
  ForEachChannel(model, &ws,
                 [&](const std::string&, const char*, const std::string&, double value) {
                   channels[i++].values.push_back(value);
                 });
}

std::vector<Outcome> DeriveOutcomes(const Model& model, const SimulationResult& r) {
  std::vector<Outcome> out;
  const double bw = model.body_weight_N;
  out.push_back({"status", r.status == RunStatus::kCompleted ? 0.0 : 1.0, "1",
                 std::string("0 = completed, 1 = ended abnormally: ") + RunStatusName(r.status)});
  const Channel* flexion = r.Find("flexion_deg");
  if (!flexion || flexion->values.empty()) return out;
  const std::vector<double>& f = flexion->values;
  // Every channel below is declared by the model (ForEachChannel) and recorded with flexion_deg,
  // sample for sample; one that is not is a defect of this file, named rather than dereferenced.
  auto series = [&](const std::string& name) -> const std::vector<double>& {
    const Channel* c = r.Find(name);
    if (!c || c->values.size() != f.size()) {
      throw std::logic_error("DeriveOutcomes: channel " + name +
                             (c ? " has " + std::to_string(c->values.size()) + " samples, not " +
                                      std::to_string(f.size())
                                : " was not recorded"));
    }
    return c->values;
  };
  const size_t imax = std::max_element(f.begin(), f.end()) - f.begin();
  out.push_back({"max_flexion_deg", f[imax], "deg", "maximum knee flexion reached"});
  // From the start to maximum flexion; an activity that starts at its maximum and extends
  // (chair rise, stair ascent) from its end, so that the sign is always that of flexing.
  const size_t i0 = imax == 0 ? f.size() - 1 : 0;
  auto excursion = [&](const char* name) {
    const std::vector<double>& v = series(name);
    return v[imax] - v[i0];
  };
  out.push_back({"lateral_ap_excursion_mm", excursion("lateral_ap_mm"), "mm",
                 "lateral low point AP change from the start (the end, for an activity that "
                 "starts at its maximum flexion) to maximum flexion (- = posterior)"});
  out.push_back({"medial_ap_excursion_mm", excursion("medial_ap_mm"), "mm",
                 "medial low point AP change from the start (the end, for an activity that "
                 "starts at its maximum flexion) to maximum flexion (- = posterior)"});
  {
    const std::vector<double>& a = series("axial_rotation_deg");
    const size_t first = std::min(i0, imax), last = std::max(i0, imax);
    const auto [lo, hi] = std::minmax_element(a.begin() + first, a.begin() + last + 1);
    out.push_back({"axial_rotation_range_deg", *hi - *lo, "deg",
                   "range of axial rotation between the start (the end, for an activity that "
                   "starts at its maximum flexion) and maximum flexion"});
  }
  // Paradoxical anterior sliding: forward motion of a low point while flexing.
  for (const char* side : {"lateral", "medial"}) {
    const std::vector<double>& ap = series(std::string(side) + "_ap_mm");
    double slide = 0.0;
    for (size_t i = 1; i <= imax; ++i) {
      if (f[i] > f[i - 1]) slide += std::max(0.0, ap[i] - ap[i - 1]);
    }
    out.push_back(
        {std::string("paradoxical_anterior_sliding_") + side + "_mm", slide, "mm",
         std::string("sum of anterior motions of the ") + side + " low point while flexing"});
  }
  auto peak = [&](const std::string& outcome, const char* channel, const std::string& what) {
    const std::vector<double>& v = series(channel);
    size_t ip = 0;
    for (size_t i = 1; i < v.size(); ++i) {
      if (v[i] > v[ip]) ip = i;
    }
    out.push_back({"peak_" + outcome + "_force_BW", v[ip] / bw, "BW", "peak " + what + " force"});
    out.push_back({"peak_" + outcome + "_force_N", v[ip], "N", "peak " + what + " force"});
    out.push_back({"peak_" + outcome + "_flexion_deg", f[ip], "deg",
                   "knee flexion at the peak " + what + " force"});
  };
  peak("quadriceps", "quadriceps_force_N", "quadriceps");
  peak("tibiofemoral", "tf_total_force_N", "total tibiofemoral");
  peak("tibiofemoral_lateral", "tf_lateral_force_N", "lateral tibiofemoral");
  peak("tibiofemoral_medial", "tf_medial_force_N", "medial tibiofemoral");
  peak("patellofemoral", "patellofemoral_force_N", "patellofemoral");
  // Cam-post pairs (PS, ACL-substituting): the peak and the engagement, the flexion of the first
  // sample whose force reaches kCamPostEngagedForce_N (twice settling's 5 N force tolerance,
  // MODEL.md §8, so that a settled start's residual contact does not count).
  constexpr double kCamPostEngagedForce_N = 10.0;
  for (const ContactPair& pair : model.contacts) {
    if (pair.role != ContactRole::kCamPost) continue;
    const std::string channel = pair.name + "_force_N";
    peak(pair.name, channel.c_str(), pair.name);
    const std::vector<double>& v = series(channel);
    double engaged = kNan;
    for (size_t k = 0; k < v.size(); ++k) {
      if (v[k] >= kCamPostEngagedForce_N) {
        engaged = f[k];
        break;
      }
    }
    out.push_back({pair.name + "_engagement_flexion_deg", engaged, "deg",
                   pair.name + ": flexion at which its force first reaches 10 N (NaN: never)"});
  }
  for (size_t i = 0; i < model.ligaments.size(); ++i) {
    const std::string& n = model.ligaments[i].name;
    const std::vector<double>& v = series("ligament_" + n + "_force_N");
    out.push_back({"peak_ligament_" + n + "_force_N", *std::max_element(v.begin(), v.end()), "N",
                   "peak " + n + " bundle tension"});
  }
  // Wrap onset: the flexion of the first sample at which each wrapping fibre wraps.
  for (size_t i = 0; i < model.muscles.size(); ++i) {
    if (model.muscles[i].wrap_cylinder < 0) continue;
    const std::string& n = model.muscles[i].name;
    const std::vector<double>& v = series("muscle_" + n + "_wrap_deg");
    double onset = kNan;
    for (size_t k = 0; k < v.size(); ++k) {
      if (v[k] > 0.0) {
        onset = f[k];
        break;
      }
    }
    out.push_back({"wrap_onset_" + n + "_flexion_deg", onset, "deg",
                   n + ": flexion at which it starts to wrap (NaN: never wraps)"});
  }
  if (!model.ground_reaction.empty()) {
    const LabRegistration& g = model.ground_reaction.registration;
    out.push_back({"grf_registration_residual_rms_mm", 1e3 * g.residual_rms_m, "mm",
                   "registration of the force plates' laboratory frame (" + g.method +
                       "): RMS horizontal residual over the contact frames"});
    out.push_back({"grf_registration_residual_max_mm", 1e3 * g.residual_max_m, "mm",
                   "registration of the force plates' laboratory frame (" + g.method +
                       "): largest horizontal residual"});
  }
  if (model.solver.settle) {
    // The start's equilibrium (MODEL.md §8): a run whose start did not settle goes on, and says
    // so here, in every result and sweep file.
    out.push_back({"settle_converged", r.settle.converged ? 1.0 : 0.0, "1",
                   "1 when settling reached the residual tolerances, 0 when the run started from "
                   "the best state it found"});
    out.push_back({"settle_force_residual_N", r.settle.max_force_residual_N, "N",
                   "largest force residual of the settled start"});
    out.push_back({"settle_moment_residual_N_m", r.settle.max_moment_residual_N_m, "N m",
                   "largest moment residual of the settled start"});
  }
  out.push_back({"wall_time_s", r.wall_time_s, "s", "wall time of the run"});
  return out;
}

}  // namespace genu
