// The checks of the equations of motion that MODEL.md §4 asks for, on knees built inline:
//   - the spatial knee, all 12 coordinates, against an independent derivation with SymPy's
//     KanesMethod (tests/engine/kane_reference.py), to round-off;
//   - the mass matrix: symmetric, positive definite, the Hessian of the kinetic energy;
//   - the bias and gravity forces against Lagrange's equations by finite differences of T, V;
//   - a conservative knee (ligaments without damping, a constant quadriceps force, gravity)
//     conserves T + V under genu's integrator;
//   - the kinematic Jacobians and bias accelerations against finite differences.
// docs/dynamics.md reports the agreement reached.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "engine/bearing.h"
#include "engine/forward.h"
#include "engine/integrator.h"
#include "engine/kinematics.h"
#include "engine/ligament.h"
#include "engine/model.h"
#include "engine/workspace.h"

namespace genu {
namespace {

// A random state about the model's initial pose: each active coordinate displaced (flexion by
// up to 0.6 rad, the other rotations 0.2 rad, translations 10 mm) and moving (rotations up to
// 2 rad/s, translations 0.2 m/s); held coordinates at their values, still.
void RandomActiveState(const Model& model, std::mt19937& rng, VectorQ& q, VectorQ& u) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  q = model.q_initial;
  u = VectorQ::Zero();
  for (int i = 0; i < kNq; ++i) {
    if (!model.active[i]) continue;
    q[i] += (i == kKneeFlexion ? 0.6 : (i % 6 < 3 ? 0.2 : 0.01)) * unit(rng);
    u[i] = (i % 6 < 3 ? 2.0 : 0.2) * unit(rng);
  }
}

Eigen::Matrix3d Inertia(double xx, double yy, double zz, double xy, double yz, double zx) {
  Eigen::Matrix3d I;
  I << xx, xy, zx, xy, yy, yz, zx, yz, zz;
  return I;
}

BodyInertia Body(double mass_kg, const Eigen::Vector3d& p_BoBcm_B, const Eigen::Matrix3d& I) {
  BodyInertia b;
  b.mass_kg = mass_kg;
  b.p_BoBcm_B = p_BoBcm_B;
  b.inertia_Bcm_B = I;
  return b;
}

// Bodies with off-origin centres of mass and full inertias, a tilted insert, a tibia lean
// and a trunk flexion that are cubic in knee flexion. The foot is fixed.
Model BodiesModel() {
  Model m;
  m.gravity_W = Eigen::Vector3d(0.0, -9.81, 0.0);
  m.bodies[kFoot] = Body(1.0, {0.05, -0.03, 0.0}, Inertia(2e-3, 3e-3, 3e-3, 1e-4, 0.0, 0.0));
  m.bodies[kTibia] =
      Body(3.5, {0.01, -0.15, 0.005}, Inertia(0.05, 0.006, 0.05, 0.001, -0.001, 0.002));
  m.bodies[kInsert] = Body(0.05, {0.001, 0.004, 0.002}, Inertia(2e-5, 4e-5, 2e-5, 0.0, 0.0, 0.0));
  m.bodies[kFemur] = Body(8.0, {0.01, 0.2, 0.004}, Inertia(0.12, 0.03, 0.11, 0.002, 0.003, 0.001));
  m.bodies[kPatella] =
      Body(0.4, {-0.01, 0.005, 0.002}, Inertia(1e-4, 2e-4, 1.5e-4, 1e-5, 2e-5, 0.0));
  m.bodies[kPelvis] = Body(25.0, {0.02, 0.3, -0.08}, Inertia(1.2, 0.4, 1.1, 0.05, 0.03, 0.02));
  m.bodies[kToes] = Body(0.15, {0.02, 0.01, 0.003}, Inertia(2e-5, 5e-5, 5e-5, 1e-6, 0.0, 0.0));
  m.p_FootoToes_Foot = Eigen::Vector3d(0.13, -0.06, 0.01);
  m.p_WoGround_W = Eigen::Vector3d(0.01, 0.0, 0.02);
  m.p_FootoGround_Foot = Eigen::Vector3d(0.0, -0.05, 0.0);  // ankle centre at (0.01, 0.05, 0.02)
  m.p_ToAnkle_T = Eigen::Vector3d(0.005, -0.38, 0.003);
  m.p_FoHip_F = Eigen::Vector3d(0.01, 0.42, -0.02);
  m.R_TI = (Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()) *
            Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitZ()))
               .toRotationMatrix();
  m.p_ToIo_T = Eigen::Vector3d(0.002, 0.001, -0.001);
  m.motion.tibia_lean_deg.c = {1.0, 0.3, -1e-3, 2e-6};
  m.motion.trunk_flexion_deg.c = {2.0, 0.5, -2e-3, 1e-6};
  return m;
}

// A constant ground-frame force on a patella point (exercises the projection of wrenches).
const Eigen::Vector3d kPatellaForce_N(-100.0, 50.0, 10.0);
const Eigen::Vector3d kPatellaForcePoint_P(0.005, 0.02, 0.001);

// Kinematics and dynamics of ws's state with only gravity and the patella force applied.
void EvaluateGravityAndPatellaForce(const Model& model, Workspace& ws) {
  ComputeKinematics(model, ws);
  ComputeLigaments(model, ws);
  ComputeMuscles(model, ws);
  ws.wrench[kContactForce].Clear();
  const Attachment at{kPatella, kPatellaForcePoint_P};
  ws.wrench[kContactForce].AddPointForce(kPatella, kPatellaForce_N, PointPosition(ws, at), ws.body);
  ComputeDynamics(model, ws);
}

