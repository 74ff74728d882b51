// (sagittal geometry, known loads) => F_Q, F_PL, PF, TF, hip force; (forward state) => that
// geometry. The equations and their signs are in engine/inverse.h; docs/inverse.md has the
// choices and the verification.
#include "engine/inverse.h"

#include "engine/muscle_path.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "engine/kinematics.h"
#include "engine/units.h"
#include "engine/wrapping.h"

namespace genu {
namespace {

using Vec2 = Eigen::Vector2d;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// The +Z component of a x b for vectors of the plane.
double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
Vec2 Xy(const Eigen::Vector3d& v) { return Vec2(v.x(), v.y()); }

bool OnShank(int body) {
  return body == kFoot || body == kToes || body == kTibia || body == kInsert || body == kPin;
}
bool OnThigh(int body) { return body == kFemur || body == kPatella; }

// A force system projected on the plane: resultant, moment about the ground origin (+Z), and a
// weighted mean of the points where its parts act (the reference point of its line).
struct Planar {
  Vec2 force = Vec2::Zero();
  double moment = 0.0;
  Vec2 point_sum = Vec2::Zero();
  double weight = 0.0;

  void AddPointForce(const Eigen::Vector3d& f, const Eigen::Vector3d& r, double w = 0.0) {
    const Vec2 f2 = Xy(f), r2 = Xy(r);
    force += f2;
    moment += Cross(r2, f2);
    point_sum += w * r2;
    weight += w;
  }
  // A wrench: force f and moment m_O about the ground origin (3D, in ground).
  void AddWrench(const Eigen::Vector3d& f, const Eigen::Vector3d& m_O) {
    force += Xy(f);
    moment += m_O.z();
  }
  Vec2 MeanPoint(const Vec2& fallback) const {
    return weight > 0.0 ? point_sum / weight : fallback;
  }
  double MomentAbout(const Vec2& a) const { return moment - Cross(a, force); }
};

// The point nearest p0 on the line of action of a planar force f with moment m about the
// ground origin (the points p with p x f = m); p0 itself when there is no force.
Vec2 PointOnLine(const Vec2& f, double m, const Vec2& p0) {
  const double f2 = f.squaredNorm();
  if (!(f2 > 1e-24)) return p0;
  // p = p0 + s f_perp, f_perp = (-f_y, f_x), f_perp x f = -|f|^2.
  const double s = (Cross(p0, f) - m) / f2;
  return p0 + s * Vec2(-f.y(), f.x());
}

SagittalLine LineOf(const Planar& p, const Vec2& fallback) {
  return {PointOnLine(p.force, p.moment, p.MeanPoint(fallback)), p.force};
}

bool JoinsPatellaAndTibia(const LigamentBundle& b) {
  return (b.origin.body == kPatella && b.insertion.body == kTibia) ||
         (b.origin.body == kTibia && b.insertion.body == kPatella);
}

bool TaggedPatellar(const LigamentBundle& b) { return b.structure == LigamentStructure::kPatellar; }

// A contact result's force on its cloud body and moment about the ground origin, in ground.
void ContactWrench_W(const Workspace& ws, const ContactPair& pair, const ContactResult& c,
                     Eigen::Vector3d& f_W, Eigen::Vector3d& m_O_W) {
  const BodyKinematics& k = ws.body[pair.surface_body];
  f_W = k.R_WB * c.force_on_cloud_B;
  m_O_W = k.R_WB * c.moment_on_cloud_Bo_B + k.p_WoBo_W.cross(f_W);
}

}  // namespace

bool AnyTaggedPatellarLigament(const Model& model) {
  for (const LigamentBundle& b : model.ligaments) {
    if (JoinsPatellaAndTibia(b) && TaggedPatellar(b)) return true;
  }
  return false;
}

bool IsPatellarLigament(const LigamentBundle& b, bool any_tagged) {
  return JoinsPatellaAndTibia(b) && (!any_tagged || TaggedPatellar(b));
}

SagittalInverseResult SolveSagittalInverse(const SagittalInverseInput& in) {
  SagittalInverseResult r;
  const Vec2& K = in.knee_centre_m;
  const Vec2& C = in.tf_contact_m;
  const Vec2& P = in.pf_contact_m;
  const SagittalLine& pl = in.patellar_ligament;
  const SagittalLine& q = in.quadriceps_tendon;
  const SagittalLine& h = in.hamstrings;
  const SagittalLine& g = in.gastrocnemius;
  const double F_H = in.hamstrings_force_N, F_G = in.gastrocnemius_force_N;

  // 1. Shank and foot, moments about C: F_PL arm_PL + known = 0.
  const double arm_PL = Cross(pl.point_m - C, pl.direction);
  const double known_C = F_H * Cross(h.point_m - C, h.direction) +
                         F_G * Cross(g.point_m - C, g.direction) + in.shank_other_moment_N_m +
                         Cross(K - C, in.shank_other_force_N) + in.external_moment_N_m +
                         Cross(K - C, in.external_force_N);
  // 2. Patella, moments about P: F_Q arm_Q - F_PL arm_PL_P + known_P = 0.
  const double arm_Q = Cross(q.point_m - P, q.direction);
  const double arm_PL_P = Cross(pl.point_m - P, pl.direction);
  const double known_P = in.patella_other_moment_N_m + Cross(K - P, in.patella_other_force_N);
  r.extensor_moment_N_m = -known_C;
  r.patellar_ligament_arm_m = pl.direction.norm() > 0.0 ? arm_PL / pl.direction.norm() : kNan;
  r.quadriceps_arm_about_pf_m = q.direction.norm() > 0.0 ? arm_Q / q.direction.norm() : kNan;
  r.valid = std::abs(arm_PL) > 1e-9 && std::abs(arm_Q) > 1e-9;
  const double F_PL = r.valid ? -known_C / arm_PL : kNan;
  const double F_Q = r.valid ? (F_PL * arm_PL_P - known_P) / arm_Q : kNan;
  r.patellar_ligament_force_N = F_PL;
  r.quadriceps_force_N = F_Q;

  // Force balances: shank (F_TF), patella (F_PF), thigh (F_hip).
  r.tibiofemoral_force_N = -(F_PL * pl.direction + F_H * h.direction + F_G * g.direction +
                             in.shank_other_force_N + in.external_force_N);
  r.patellofemoral_force_N = -(F_Q * q.direction - F_PL * pl.direction + in.patella_other_force_N);
  r.hip_force_N = r.tibiofemoral_force_N + F_PL * pl.direction + in.shank_other_force_N -
                  F_Q * in.quadriceps_on_thigh - F_H * in.hamstrings_on_thigh -
                  F_G * in.gastrocnemius_on_thigh;
  if (in.include_thigh_weight) r.hip_force_N -= in.thigh_weight_N;
  r.tibiofemoral_force_magnitude_N = r.tibiofemoral_force_N.norm();
  r.patellofemoral_force_magnitude_N = r.patellofemoral_force_N.norm();
  r.hip_force_magnitude_N = r.hip_force_N.norm();
  return r;
}

SagittalInverseInput SagittalInputFromState(const Model& model, const Workspace& ws,
                                            const KneeLoad& knee) {
  SagittalInverseInput in;
  const Vec2 K = Xy(ws.body[kTibia].p_WoBo_W);
  in.knee_centre_m = K;

  // The shank's external load: minus the knee load, its moment moved to K.
  in.external_force_N = -Xy(knee.force_N);
  in.external_moment_N_m = -(knee.moment_N_m.z() + Cross(Xy(knee.p_knee_W) - K, Xy(knee.force_N)));

  // Contacts by role: the tibiofemoral pairs (lateral, medial, a cam-post) on the shank, the
  // patellofemoral pair on the patella.
  Planar tf, pf, shank_other, patella_other;
  for (size_t i = 0; i < model.contacts.size(); ++i) {
    const ContactPair& pair = model.contacts[i];
    const ContactResult& c = ws.contact[i];
    Eigen::Vector3d f, m;
    ContactWrench_W(ws, pair, c, f, m);
    const BodyKinematics& k = ws.body[pair.surface_body];
    const double w = c.points_in_contact > 0 ? c.normal_force_N : 0.0;
    const Eigen::Vector3d mean = k.p_WoBo_W + k.R_WB * c.mean_contact_point_B;
    if (IsTibiofemoral(pair.role)) {
      // On the insert (the surface body): minus the force on the femoral condyle.
      tf.AddWrench(-f, -m);
      if (w > 0.0) {
        tf.point_sum += w * Xy(mean);
        tf.weight += w;
      }
    } else {  // patellofemoral
      pf.AddWrench(f, m);
      if (w > 0.0) {
        pf.point_sum += w * Xy(mean);
        pf.weight += w;
      }
    }
  }
  in.tf_contact_m = PointOnLine(tf.force, tf.moment, tf.MeanPoint(K));
  in.pf_contact_m = PointOnLine(pf.force, pf.moment, pf.MeanPoint(Xy(ws.body[kPatella].p_WoBo_W)));

  // Ligaments: the patellar ligament per newton of its tension, and every other bundle's pull
  // on the shank and on the patella.
  const bool any_tagged = AnyTaggedPatellarLigament(model);
  double pl_tension = 0.0;
  int pl_count = 0;
  for (size_t i = 0; i < model.ligaments.size(); ++i) {
    if (!IsPatellarLigament(model.ligaments[i], any_tagged)) continue;
    pl_tension += ws.bundle_force_N[i];
    ++pl_count;
  }
  Planar pl;
  for (size_t i = 0; i < model.ligaments.size(); ++i) {
    const LigamentBundle& b = model.ligaments[i];
    const Eigen::Vector3d r_o = PointPosition(ws, b.origin);
    const Eigen::Vector3d r_i = PointPosition(ws, b.insertion);
    const Eigen::Vector3d dir = (r_o - r_i).normalized();  // insertion -> origin
    if (IsPatellarLigament(b, any_tagged)) {
      const double w = pl_tension > 0.0 ? ws.bundle_force_N[i] / pl_tension : 1.0 / pl_count;
      const bool tibia_is_insertion = b.insertion.body == kTibia;
      const Eigen::Vector3d u = tibia_is_insertion ? dir : Eigen::Vector3d(-dir);
      pl.AddPointForce(w * u, tibia_is_insertion ? r_i : r_o, w);
      continue;
    }
    const double T = ws.bundle_force_N[i];
    if (OnShank(b.insertion.body)) shank_other.AddPointForce(T * dir, r_i);
    if (OnShank(b.origin.body)) shank_other.AddPointForce(-T * dir, r_o);
    if (b.insertion.body == kPatella) patella_other.AddPointForce(T * dir, r_i);
    if (b.origin.body == kPatella) patella_other.AddPointForce(-T * dir, r_o);
  }
  in.patellar_ligament = LineOf(pl, K);

  // Muscles, per newton of their group's force: the quadriceps on the patella (the tendon), the
  // hamstrings and gastrocnemius on the shank, and each group on the thigh.
  Planar quad, ham, gas, quad_thigh, ham_thigh, gas_thigh;
  for (const MuscleFibre& m : model.muscles) {
    const bool is_quad = m.group == MuscleGroup::kQuadriceps;
    const bool is_ham = m.group == MuscleGroup::kHamstrings;
    Planar& on_knee = is_quad ? quad : is_ham ? ham : gas;
    Planar& on_thigh = is_quad ? quad_thigh : is_ham ? ham_thigh : gas_thigh;
    FibrePath(model, ws, m, [&](int body, const Eigen::Vector3d& u, const Eigen::Vector3d& r) {
      const bool knee_side = is_quad ? body == kPatella : OnShank(body);
      if (knee_side) on_knee.AddPointForce(m.share * u, r, m.share);
      if (OnThigh(body)) on_thigh.AddPointForce(m.share * u, r);
    });
  }
  const Vec2 P = Xy(ws.body[kPatella].p_WoBo_W);
  in.quadriceps_tendon = LineOf(quad, P);
  in.hamstrings = LineOf(ham, K);
  in.gastrocnemius = LineOf(gas, K);
  in.hamstrings_force_N = ws.hamstrings_force_N;
  in.gastrocnemius_force_N = ws.gastrocnemius_force_N;
  in.quadriceps_on_thigh = quad_thigh.force;
  in.hamstrings_on_thigh = ham_thigh.force;
  in.gastrocnemius_on_thigh = gas_thigh.force;

  // The patella's weight is one of its other loads; the thigh's weight is the femur's and the
  // patella's.
  const double m_patella = model.bodies[kPatella].mass_kg;
  patella_other.AddPointForce(m_patella * model.gravity_W, ws.body[kPatella].p_WoBcm_W);
  in.thigh_weight_N = Xy((model.bodies[kFemur].mass_kg + m_patella) * model.gravity_W);
  in.shank_other_force_N = shank_other.force;
  in.shank_other_moment_N_m = shank_other.MomentAbout(K);
  in.patella_other_force_N = patella_other.force;
  in.patella_other_moment_N_m = patella_other.MomentAbout(K);
  return in;
}

// --- Channels ---

namespace {

using In = SagittalInverseInput;

// A position (mm) of a Vector2d member, its direction (N/N) or angle (deg, derived), a force
// (N) or a moment (N m).
#define GENU_SAGITTAL(NAME, UNITS, DESC, EXPR, SCALE)                 \
  SagittalChannel {                                                   \
    NAME, UNITS, DESC, [](const In& in) { return (SCALE) * (EXPR); }, \
        [](In& in, double v) { EXPR = v / (SCALE); }, false           \
  }
#define GENU_SAGITTAL_ANGLE(NAME, DESC, LINE)                                           \
  SagittalChannel {                                                                     \
    NAME, "deg", DESC,                                                                  \
        [](const In& in) {                                                              \
          return kDegPerRad * std::atan2(in.LINE.direction.y(), in.LINE.direction.x()); \
        },                                                                              \
        nullptr, false                                                                  \
  }
#define GENU_SAGITTAL_LINE(PREFIX, LINE, WHAT)                                              \
  GENU_SAGITTAL(PREFIX "_x_mm", "mm", WHAT ": a point on its line of action, ground X",     \
                in.LINE.point_m.x(), 1e3),                                                  \
      GENU_SAGITTAL(PREFIX "_y_mm", "mm", WHAT ": a point on its line of action, ground Y", \
                    in.LINE.point_m.y(), 1e3),                                              \
      GENU_SAGITTAL(PREFIX "_direction_x", "N/N",                                           \
                    WHAT                                                                    \
                    ": its force per newton of the member's force, ground X (sagittal "     \
                    "projection of the share-weighted unit vectors)",                       \
                    in.LINE.direction.x(), 1.0),                                            \
      GENU_SAGITTAL(PREFIX "_direction_y", "N/N",                                           \
                    WHAT ": its force per newton of the member's force, ground Y",          \
                    in.LINE.direction.y(), 1.0),                                            \
      GENU_SAGITTAL_ANGLE(PREFIX "_angle_deg",                                              \
                          WHAT                                                              \
                          ": direction of its pull from ground X towards Y (derived from "  \
                          "the direction channels)",                                        \
                          LINE)

}  // namespace

const std::vector<SagittalChannel>& SagittalInputChannels() {
  static const std::vector<SagittalChannel> channels = {
      GENU_SAGITTAL("sagittal_knee_centre_x_mm", "mm",
                    "knee centre (tibia origin) in the sagittal plane, ground X (forward)",
                    in.knee_centre_m.x(), 1e3),
      GENU_SAGITTAL("sagittal_knee_centre_y_mm", "mm", "knee centre, ground Y (up)",
                    in.knee_centre_m.y(), 1e3),
      GENU_SAGITTAL("sagittal_tf_contact_x_mm", "mm",
                    "tibiofemoral contact point on the line of action of the lateral + medial "
                    "resultant, nearest their force-weighted mean contact point, ground X",
                    in.tf_contact_m.x(), 1e3),
      GENU_SAGITTAL("sagittal_tf_contact_y_mm", "mm", "tibiofemoral contact point, ground Y",
                    in.tf_contact_m.y(), 1e3),
      GENU_SAGITTAL("sagittal_pf_contact_x_mm", "mm",
                    "patellofemoral contact point on the contact force's line of action, nearest "
                    "the mean contact point, ground X",
                    in.pf_contact_m.x(), 1e3),
      GENU_SAGITTAL("sagittal_pf_contact_y_mm", "mm", "patellofemoral contact point, ground Y",
                    in.pf_contact_m.y(), 1e3),
      GENU_SAGITTAL_LINE("sagittal_patellar_ligament", patellar_ligament,
                         "patellar ligament's pull on the tibia (bundles by tension share)"),
      GENU_SAGITTAL_LINE("sagittal_quadriceps_tendon", quadriceps_tendon,
                         "quadriceps' pull on the patella (fibres by share, from the wrap)"),
      GENU_SAGITTAL_LINE("sagittal_hamstrings", hamstrings, "hamstrings' pull on the shank"),
      GENU_SAGITTAL_LINE("sagittal_gastrocnemius", gastrocnemius,
                         "gastrocnemius' pull on the shank (foot)"),
      SagittalChannel{"hamstrings_force_N", "N", "",
                      [](const In& in) { return in.hamstrings_force_N; },
                      [](In& in, double v) { in.hamstrings_force_N = v; }, true},
      SagittalChannel{"gastrocnemius_force_N", "N", "",
                      [](const In& in) { return in.gastrocnemius_force_N; },
                      [](In& in, double v) { in.gastrocnemius_force_N = v; }, true},
      GENU_SAGITTAL("sagittal_external_force_x_N", "N",
                    "shank's external load (all but what crosses the knee: ground, weights, "
                    "inertia; minus the knee load), ground X",
                    in.external_force_N.x(), 1.0),
      GENU_SAGITTAL("sagittal_external_force_y_N", "N", "shank's external load, ground Y",
                    in.external_force_N.y(), 1.0),
      GENU_SAGITTAL("sagittal_external_moment_N_m", "N m",
                    "shank's external moment about the knee centre, + about ground Z (extends)",
                    in.external_moment_N_m, 1.0),
      GENU_SAGITTAL("sagittal_shank_other_force_x_N", "N",
                    "other ligament bundles' (not the patellar ligament) pull on the shank, "
                    "ground X",
                    in.shank_other_force_N.x(), 1.0),
      GENU_SAGITTAL("sagittal_shank_other_force_y_N", "N",
                    "other ligament bundles' pull on the shank, ground Y",
                    in.shank_other_force_N.y(), 1.0),
      GENU_SAGITTAL("sagittal_shank_other_moment_N_m", "N m",
                    "other ligament bundles' moment on the shank about the knee centre",
                    in.shank_other_moment_N_m, 1.0),
      GENU_SAGITTAL("sagittal_patella_other_force_x_N", "N",
                    "other loads on the patella (retinacula, other bundles, weight), ground X",
                    in.patella_other_force_N.x(), 1.0),
      GENU_SAGITTAL("sagittal_patella_other_force_y_N", "N", "other loads on the patella, ground Y",
                    in.patella_other_force_N.y(), 1.0),
      GENU_SAGITTAL("sagittal_patella_other_moment_N_m", "N m",
                    "other loads' moment on the patella about the knee centre",
                    in.patella_other_moment_N_m, 1.0),
      GENU_SAGITTAL("sagittal_quadriceps_on_thigh_x", "N/N",
                    "quadriceps' pull on femur + patella per newton of F_Q (the rectus "
                    "femoris), ground X",
                    in.quadriceps_on_thigh.x(), 1.0),
      GENU_SAGITTAL("sagittal_quadriceps_on_thigh_y", "N/N",
                    "quadriceps' pull on femur + patella per newton of F_Q, ground Y",
                    in.quadriceps_on_thigh.y(), 1.0),
      GENU_SAGITTAL("sagittal_hamstrings_on_thigh_x", "N/N",
                    "hamstrings' pull on the femur per newton of F_H (heads from the femur), "
                    "ground X",
                    in.hamstrings_on_thigh.x(), 1.0),
      GENU_SAGITTAL("sagittal_hamstrings_on_thigh_y", "N/N",
                    "hamstrings' pull on the femur per newton of F_H, ground Y",
                    in.hamstrings_on_thigh.y(), 1.0),
      GENU_SAGITTAL("sagittal_gastrocnemius_on_thigh_x", "N/N",
                    "gastrocnemius' pull on the femur per newton of F_G, ground X",
                    in.gastrocnemius_on_thigh.x(), 1.0),
      GENU_SAGITTAL("sagittal_gastrocnemius_on_thigh_y", "N/N",
                    "gastrocnemius' pull on the femur per newton of F_G, ground Y",
                    in.gastrocnemius_on_thigh.y(), 1.0),
      GENU_SAGITTAL("sagittal_thigh_weight_x_N", "N", "weight of femur + patella, ground X",
                    in.thigh_weight_N.x(), 1.0),
      GENU_SAGITTAL("sagittal_thigh_weight_y_N", "N", "weight of femur + patella, ground Y",
                    in.thigh_weight_N.y(), 1.0),
  };
  return channels;
}

#undef GENU_SAGITTAL_LINE
#undef GENU_SAGITTAL_ANGLE
#undef GENU_SAGITTAL

std::vector<SagittalInverseInput> SagittalInputsFromChannels(const std::vector<Channel>& channels,
                                                             bool include_thigh_weight) {
  auto find = [&](const char* name) -> const Channel* {
    for (const Channel& c : channels) {
      if (c.name == name) return &c;
    }
    return nullptr;
  };
  std::string missing, uneven;
  size_t samples = 0;
  bool first = true;
  for (const SagittalChannel& s : SagittalInputChannels()) {
    if (!s.set) continue;
    const Channel* c = find(s.name);
    if (!c) {
      missing += missing.empty() ? s.name : std::string(", ") + s.name;
      continue;
    }
    if (first) {
      samples = c->values.size();
      first = false;
    } else if (c->values.size() != samples) {
      uneven += uneven.empty() ? s.name : std::string(", ") + s.name;
    }
  }
  if (!missing.empty()) {
    throw std::invalid_argument(
        "the inverse solution's input channels are missing: " + missing +
        " (a forward run writes them since genu has the inverse solution: rerun the "
        "simulation)");
  }
  if (!uneven.empty()) {
    throw std::invalid_argument("channels of another length than the first input channel's (" +
                                std::to_string(samples) + " samples): " + uneven);
  }
  std::vector<SagittalInverseInput> out(samples);
  for (SagittalInverseInput& in : out) in.include_thigh_weight = include_thigh_weight;
  for (const SagittalChannel& s : SagittalInputChannels()) {
    if (!s.set) continue;
    const Channel* c = find(s.name);
    for (size_t i = 0; i < samples; ++i) s.set(out[i], c->values[i]);
  }
  return out;
}

}  // namespace genu