// JSON writers.
std::string Json(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}
std::string Json(const Eigen::Vector3d& v) {
  return "[" + Json(v.x()) + ", " + Json(v.y()) + ", " + Json(v.z()) + "]";
}
std::string Json(const Eigen::Matrix3d& A) {
  std::string out = "[";
  for (int i = 0; i < 3; ++i) out += (i ? ", " : "") + Json(Eigen::Vector3d(A.row(i)));
  return out + "]";
}
std::string Json(const std::vector<double>& c) {
  std::string out = "[";
  for (size_t i = 0; i < c.size(); ++i) out += (i ? ", " : "") + Json(c[i]);
  return out + "]";
}
std::string Json(const BodyInertia& b) {
  return "{\"mass_kg\": " + Json(b.mass_kg) + ", \"p_BoBcm_B\": " + Json(b.p_BoBcm_B) +
         ", \"inertia_Bcm_B\": " + Json(b.inertia_Bcm_B) + "}";
}

// The knee's twelve coordinates (femur on tibia, patella on femur), which the SymPy derivation
// covers; the bearing's and the pin's follow them.
constexpr int kKnee = 12;

struct State {
  VectorQ q = VectorQ::Zero(), u = VectorQ::Zero();
};

std::string ReferenceInput(const Model& m, const std::vector<State>& states) {
  const Eigen::Vector3d p_ankle_W = m.p_WoGround_W - m.p_FootoGround_Foot;  // foot fixed
  std::string s = "{\"gravity_W\": " + Json(m.gravity_W);
  s += ", \"p_ankle_W\": " + Json(p_ankle_W);
  s += ", \"p_ToAnkle_T\": " + Json(m.p_ToAnkle_T);
  s += ", \"p_FoHip_F\": " + Json(m.p_FoHip_F);
  s += ", \"tibia_lean_deg\": " + Json(m.motion.tibia_lean_deg.c);
  s += ", \"trunk_flexion_deg\": " + Json(m.motion.trunk_flexion_deg.c);
  s += ", \"bodies\": {\"tibia\": " + Json(m.bodies[kTibia]);
  s += ", \"femur\": " + Json(m.bodies[kFemur]);
  s += ", \"patella\": " + Json(m.bodies[kPatella]);
  s += ", \"pelvis\": " + Json(m.bodies[kPelvis]) + "}";
  const BodyInertia& ins = m.bodies[kInsert];
  s += ", \"insert\": {\"mass_kg\": " + Json(ins.mass_kg) +
       ", \"p_BoBcm_B\": " + Json(ins.p_BoBcm_B) +
       ", \"inertia_Bcm_B\": " + Json(ins.inertia_Bcm_B) + ", \"R_TI\": " + Json(m.R_TI) +
       ", \"p_ToIo_T\": " + Json(m.p_ToIo_T) + "}";
  s += ", \"patella_force\": {\"f_W\": " + Json(kPatellaForce_N) +
       ", \"p_P\": " + Json(kPatellaForcePoint_P) + "}";
  s += ", \"states\": [";
  for (size_t k = 0; k < states.size(); ++k) {
    const std::vector<double> q(states[k].q.data(), states[k].q.data() + kKnee);
    const std::vector<double> u(states[k].u.data(), states[k].u.data() + kKnee);
    s += (k ? ", " : "") + std::string("{\"q\": ") + Json(q) + ", \"u\": " + Json(u) + "}";
  }
  return s + "]}\n";
}

bool SympyAvailable() {
  const std::string python = GENU_PYTHON;
  if (python.empty()) return false;
  return std::system((python + " -c 'import sympy, numpy' >/dev/null 2>&1").c_str()) == 0;
}

// Runs the reference script on `input`; returns its stdout ("" on failure).
std::string RunReference(const std::string& input) {
  const std::string path =
      testing::TempDir() + "kane_reference_input_" + std::to_string(getpid()) + ".json";
  std::ofstream(path) << input;
  const std::string command = std::string(GENU_PYTHON) + " " + GENU_SOURCE_DIR +
                              "/tests/engine/kane_reference.py < " + path;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return "";
  std::string out;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  const int status = pclose(pipe);
  std::remove(path.c_str());
  return status == 0 ? out : "";
}

// Every number after "results" in the script's output, in order (M row by row, then f).
std::vector<double> ResultNumbers(const std::string& json) {
  std::vector<double> out;
  const char* p = json.c_str() + std::min(json.find("\"results\""), json.size());
  while (*p != '\0') {
    if (*p == '-' || (*p >= '0' && *p <= '9')) {
      char* end = nullptr;
      out.push_back(std::strtod(p, &end));
      p = end;
    } else {
      ++p;
    }
  }
  return out;
}

// Errors in the metric of the mass matrix, so that rows in rad and in m compare. Matrices:
// max |A_ij - B_ij| / sqrt(B_ii B_jj). Vectors: with D = diag(M)^(-1/2),
// max |D (a - b)| / max |D b|.
template <typename Matrix>
double MatrixError(const Matrix& A, const Matrix& B) {
  double e = 0.0;
  for (int i = 0; i < B.rows(); ++i) {
    for (int j = 0; j < B.cols(); ++j) {
      e = std::max(e, std::abs(A(i, j) - B(i, j)) / std::sqrt(B(i, i) * B(j, j)));
    }
  }
  return e;
}
template <typename Vector, typename Matrix>
double VectorError(const Vector& a, const Vector& b, const Matrix& M) {
  const Vector d = M.diagonal().cwiseSqrt().cwiseInverse();
  return (a - b).cwiseProduct(d).cwiseAbs().maxCoeff() / b.cwiseProduct(d).cwiseAbs().maxCoeff();
}

TEST(KaneCrossCheck, SpatialKneeMatchesSympyKanesMethod) {
  if (!SympyAvailable()) {
    GTEST_SKIP() << "GENU_PYTHON ('" << GENU_PYTHON << "') cannot import sympy and numpy";
  }
  Model model = BodiesModel();
  // Every inertia off-diagonal in its own frame, the insert's too.
  model.bodies[kInsert].inertia_Bcm_B = Inertia(2e-5, 4e-5, 2e-5, 3e-6, -2e-6, 1e-6);

  // Seeded random states over a knee's range, away from the planar ones: every angle,
  // translation and speed is nonzero, of either sign where a knee takes both.
  std::mt19937 rng(20240611);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  auto signed_uniform = [&](double lo, double hi) {
    const double magnitude = uniform(lo, hi);
    return uniform(0.0, 1.0) < 0.5 ? -magnitude : magnitude;
  };
  std::vector<State> states(8);
  for (State& s : states) {
    s.q.head<kKnee>() << uniform(0.1, 1.9), signed_uniform(0.05, 0.2), signed_uniform(0.05, 0.4),
        signed_uniform(0.003, 0.02), uniform(0.005, 0.04), signed_uniform(0.002, 0.01),
        signed_uniform(0.1, 0.6), signed_uniform(0.05, 0.3), signed_uniform(0.05, 0.3),
        uniform(0.02, 0.06), signed_uniform(0.005, 0.03), signed_uniform(0.002, 0.01);
    for (int i = 0; i < kKnee; ++i) {
      s.u[i] = i % 6 < 3 ? signed_uniform(0.5, 3.0) : signed_uniform(0.05, 0.3);
    }
  }

  const std::string output = RunReference(ReferenceInput(model, states));
  ASSERT_FALSE(output.empty()) << "tests/engine/kane_reference.py failed";
  const std::vector<double> numbers = ResultNumbers(output);
  constexpr int kPerState = kKnee * kKnee + kKnee;
  ASSERT_EQ(numbers.size(), states.size() * kPerState);

  double worst_M = 0.0, worst_f = 0.0;
  Workspace ws(model);
  for (size_t k = 0; k < states.size(); ++k) {
    ws.q = states[k].q;
    ws.u = states[k].u;
    EvaluateGravityAndPatellaForce(model, ws);
    const VectorQ f_genu = ws.qfrc_applied - ws.qfrc_bias;
    const double* ref = numbers.data() + kPerState * k;
    // The knee's block; the held bearing and pin rows are the identity, without force.
    using MatrixK = Eigen::Matrix<double, kKnee, kKnee>;
    using VectorK = Eigen::Matrix<double, kKnee, 1>;
    const MatrixK M_ref =
        Eigen::Map<const Eigen::Matrix<double, kKnee, kKnee, Eigen::RowMajor>>(ref);
    const VectorK f_ref = Eigen::Map<const VectorK>(ref + kKnee * kKnee);
    const MatrixK M_genu = ws.mass_matrix.topLeftCorner<kKnee, kKnee>();
    const double e_M = MatrixError(M_genu, M_ref);
    const double e_f = VectorError(VectorK(f_genu.head<kKnee>()), f_ref, M_ref);
    EXPECT_EQ(ws.mass_matrix.bottomRows<kNq - kKnee>(),
              (MatrixQ::Identity().bottomRows<kNq - kKnee>()));
    EXPECT_EQ(f_genu.tail<kNq - kKnee>(), (Eigen::Matrix<double, kNq - kKnee, 1>::Zero()));
    worst_M = std::max(worst_M, e_M);
    worst_f = std::max(worst_f, e_f);
    // Round-off is ~1e-15 (docs/dynamics.md); 1e-13 leaves two orders for other compilers and
    // libraries.
    EXPECT_LT(e_M, 1e-13) << "state " << k << "\ngenu\n" << M_genu << "\nsympy\n" << M_ref;
    EXPECT_LT(e_f, 1e-13) << "state " << k << "\ngenu  " << f_genu.transpose() << "\nsympy "
                          << f_ref.transpose();
  }
  RecordProperty("worst_mass_matrix_rel", Json(worst_M));
  RecordProperty("worst_forcing_rel", Json(worst_f));
  std::printf("Kane cross-check over %zu states: mass matrix %.2e, forcing %.2e (relative)\n",
              states.size(), worst_M, worst_f);
}

// The full 12-coordinate knee: the same bodies, a moving foot (optional), four femur-tibia
// bundles and the patellar tendon without damping, and a quadriceps fibre from the patella to
// the femur.
Model FullModel(bool foot_moves) {
  Model m = BodiesModel();
  if (foot_moves) {
    m.motion.foot_rotation_deg[0].c = {0.0, 0.05, 1e-4};
    m.motion.foot_rotation_deg[1].c = {0.0, -0.02};
    m.motion.foot_rotation_deg[2].c = {0.0, 0.1, -2e-4, 1e-6};
    m.motion.foot_start_flexion_deg = -30.0;  // moving at every state tested
    // The heel lifts about the forefoot while the toes stay flat: the toes then move with q
    // unlike the foot.
    m.motion.heel_lift_deg = 15.0;
    m.motion.heel_lift_start_deg = -60.0;
    m.motion.heel_lift_full_deg = 200.0;
    m.motion.p_FootoForefoot_Foot = m.p_FootoToes_Foot;
  }
  m.q_initial.head<kKnee>() << 0.35, 0.02, -0.03, 0.001, 0.03, 0.002, 0.2, 0.05, -0.04, 0.045, 0.01,
      0.003;

  // Each bundle's slack length gives it the stated strain at q_initial.
  Workspace ws(m);
  ComputeKinematics(m, ws);
  auto bundle = [&](const char* name, Attachment origin, Attachment insertion,
                    double stiffness_N_per_m, double initial_strain) {
    LigamentBundle b;
    b.name = name;
    b.origin = origin;
    b.insertion = insertion;
    b.law.stiffness_N_per_m = stiffness_N_per_m;
    b.law.reference_strain = 0.03;
    b.law.damping_s = 0.0;
    const double length = (PointPosition(ws, insertion) - PointPosition(ws, origin)).norm();
    b.law.slack_length_m = SlackLengthFromReferenceStrain(length, initial_strain);
    return b;
  };
  m.ligaments = {
      bundle("MCL", {kFemur, {0.0, 0.005, -0.04}}, {kTibia, {-0.005, -0.05, -0.04}}, 8e4, 0.04),
      bundle("LCL", {kFemur, {0.0, 0.005, 0.04}}, {kTibia, {-0.01, -0.045, 0.045}}, 6e4, 0.08),
      bundle("ACL", {kFemur, {-0.015, 0.0, 0.01}}, {kTibia, {0.01, -0.005, -0.005}}, 5e4, 0.05),
      bundle("PCL", {kFemur, {0.01, -0.005, -0.01}}, {kTibia, {-0.02, -0.01, 0.0}}, 7e4, 0.03),
      bundle("patellar_tendon", {kPatella, {0.0, -0.02, 0.0}}, {kTibia, {0.035, -0.04, 0.0}}, 2e5,
             0.06),
  };
  MuscleFibre quadriceps;
  quadriceps.name = "quadriceps";
  quadriceps.group = MuscleGroup::kQuadriceps;
  quadriceps.origin = {kFemur, {0.03, 0.25, 0.0}};
  quadriceps.insertion = {kPatella, {0.0, 0.02, 0.0}};
  quadriceps.share = 1.0;
  m.muscles = {quadriceps};
  m.initial_quadriceps_force_N = 100.0;
  return m;
}

// The same knee with its turning parts active: a mobile insert on an axis off the tray's
// origin, a hinge pin body with its own axis and an off-axis centre of mass, and their stops
// (without damping), and an ML spring without damping between two femoral points and the
// insert; every turning part off its rest.
Model TurningPartsModel(bool foot_moves) {
  Model m = FullModel(foot_moves);
  m.active[kBearingRotation] = m.active[kPinRotation] = true;
  m.bearing.p_TrayoAxis_Tray = Eigen::Vector3d(0.004, 0.0, -0.003);
  m.bearing.stop = {0.05, 3.0, 0.0};  // rad, N m/rad, N m s/rad
  m.pin.p_TrayoAxis_Tray = Eigen::Vector3d(-0.006, 0.0, 0.002);
  m.pin.stop = {0.04, 2.0, 0.0};
  m.bodies[kPin] = Body(0.09, {-0.005, 0.01, 0.003}, Inertia(3e-5, 2.5e-6, 2.8e-5, 1e-6, 0.0, 0.0));
  m.q_initial[kBearingRotation] = 0.02;
  m.q_initial[kPinRotation] = -0.03;
  m.ml_spring.stiffness_N_per_m = 2e4;
  m.ml_spring.p_FoPoint_F = {{0.0, 0.0, -0.02}, {0.002, 0.001, 0.022}};
  // The insert points the femoral points coincide with, 1 mm off in ML so that it pulls.
  std::array<Mat3<double>, kNumBodies> R;
  std::array<Vec3<double>, kNumBodies> p;
  BodyPoses<double>(m, m.q_initial.data(), 0.0, R, p);
  Eigen::Matrix3d R_WF, R_WI;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R_WF(i, j) = R[kFemur].m[i][j], R_WI(i, j) = R[kInsert].m[i][j];
  }
  const Eigen::Vector3d p_WF(p[kFemur].x, p[kFemur].y, p[kFemur].z);
  const Eigen::Vector3d p_WI(p[kInsert].x, p[kInsert].y, p[kInsert].z);
  for (const Eigen::Vector3d& p_F : m.ml_spring.p_FoPoint_F) {
    m.ml_spring.p_IoPoint0_I.push_back(R_WI.transpose() * (p_WF + R_WF * p_F - p_WI) +
                                       Eigen::Vector3d(0.0, 0.0, 1e-3));
  }
  return m;
}

// The models the checks below run on: the knee with its turning parts held, then active.
std::vector<Model> KneeModels(bool foot_moves) {
  return {FullModel(foot_moves), TurningPartsModel(foot_moves)};
}

double KineticEnergy(const Model& model, const Workspace& ws) {
  double t = 0.0;
  for (int b = 0; b < kNumBodies; ++b) {
    const BodyKinematics& k = ws.body[b];
    t += 0.5 * model.bodies[b].mass_kg * k.v_WBcm_W.squaredNorm();
    t += 0.5 * k.w_WB_W.dot(k.inertia_Bcm_W * k.w_WB_W);
  }
  return t;
}

TEST(Dynamics, MassMatrixIsSymmetricPositiveDefiniteAndMatchesKineticEnergy) {
  // On the knee with its turning parts held (their rows the identity) and active.
  for (const Model& model : KneeModels(/*foot_moves=*/true)) {
    const char* which = model.active[kBearingRotation] ? "turning parts active" : "held";
    Workspace ws(model);
    std::mt19937 rng(7);
    double worst_symmetry = 0.0, worst_hessian = 0.0;
    for (int trial = 0; trial < 5; ++trial) {
      VectorQ q, u;
      RandomActiveState(model, rng, q, u);
      ws.q = q;
      ws.u = u;
      Forward(model, ws);
      const MatrixQ M = ws.mass_matrix;
      const double scale = M.cwiseAbs().maxCoeff();
      worst_symmetry = std::max(worst_symmetry, (M - M.transpose()).cwiseAbs().maxCoeff() / scale);
      EXPECT_EQ(Eigen::LLT<MatrixQ>(M).info(), Eigen::Success);

      // T(u) is quadratic in u, so central second differences are exact but for round-off.
      // A held coordinate's row and column are the identity.
      auto energy = [&](const VectorQ& speeds) {
        ws.u = speeds;
        ComputeKinematics(model, ws);
        return KineticEnergy(model, ws);
      };
      const double h = 0.1;
      MatrixQ H = MatrixQ::Identity();
      for (int i = 0; i < kNq; ++i) {
        for (int j = 0; j < kNq; ++j) {
          if (!model.active[i] || !model.active[j]) {
            EXPECT_EQ(M(i, j), i == j ? 1.0 : 0.0) << which << " " << i << ", " << j;
            continue;
          }
          VectorQ pp = u, pm = u, mp = u, mm = u;
          pp[i] += h, pp[j] += h;
          pm[i] += h, pm[j] -= h;
          mp[i] -= h, mp[j] += h;
          mm[i] -= h, mm[j] -= h;
          H(i, j) = (energy(pp) - energy(pm) - energy(mp) + energy(mm)) / (4.0 * h * h);
        }
      }
      worst_hessian = std::max(worst_hessian, MatrixError(H, M));
    }
    EXPECT_LT(worst_symmetry, 1e-12) << which;
    EXPECT_LT(worst_hessian, 1e-6) << which;
    RecordProperty(std::string("worst_symmetry_rel ") + which, Json(worst_symmetry));
    RecordProperty(std::string("worst_hessian_rel ") + which, Json(worst_hessian));
    std::printf("Mass matrix (%s): asymmetry %.2e, |d2T/du2 - M| %.2e (relative)\n", which,
                worst_symmetry, worst_hessian);
  }
}

TEST(Dynamics, BiasAndGravityForcesMatchLagrangesEquations) {
  // Lagrange's equations from the kinetic energy alone: with p = dT/du,
  //   qfrc_bias = d/dt p (at zero qddot) - dT/dq,   qfrc_gravity = -dV_g/dq,
  // all by central differences of T and V_g in 3D, with the foot moving (the Kane check keeps
  // it fixed). The gyroscopic terms w x I w do no work, so the energy test cannot see them;
  // this test and the Kane check do.
  for (const Model& model : KneeModels(/*foot_moves=*/true)) {
    const char* which = model.active[kBearingRotation] ? "turning parts active" : "held";
    Workspace ws(model);
    auto kinetic = [&](const VectorQ& q, const VectorQ& u) {
      ws.q = q;
      ws.u = u;
      ComputeKinematics(model, ws);
      return KineticEnergy(model, ws);
    };
    auto gravity_potential = [&](const VectorQ& q) {
      ws.q = q;
      ws.u.setZero();
      ComputeKinematics(model, ws);
      double v = 0.0;
      for (int b = 0; b < kNumBodies; ++b) {
        v -= model.bodies[b].mass_kg * model.gravity_W.dot(ws.body[b].p_WoBcm_W);
      }
      return v;
    };
    // T is quadratic in u: central differences in u are exact but for round-off.
    auto momentum = [&](const VectorQ& q, const VectorQ& u) {
      VectorQ p = VectorQ::Zero();
      for (int i = 0; i < kNq; ++i) {
        if (!model.active[i]) continue;  // held: no speed, no equation
        VectorQ up = u, um = u;
        up[i] += 1.0;
        um[i] -= 1.0;
        p[i] = (kinetic(q, up) - kinetic(q, um)) / 2.0;
      }
      return p;
    };

    std::mt19937 rng(5);
    double worst_bias = 0.0, worst_gravity = 0.0;
    for (int trial = 0; trial < 5; ++trial) {
      VectorQ q, u;
      RandomActiveState(model, rng, q, u);
      const double h = 1e-5;
      const VectorQ dp_dt = (momentum(q + h * u, u) - momentum(q - h * u, u)) / (2.0 * h);
      VectorQ dT_dq = VectorQ::Zero(), dV_dq = VectorQ::Zero();
      for (int i = 0; i < kNq; ++i) {
        if (!model.active[i]) continue;
        VectorQ qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        dT_dq[i] = (kinetic(qp, u) - kinetic(qm, u)) / (2.0 * h);
        dV_dq[i] = (gravity_potential(qp) - gravity_potential(qm)) / (2.0 * h);
      }
      ws.q = q;
      ws.u = u;
      Forward(model, ws);
      const VectorQ bias_lagrange = dp_dt - dT_dq;
      const VectorQ gravity_lagrange = -dV_dq;
      const double e_bias = VectorError(ws.qfrc_bias, bias_lagrange, ws.mass_matrix);
      const double e_gravity = VectorError(ws.qfrc_gravity, gravity_lagrange, ws.mass_matrix);
      EXPECT_LT(e_bias, 1e-6) << which << " trial " << trial << "\nKane     "
                              << ws.qfrc_bias.transpose() << "\nLagrange "
                              << bias_lagrange.transpose();
      EXPECT_LT(e_gravity, 1e-6) << which << " trial " << trial << "\nKane     "
                                 << ws.qfrc_gravity.transpose() << "\nLagrange "
                                 << gravity_lagrange.transpose();
      worst_bias = std::max(worst_bias, e_bias);
      worst_gravity = std::max(worst_gravity, e_gravity);
    }
    RecordProperty(std::string("worst_bias_rel ") + which, Json(worst_bias));
    RecordProperty(std::string("worst_gravity_rel ") + which, Json(worst_gravity));
    std::printf("Lagrange's equations (%s): bias forces %.2e, gravity %.2e (relative)\n", which,
                worst_bias, worst_gravity);
  }
}

// The elastic energy of a Blankevoort bundle, the integral of engine/ligament.h's law from the
// slack length: k s^3 / (12 e1 L0) in the toe region (s = L - L0 <= 2 e1 L0), then
// 2/3 k e1^2 L0^2 + k/2 ((L - (1 + e1) L0)^2 - (e1 L0)^2).
double BlankevoortPotential(const BlankevoortBundle& b, double length_m) {
  const double k = b.stiffness_N_per_m, l0 = b.slack_length_m, e1 = b.reference_strain;
  const double s = length_m - l0;
  if (s <= 0.0) return 0.0;
  if (s <= 2.0 * e1 * l0) return k * s * s * s / (12.0 * e1 * l0);
  const double linear = length_m - (1.0 + e1) * l0;
  return 2.0 / 3.0 * k * e1 * e1 * l0 * l0 + 0.5 * k * (linear * linear - e1 * l0 * e1 * l0);
}

struct Energy {
  double kinetic, gravity, ligaments, quadriceps;
  double turning = 0.0;  // the stops' and the ML spring's elastic energy
  double Total() const { return kinetic + gravity + ligaments + quadriceps + turning; }
};

// The elastic energy of a stop beyond its angle: k (|theta| - theta_stop)^2 / 2.
double StopPotential(const RotationalStop& stop, double theta) {
  const double excess = std::max(0.0, std::abs(theta) - stop.angle_rad);
  return 0.5 * stop.stiffness_N_m_per_rad * excess * excess;
}

Energy EnergyOf(const Model& model, const Workspace& ws) {
  Energy e{KineticEnergy(model, ws), 0.0, 0.0, 0.0};
  for (int b = 0; b < kNumBodies; ++b) {
    e.gravity -= model.bodies[b].mass_kg * model.gravity_W.dot(ws.body[b].p_WoBcm_W);
  }
  for (size_t i = 0; i < model.ligaments.size(); ++i) {
    e.ligaments += BlankevoortPotential(model.ligaments[i].law, ws.bundle_length_m[i]);
  }
  // A constant tension F along a line pulls its ends together: potential + F L.
  for (size_t i = 0; i < model.muscles.size(); ++i) {
    e.quadriceps += ws.fibre_force_N[i] * ws.fibre_length_m[i];
  }
  // The turning parts: their stops, and the ML spring, K/2 sum d_i^2 with d_i the ML offset of
  // each femoral point from its insert point in the insert frame.
  if (model.active[kBearingRotation]) {
    e.turning += StopPotential(model.bearing.stop, ws.q[kBearingRotation]);
  }
  if (model.active[kPinRotation]) e.turning += StopPotential(model.pin.stop, ws.q[kPinRotation]);
  const BodyKinematics &f = ws.body[kFemur], &ins = ws.body[kInsert];
  for (size_t i = 0; i < model.ml_spring.p_FoPoint_F.size(); ++i) {
    const Eigen::Vector3d x = f.p_WoBo_W + f.R_WB * model.ml_spring.p_FoPoint_F[i];
    const double d =
        (ins.R_WB.transpose() * (x - ins.p_WoBo_W) - model.ml_spring.p_IoPoint0_I[i]).z();
    e.turning += 0.5 * model.ml_spring.stiffness_N_per_m * d * d;
  }
  return e;
}

TEST(Dynamics, ConservativeSystemConservesEnergy) {
  Model model = FullModel(/*foot_moves=*/false);
  // The leg hangs upside down, so that the ligaments carry the weight in distraction (there is
  // no contact to carry it in compression) and the motion stays bounded.
  model.gravity_W = Eigen::Vector3d(0.0, 9.81, 0.0);
  model.solver.integrator = IntegratorKind::kDormandPrince45;
  model.solver.relative_tolerance = 1e-10;
  model.solver.absolute_tolerance = 1e-12;
  model.solver.absolute_tolerance_speed = 1e-10;
  model.solver.max_step_s = 1e-3;

  // The closed-form potential is the integral of the elastic law.
  for (const LigamentBundle& lig : model.ligaments) {
    for (double strain : {0.01, 0.05, 0.07, 0.12}) {
      const double l = lig.law.slack_length_m * (1.0 + strain), dl = 1e-7;
      const double dV =
          (BlankevoortPotential(lig.law, l + dl) - BlankevoortPotential(lig.law, l - dl)) /
          (2.0 * dl);
      EXPECT_NEAR(dV, BlankevoortElasticTension(lig.law, l),
                  1e-6 * BlankevoortElasticTension(lig.law, l));
    }
  }

  Workspace ws(model);
  ws.u.head<kKnee>() << 0.5, -0.2, 0.1, 0.02, -0.01, 0.015, -0.3, 0.2, 0.1, 0.01, -0.02, 0.005;
  ws.quadriceps_force_N = 100.0;
  Forward(model, ws);
  const Energy e0 = EnergyOf(model, ws);

  IntegratorState state;
  IntegratorStats stats;
  double worst_drift = 0.0, max_kinetic = e0.kinetic, min_strain = 1.0, max_strain = 0.0;
  VectorQ q_min = ws.q, q_max = ws.q;
  for (int k = 1; k <= 100; ++k) {
    ASSERT_EQ(Integrate(model, ws, 0.005 * k, state, stats), StepStatus::kOk) << "at " << ws.time_s;
    const Energy e = EnergyOf(model, ws);
    worst_drift = std::max(worst_drift, std::abs(e.Total() - e0.Total()));
    max_kinetic = std::max(max_kinetic, e.kinetic);
    q_min = q_min.cwiseMin(ws.q);
    q_max = q_max.cwiseMax(ws.q);
    for (double s : ws.bundle_strain)
      min_strain = std::min(min_strain, s), max_strain = std::max(max_strain, s);
  }
  EXPECT_NEAR(ws.time_s, 0.5, 1e-12);
  // The drift relative to the largest kinetic energy: the energy actually exchanged.
  const double relative = worst_drift / max_kinetic;
  EXPECT_LT(relative, 1e-6) << "drift " << worst_drift << " J, max kinetic " << max_kinetic << " J";
  RecordProperty("energy_drift_rel", Json(relative));
  std::printf(
      "Energy over 0.5 s (%ld steps, %ld rejected): drift %.2e J, max T %.3f J, relative %.2e\n"
      "  E0 = T %.4f + V_g %.4f + V_lig %.4f + V_Q %.4f J; bundle strain %.3f..%.3f\n"
      "  q range: %s\n",
      stats.steps, stats.rejected, worst_drift, max_kinetic, relative, e0.kinetic, e0.gravity,
      e0.ligaments, e0.quadriceps, min_strain, max_strain,
      [&] {
        std::ostringstream s;
        s.precision(3);
        for (int i = 0; i < kNq; ++i) s << "[" << q_min[i] << ", " << q_max[i] << "] ";
        return s.str();
      }()
          .c_str());
}

// The conservative knee of the test above with its turning parts active (TurningPartsModel):
// the insert and the pin spin into their stops and the ML spring pulls the femur, so T + V
// with the stops' and the spring's energies is constant. Their inertias are raised so that
// their motion carries energy the check can see: insert 2e-3 and pin 1e-3 kg m^2 about SI.
TEST(Dynamics, ConservativeSystemWithTheBearingAndPinTurningConservesEnergy) {
  Model model = TurningPartsModel(/*foot_moves=*/false);
  model.gravity_W = Eigen::Vector3d(0.0, 9.81, 0.0);
  model.bodies[kInsert].inertia_Bcm_B(1, 1) = 2e-3;
  model.bodies[kPin].inertia_Bcm_B = Inertia(1.2e-3, 1e-3, 1.1e-3, 1e-5, 0.0, 2e-5);
  model.solver.integrator = IntegratorKind::kDormandPrince45;
  model.solver.relative_tolerance = 1e-10;
  model.solver.absolute_tolerance = 1e-12;
  model.solver.absolute_tolerance_speed = 1e-10;
  model.solver.max_step_s = 1e-3;

  // Stops that push the wrong way would fling the parts off: fail here, not in a long run.
  ASSERT_LT(StopTorque(model.bearing.stop, 0.06, 0.0), 0.0) << "the bearing's stop pushes back";
  ASSERT_LT(StopTorque(model.pin.stop, 0.05, 0.0), 0.0) << "the pin's stop pushes back";
  Workspace ws(model);
  ws.u.head<kKnee>() << 0.5, -0.2, 0.1, 0.02, -0.01, 0.015, -0.3, 0.2, 0.1, 0.01, -0.02, 0.005;
  ws.u[kBearingRotation] = 3.0;
  ws.u[kPinRotation] = -4.0;
  ws.quadriceps_force_N = 100.0;
  Forward(model, ws);
  const Energy e0 = EnergyOf(model, ws);

  IntegratorState state;
  IntegratorStats stats;
  double worst_drift = 0.0, max_kinetic = e0.kinetic, max_turning = e0.turning;
  double bearing_min = ws.q[kBearingRotation], bearing_max = bearing_min;
  double pin_min = ws.q[kPinRotation], pin_max = pin_min;
  for (int k = 1; k <= 100; ++k) {
    ASSERT_EQ(Integrate(model, ws, 0.005 * k, state, stats), StepStatus::kOk) << "at " << ws.time_s;
    const Energy e = EnergyOf(model, ws);
    worst_drift = std::max(worst_drift, std::abs(e.Total() - e0.Total()));
    max_kinetic = std::max(max_kinetic, e.kinetic);
    max_turning = std::max(max_turning, e.turning);
    bearing_min = std::min(bearing_min, ws.q[kBearingRotation]);
    bearing_max = std::max(bearing_max, ws.q[kBearingRotation]);
    pin_min = std::min(pin_min, ws.q[kPinRotation]);
    pin_max = std::max(pin_max, ws.q[kPinRotation]);
  }
  // Both parts went beyond their stops on both sides: the stops' energy was exchanged.
  EXPECT_GT(bearing_max, model.bearing.stop.angle_rad);
  EXPECT_LT(bearing_min, -model.bearing.stop.angle_rad);
  EXPECT_GT(pin_max, model.pin.stop.angle_rad);
  EXPECT_LT(pin_min, -model.pin.stop.angle_rad);
  const double relative = worst_drift / max_kinetic;
  EXPECT_LT(relative, 1e-6) << "drift " << worst_drift << " J, max kinetic " << max_kinetic << " J";
  RecordProperty("energy_drift_rel", Json(relative));
  std::printf(
      "Energy with the bearing and pin turning over 0.5 s (%ld steps): drift %.2e J, max T %.3f "
      "J, relative %.2e; stops and ML spring up to %.3e J; bearing %.3f..%.3f rad, pin "
      "%.3f..%.3f rad\n",
      stats.steps, worst_drift, max_kinetic, relative, max_turning, bearing_min, bearing_max,
      pin_min, pin_max);
}

// Every integrator against a reference solution: the conservative system of the test above over
// 0.1 s from the same start, with a step cap (50 ms) far above what the error control picks, so
// that the control alone keeps the solution accurate. The reference is Dormand-Prince at
// rtol 1e-12. Each method must converge to it as its tolerance tightens: at rtol 1e-3 within
// 2e-2 rad or m on every coordinate, and at 1e-4 at least four times closer (measured: ten
// times for both). A dead error estimate (every step accepted) takes 50 ms steps whatever the
// tolerance and fails both. (Sized for the sanitizers' Debug build: ROS2 takes ~3 500 steps at
// 1e-4.)
TEST(Integrators, EveryMethodConvergesToATightReferenceWithItsTolerance) {
  auto run = [](IntegratorKind kind, double rtol, IntegratorStats& stats) {
    Model model = FullModel(/*foot_moves=*/false);
    model.gravity_W = Eigen::Vector3d(0.0, 9.81, 0.0);
    model.solver.integrator = kind;
    model.solver.relative_tolerance = rtol;
    model.solver.absolute_tolerance = 1e-2 * rtol;
    model.solver.absolute_tolerance_speed = rtol;
    model.solver.max_step_s = 0.05;
    Workspace ws(model);
    ws.u.head<kKnee>() << 0.5, -0.2, 0.1, 0.02, -0.01, 0.015, -0.3, 0.2, 0.1, 0.01, -0.02, 0.005;
    ws.quadriceps_force_N = 100.0;
    Forward(model, ws);
    IntegratorState state;
    for (int k = 1; k <= 10; ++k) {
      EXPECT_EQ(Integrate(model, ws, 0.01 * k, state, stats), StepStatus::kOk);
    }
    return ws.q;
  };
  IntegratorStats reference_stats;
  const VectorQ reference = run(IntegratorKind::kDormandPrince45, 1e-12, reference_stats);
  for (IntegratorKind kind : {IntegratorKind::kDormandPrince45, IntegratorKind::kRosenbrock2}) {
    double error[2];
    for (int i = 0; i < 2; ++i) {
      IntegratorStats stats;
      const double rtol = i == 0 ? 1e-3 : 1e-4;
      error[i] = (run(kind, rtol, stats) - reference).cwiseAbs().maxCoeff();
      std::printf("integrator %d at rtol %.0e: max error %.3e after %ld steps (%ld rejected)\n",
                  static_cast<int>(kind), rtol, error[i], stats.steps, stats.rejected);
    }
    EXPECT_LT(error[0], 2e-2) << static_cast<int>(kind);
    EXPECT_LT(error[1], 0.25 * error[0]) << static_cast<int>(kind);
  }
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& A) {
  return 0.5 * Eigen::Vector3d(A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1));
}

// Pose of every body at q as Eigen quantities.
struct Poses {
  std::array<Eigen::Matrix3d, kNumBodies> R;
  std::array<Eigen::Vector3d, kNumBodies> p;
};
Poses PosesAt(const Model& model, const VectorQ& q) {
  std::array<Mat3<double>, kNumBodies> R;
  std::array<Vec3<double>, kNumBodies> p;
  BodyPoses<double>(model, q.data(), 0.0, R, p);
  Poses out;
  for (int b = 0; b < kNumBodies; ++b) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) out.R[b](i, j) = R[b].m[i][j];
    }
    out.p[b] = Eigen::Vector3d(p[b].x, p[b].y, p[b].z);
  }
  return out;
}

TEST(Kinematics, JacobiansMatchFiniteDifferencesOfPoses) {
  for (const Model& model : KneeModels(/*foot_moves=*/true)) {
    Workspace ws(model);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    double worst = 0.0;
    for (int trial = 0; trial < 5; ++trial) {
      for (int i = 0; i < kNq; ++i) {
        const bool moves = model.active[i];
        ws.q[i] = model.q_initial[i] + (moves ? (i == kKneeFlexion ? 0.6 : 0.2) * unit(rng) : 0.0);
        ws.u[i] = moves ? unit(rng) : 0.0;
      }
      ComputeKinematics(model, ws);
      const double h = 1e-6;
      for (int i = 0; i < kNq; ++i) {
        if (!model.active[i]) continue;  // held: its column is not used
        VectorQ qp = ws.q, qm = ws.q;
        qp[i] += h;
        qm[i] -= h;
        const Poses P = PosesAt(model, qp), Q = PosesAt(model, qm);
        for (int b = 0; b < kNumBodies; ++b) {
          const BodyKinematics& k = ws.body[b];
          const Eigen::Vector3d& c = model.bodies[b].p_BoBcm_B;
          const Eigen::Vector3d w = Vee((P.R[b] - Q.R[b]) / (2 * h) * k.R_WB.transpose());
          const Eigen::Vector3d v_o = (P.p[b] - Q.p[b]) / (2 * h);
          const Eigen::Vector3d v_cm = (P.p[b] + P.R[b] * c - Q.p[b] - Q.R[b] * c) / (2 * h);
          // Errors against the scale of 1 rad/rad and the hip's 0.4 m lever.
          worst = std::max({worst, (k.J_w.col(i) - w).norm(), (k.J_o.col(i) - v_o).norm() / 0.4,
                            (k.J_cm.col(i) - v_cm).norm() / 0.4});
        }
      }
      // The velocities of the motion pass are the Jacobians times u.
      for (int b = 0; b < kNumBodies; ++b) {
        const BodyKinematics& k = ws.body[b];
        EXPECT_LT((k.J_w * ws.u - k.w_WB_W).norm(), 1e-12) << BodyName(b);
        EXPECT_LT((k.J_o * ws.u - k.v_WBo_W).norm(), 1e-12) << BodyName(b);
        EXPECT_LT((k.J_cm * ws.u - k.v_WBcm_W).norm(), 1e-12) << BodyName(b);
      }
    }
    EXPECT_LT(worst, 1e-8);
    RecordProperty(model.active[kBearingRotation] ? "worst_jacobian_error turning parts active"
                                                  : "worst_jacobian_error held",
                   Json(worst));
    std::printf("Jacobians vs central differences of poses: %.2e\n", worst);
  }
}

TEST(Kinematics, BiasAccelerationsMatchFiniteDifferencesOfVelocities) {
  // Along q(s) = q + u s with u fixed (zero generalised acceleration) the accelerations are
  // the bias terms: d/ds of the velocities at (q + u s, u).
  for (const Model& model : KneeModels(/*foot_moves=*/true)) {
    Workspace ws(model), wp(model), wm(model);
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    double worst = 0.0;
    for (int trial = 0; trial < 5; ++trial) {
      for (int i = 0; i < kNq; ++i) {
        const bool moves = model.active[i];
        ws.q[i] = model.q_initial[i] + (moves ? (i == kKneeFlexion ? 0.6 : 0.2) * unit(rng) : 0.0);
        ws.u[i] = moves ? (i % 6 < 3 ? 2.0 : 0.2) * unit(rng) : 0.0;
      }
      const double h = 1e-6;
      wp.u = wm.u = ws.u;
      wp.q = ws.q + h * ws.u;
      wm.q = ws.q - h * ws.u;
      ComputeKinematics(model, ws);
      ComputeKinematics(model, wp);
      ComputeKinematics(model, wm);
      for (int b = 0; b < kNumBodies; ++b) {
        const BodyKinematics &k = ws.body[b], &p = wp.body[b], &m = wm.body[b];
        const Eigen::Vector3d alpha = (p.w_WB_W - m.w_WB_W) / (2 * h);
        const Eigen::Vector3d a_o = (p.v_WBo_W - m.v_WBo_W) / (2 * h);
        const Eigen::Vector3d a_cm = (p.v_WBcm_W - m.v_WBcm_W) / (2 * h);
        const double scale = 1.0 + alpha.norm() + a_cm.norm() + a_o.norm();
        const double e = std::max({(k.alpha_bias_W - alpha).norm(), (k.a_bias_Bo_W - a_o).norm(),
                                   (k.a_bias_Bcm_W - a_cm).norm()}) /
                         scale;
        EXPECT_LT(e, 1e-6) << BodyName(b) << " trial " << trial;
        worst = std::max(worst, e);
      }
    }
    RecordProperty(model.active[kBearingRotation] ? "worst_bias_error_rel turning parts active"
                                                  : "worst_bias_error_rel held",
                   Json(worst));
    std::printf("Bias accelerations vs central differences of velocities: %.2e\n", worst);
  }
}

}  // namespace
}  // namespace genu
