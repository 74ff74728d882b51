// The default model: placement at zero femur and patella height, slack lengths from the
// reference-pose strains, settling to the spec's residuals, and the reactions at equilibrium.
#include "model/model_builder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "engine/forward.h"
#include "engine/kinematics.h"
#include "engine/settle.h"
#include "model/balance.h"
#include "model/config.h"

namespace genu {
namespace {

const Model& DefaultModel() {
  static const Model m = BuildModel(Config::Defaults());
  return m;
}

// The message of the ConfigError that building from `c` throws; a failure (with `why`) when it
// builds.
std::string BuildError(const Config& c, const char* why) {
  try {
    BuildModel(c);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << why;
  return "";
}

TEST(ModelBuilder, ZeroHeightPlacementPutsEveryArticulationJustInContact) {
  const Model& m = DefaultModel();
  ASSERT_EQ(m.contacts.size(), 3u);
  for (const ContactPair& pair : m.contacts) {
    EXPECT_NEAR(DeepestPoint(m, pair, m.q_initial), 0.0, 1e-6) << pair.name;
  }
  // Both condyles touch: the femur is placed on the insert with equal heights.
  EXPECT_NEAR(m.q_initial[kKneeFlexion], 0.0, 1e-12);
}

// The wiring of the contact law and the body weight from the configuration, by hand from the
// embedded defaults (data/implants/pcr.toml, data/subjects): UHMWPE E = 463 MPa, nu = 0.46, a
// 10 mm insert and a 9 mm button give K = E (1 - nu) / ((1 + nu)(1 - 2 nu) h); the reference
// subject's 79.5 kg weighs 79.5 x 9.81 N (MODEL.md's body weight, the unit of every *_bw).
TEST(ModelBuilder, ContactModulusAndBodyWeightComeFromTheConfigurationByHand) {
  const Model& m = DefaultModel();
  const double E = 463e6, nu = 0.46;
  const double per_thickness = E * (1 - nu) / ((1 + nu) * (1 - 2 * nu));  // N/m^2
  ASSERT_EQ(m.contacts.size(), 3u);
  EXPECT_NEAR(m.contacts[0].material.foundation_modulus_N_per_m3, per_thickness / 0.010, 1e3);
  EXPECT_NEAR(m.contacts[1].material.foundation_modulus_N_per_m3, per_thickness / 0.010, 1e3);
  EXPECT_NEAR(m.contacts[2].material.foundation_modulus_N_per_m3, per_thickness / 0.009, 1e3);
  EXPECT_NEAR(m.body_weight_N, 79.5 * 9.81, 1e-9);
  EXPECT_EQ(m.contacts[0].material.friction_coefficient, 0.0);  // frictionless by default
}

// The family's soft-tissue rule is the implant's data (implant.retained_ligaments) over each
// bundle's structure (subject.ligaments.*.ligament), not a name: the PCR resects the reference
// subject's two ACL bundles and keeps the other eleven; keeping the ACL brings them back, and
// resecting the PCL drops its two bundles whatever they are called.
TEST(ModelBuilder, TheImplantFamilyKeepsTheLigamentsItsDataRetains) {
  auto names = [](const Model& m) {
    std::vector<std::string> out;
    for (const LigamentBundle& b : m.ligaments) out.push_back(b.name);
    return out;
  };
  auto has = [](const std::vector<std::string>& v, const std::string& n) {
    return std::find(v.begin(), v.end(), n) != v.end();
  };
  const std::vector<std::string> pcr = names(DefaultModel());
  EXPECT_EQ(pcr.size(), 11u);
  EXPECT_FALSE(has(pcr, "acl_am"));
  EXPECT_FALSE(has(pcr, "acl_pl"));
  EXPECT_TRUE(has(pcr, "pcl_al"));
  Config keep = Config::Defaults();
  keep.Set("implant.type=\"bcr\"");  // the bicruciate-retaining family keeps the ACL
  const std::vector<std::string> bcr = names(BuildModel(keep));
  EXPECT_EQ(bcr.size(), 13u);
  EXPECT_TRUE(has(bcr, "acl_am"));
  EXPECT_TRUE(has(bcr, "acl_pl"));
  Config ps = Config::Defaults();
  ps.Set("implant.retained_ligaments.pcl=false");
  ps.Set("subject.ligaments.lcl.ligament=\"pcl\"");  // a structure, not a name, decides
  const std::vector<std::string> without_pcl = names(BuildModel(ps));
  EXPECT_EQ(without_pcl.size(), 8u);
  EXPECT_FALSE(has(without_pcl, "pcl_al"));
  EXPECT_FALSE(has(without_pcl, "pcl_pm"));
  EXPECT_FALSE(has(without_pcl, "lcl"));
  for (const LigamentBundle& b : DefaultModel().ligaments) {
    EXPECT_EQ(b.structure == LigamentStructure::kPatellar, b.name.rfind("patellar_", 0) == 0)
        << b.name;
  }
}

// A family's resected structure is part of its data ([fixed] on its line): a configuration
// that keeps it is refused, naming the key, the value, the file that fixes it and why.
TEST(ModelBuilder, KeepingALigamentTheFamilyResectsIsRefused) {
  Config pcr = Config::Defaults();
  pcr.Set("implant.retained_ligaments.acl=true");
  std::string what = BuildError(pcr, "built a PCR keeping the ACL");
  EXPECT_NE(what.find("implant.retained_ligaments.acl = true: fixed at false by "
                      "data/implants/pcr.toml (a cruciate-retaining knee resects the ACL)"),
            std::string::npos)
      << what;
  Config ps = Config::Defaults();
  ps.Set("implant.type=\"ps\"");
  ps.Set("implant.retained_ligaments.pcl=true");
  what = BuildError(ps, "built a PS keeping the PCL");
  EXPECT_NE(what.find("implant.retained_ligaments.pcl = true: fixed at false by "
                      "data/implants/ps.toml"),
            std::string::npos)
      << what;
  // The medial pivot's PCL is a switch; a PS keeps the ACL resected through its base, the PCR.
  Config mp = Config::Defaults();
  mp.Set("implant.type=\"medial_pivot\"");
  mp.Set("implant.retained_ligaments.pcl=true");
  EXPECT_NO_THROW(BuildModel(mp));
  ps = Config::Defaults();
  ps.Set("implant.type=\"ps\"");
  ps.Set("implant.retained_ligaments.acl=true");
  EXPECT_NE(BuildError(ps, "built a PS keeping the ACL").find("data/implants/pcr.toml"),
            std::string::npos);
}

TEST(ModelBuilder, AnUnknownLigamentStructureIsNamedWithTheChoices) {
  Config c = Config::Defaults();
  c.Set("subject.ligaments.lcl.ligament=\"LCL\"");
  const std::string what = BuildError(c, "built with an unknown structure");
  EXPECT_NE(what.find("subject.ligaments.lcl.ligament = 'LCL'"), std::string::npos) << what;
  EXPECT_NE(what.find("\"acl\", \"pcl\", \"mcl\", \"lcl\", \"patellar\" or \"other\""),
            std::string::npos)
      << what;
}

TEST(ModelBuilder, SlackLengthsReproduceTheReferencePoseStrains) {
  const Config c = Config::Defaults();
  const Model& m = DefaultModel();
  EXPECT_EQ(m.q_reference, m.q_initial);  // source = "placed"
  Workspace ws(m);
  ws.q = m.q_initial;
  ComputeKinematics(m, ws);
  for (const LigamentBundle& lig : m.ligaments) {
    const double length = (PointPosition(ws, lig.insertion) - PointPosition(ws, lig.origin)).norm();
    const double strain = c.Number("subject.ligaments." + lig.name + ".reference_pose_strain");
    EXPECT_NEAR((length - lig.law.slack_length_m) / lig.law.slack_length_m, strain, 1e-12)
        << lig.name;
  }
}

TEST(ModelBuilder, GivenReferencePoseSetsTheSlackLengthsThere) {
  Config c = Config::Defaults();
  c.Set("subject.reference_pose.source=\"given\"");
  c.Set("subject.reference_pose.knee_angles_deg=[20.0, -2.0, 3.0]");
  c.Set("subject.reference_pose.knee_translation_mm=[-3.0, 30.0, 1.0]");
  c.Set("subject.reference_pose.pf_angles_deg=[10.0, 1.0, -2.0]");
  c.Set("subject.reference_pose.pf_translation_mm=[38.0, 5.0, 0.5]");
  const Model m = BuildModel(c);
  EXPECT_NEAR(m.q_reference[kKneeFlexion], 20.0 * M_PI / 180.0, 1e-15);
  EXPECT_NEAR(m.q_reference[kKneeTy], 0.030, 1e-15);
  EXPECT_NEAR(m.q_reference[kPfSpin], -2.0 * M_PI / 180.0, 1e-15);
  EXPECT_NEAR(m.q_reference[kPfTx], 0.038, 1e-15);
  // The strains hold at the given pose, not at the placed initial pose.
  Workspace ws(m);
  ws.q = m.q_reference;
  ComputeKinematics(m, ws);
  for (const LigamentBundle& lig : m.ligaments) {
    const double length = (PointPosition(ws, lig.insertion) - PointPosition(ws, lig.origin)).norm();
    const double strain = c.Number("subject.ligaments." + lig.name + ".reference_pose_strain");
    EXPECT_NEAR((length - lig.law.slack_length_m) / lig.law.slack_length_m, strain, 1e-12)
        << lig.name;
  }
  EXPECT_GT((m.q_reference - m.q_initial).norm(), 0.1);
}

TEST(ModelBuilder, UnknownReferencePoseSourceNamesTheValidOnes) {
  Config c = Config::Defaults();
  c.Set("subject.reference_pose.source=\"default\"");
  try {
    BuildModel(c);
    FAIL() << "accepted an unknown source";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("subject.reference_pose.source = 'default'"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("placed, given"), std::string::npos) << e.what();
  }
}

TEST(ModelBuilder, PcrImplantHasNoAcl) {
  for (const LigamentBundle& lig : DefaultModel().ligaments) {
    EXPECT_NE(lig.name.rfind("acl", 0), 0u) << lig.name;
  }
  EXPECT_EQ(DefaultModel().ligaments.size(), 11u);  // PCL x2, MCL x3, LCL, LPFL, MPFL, MPML, PL x2
}

// Mean length (m) of the patellar-ligament bundles at q.
double PatellarLigamentLength(const Model& m, const VectorQ& q) {
  Workspace ws(m);
  ws.q = q;
  ComputeKinematics(m, ws);
  double sum = 0.0;
  int n = 0;
  for (const LigamentBundle& lig : m.ligaments) {
    if (lig.name.rfind("patellar_", 0) != 0) continue;
    sum += (PointPosition(ws, lig.insertion) - PointPosition(ws, lig.origin)).norm();
    ++n;
  }
  EXPECT_EQ(n, 2);
  return sum / n;
}

const Model& BendFrom90() {
  static const Model m = [] {
    Config c = Config::Defaults();
    c.Set("activity.start_flexion_deg=90");
    return BuildModel(c);
  }();
  return m;
}

TEST(ModelBuilder, AFlexedStartKeepsTheSlackLengthsOfFullExtension) {
  const Model& m = BendFrom90();
  EXPECT_NEAR(m.q_initial[kKneeFlexion], 90.0 * M_PI / 180.0, 1e-12);
  // source = "placed": the placement at full extension, whatever the activity's start.
  EXPECT_EQ(m.q_reference, m.q_extension);
  EXPECT_EQ(m.q_extension, DefaultModel().q_initial);
  for (size_t i = 0; i < m.ligaments.size(); ++i) {
    EXPECT_DOUBLE_EQ(m.ligaments[i].law.slack_length_m,
                     DefaultModel().ligaments[i].law.slack_length_m)
        << m.ligaments[i].name;
  }
}

TEST(ModelBuilder, TheGroovePlacementCarriesThePatellaAtItsLigamentLength) {
  const Model& m = BendFrom90();
  // The extension pose of the patella on a femur flexed by 90 deg stretches the patellar
  // ligament by 56 mm. Carried along the groove, the dome just touches the trochlea and the
  // ligament comes within 2 mm of its length at full extension (the closest the patella's
  // orbit about the trochlear axis gets within the knee's 90 deg: 1.7 mm, at -88 deg).
  const double extension = PatellarLigamentLength(m, m.q_extension);
  EXPECT_GT(PatellarLigamentLength(m, m.q_initial), extension + 0.05);
  EXPECT_NEAR(PatellarLigamentLength(m, m.q_initial_on_groove), extension, 2e-3);
  EXPECT_NEAR(DeepestPoint(m, m.contacts[2], m.q_initial_on_groove), 0.0, 1e-6);
  EXPECT_LT(m.q_initial_on_groove[kPfFlexion], -30.0 * M_PI / 180.0);
  EXPECT_GE(m.q_initial_on_groove[kPfFlexion], -90.0 * M_PI / 180.0);
  // At full extension there is only one placement.
  EXPECT_EQ(DefaultModel().q_initial_on_groove, DefaultModel().q_initial);
}

// Settles m from its initial pose and checks MODEL.md §8's residuals with the flexion held.
SettleResult ExpectSettled(const Model& m, Workspace& ws) {
  const SettleResult r = Settle(m, ws);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_LT(r.max_force_residual_N, 5.0) << r.message;
  EXPECT_LT(r.max_moment_residual_N_m, 0.5) << r.message;
  EXPECT_EQ(ws.q[kKneeFlexion], m.q_initial[kKneeFlexion]);  // flexion held
  return r;
}

// activity.trunk (model/balance.h): the default bend balances the centre of mass over the
// midfoot with a trunk fitted at build time, behind it only where the weights would otherwise
// extend the knee; "prescribed" keeps the configured polynomial.
TEST(ModelBuilder, BalancedTrunkKeepsTheCentreOfMassOverTheMidfoot) {
  static const Model m = [] {
    Config c = Config::Defaults();
    c.Set("activity.trunk=\"balanced\"");
    return BuildModel(c);
  }();
  for (double flexion = -5.0; flexion <= 125.0; flexion += 2.5) {
    VectorQ q = m.q_initial;
    q[kKneeFlexion] = flexion * M_PI / 180.0;
    // The target: the midfoot, or the knee's neutral point where that lies behind it (a smooth
    // minimum of width 10 mm).
    const double neutral = KneeNeutralCentreOfMass(m, q);
    const double target = 0.5 * (neutral - std::hypot(neutral, 0.01));
    const double solved = SolveBalancedTrunk(m, q, target).trunk_deg;
    EXPECT_NEAR(m.motion.trunk_flexion_deg(flexion), solved, 0.25) << flexion << " deg";
    EXPECT_NEAR(CentreOfMassAheadOfMidfoot(m, q), target, 1e-3) << flexion << " deg";
    EXPECT_LE(CentreOfMassAheadOfMidfoot(m, q), neutral + 1e-3) << flexion << " deg";
    if (flexion >= 30.0) {
      EXPECT_NEAR(CentreOfMassAheadOfMidfoot(m, q), 0.0, 3e-3) << flexion << " deg";
    }
  }
  // The trunk flexes forward with the knee.
  EXPECT_GT(m.motion.trunk_flexion_deg(60.0), m.motion.trunk_flexion_deg(30.0));
  EXPECT_GT(m.motion.trunk_flexion_deg(30.0), m.motion.trunk_flexion_deg(0.0));
}

TEST(ModelBuilder, PrescribedTrunkIsThePolynomial) {
  Config c = Config::Defaults();
  c.Set("activity.trunk=\"prescribed\"");
  c.Set("activity.trunk_flexion_poly_deg=[1.5, 0.3, -1e-4]");
  const Model m = BuildModel(c);
  EXPECT_EQ(m.motion.trunk_flexion_deg.c, (std::vector<double>{1.5, 0.3, -1e-4}));
}

TEST(ModelBuilder, UnknownTrunkIsRefusedWithTheValidValues) {
  Config c = Config::Defaults();
  c.Set("activity.trunk=\"upright\"");
  const std::string what = BuildError(c, "accepted an unknown trunk");
  EXPECT_NE(what.find("activity.trunk = 'upright'"), std::string::npos) << what;
  EXPECT_NE(what.find("\"prescribed\""), std::string::npos) << what;
  EXPECT_NE(what.find("\"balanced\""), std::string::npos) << what;
}

TEST(ModelBuilder, UnreachableBalanceNamesTheKey) {
  // An upper body with its centre of mass 50 mm above the hip cannot balance a deep bend.
  Config c = Config::Defaults();
  c.Set("activity.trunk=\"balanced\"");
  c.Set("subject.segments.pelvis.com_mm=[0.0, 50.0, -94.4]");
  const std::string what = BuildError(c, "balanced an unreachable bend");
  EXPECT_NE(what.find("activity.trunk = 'balanced'"), std::string::npos) << what;
  EXPECT_NE(what.find("deg of knee flexion"), std::string::npos) << what;
}

// A generalised force against central differences of a work function (J) about q: qfrc_j =
// sign d work / dq_j within rel max(1, |expected|), with the step h in rad or m, on the
// model's active coordinates (a held one has no generalised force).
void ExpectIsTheGradientOf(const Model& m, const VectorQ& qfrc, double sign,
                           const std::function<double(const VectorQ&)>& work, const VectorQ& q,
                           double h, double rel) {
  for (int j = 0; j < kNq; ++j) {
    if (!m.active[j]) {
      EXPECT_EQ(qfrc[j], 0.0) << CoordinateName(j) << " is held";
      continue;
    }
    VectorQ plus = q, minus = q;
    plus[j] += h;
    minus[j] -= h;
    const double expected = sign * (work(plus) - work(minus)) / (2.0 * h);
    EXPECT_NEAR(qfrc[j], expected, rel * std::max(1.0, std::abs(expected))) << CoordinateName(j);
  }
}

TEST(Muscles, GeneralisedForcesAreMinusTheGradientOfThePathLengths) {
  // Virtual work in the whole model: at fixed fibre forces F_i the muscles' generalised force
  // on every coordinate is -sum_i F_i dL_i/dq, with L_i the recorded path lengths (over the
  // wrap cylinder, and through the trunk and tibia that the prescribed motion ties to knee
  // flexion). At 90 deg with the patella on the groove the extensors wrap.
  const Model& m = BendFrom90();
  Workspace ws(m);
  ws.q = m.q_initial_on_groove;
  ws.u.setZero();
  ws.quadriceps_force_N = 1000.0;
  Forward(m, ws);
  const std::vector<double> force = ws.fibre_force_N;
  double wrapped = 0.0;
  for (double a : ws.fibre_wrap_angle_rad) wrapped = std::max(wrapped, a);
  ASSERT_GT(wrapped, 0.1);
  auto work = [&](const VectorQ& q) {
    Workspace w(m);
    w.q = q;
    w.u.setZero();
    w.quadriceps_force_N = ws.quadriceps_force_N;
    ComputeKinematics(m, w);
    ComputeMuscles(m, w);
    double sum = 0.0;
    for (size_t i = 0; i < force.size(); ++i) sum += force[i] * w.fibre_length_m[i];
    return sum;  // J, for lengths in m
  };
  // The fibres pull: their generalised force is minus the gradient of the work of shortening.
  ExpectIsTheGradientOf(m, ws.qfrc[kMuscleForce], -1.0, work, ws.q, 1e-6, 1e-5);
}

// Virtual work for the contact, in the whole model: with every cloud point's force frozen at
// the settled 90 deg state (both condyles and the patella on the groove), the contact's
// generalised force on each coordinate is sum_i F_i . d(p_i in B)/dq, p_i the cloud point's
// position in the surface body's frame (the virtual displacement of C's point relative to the
// coincident point of B). The forces are rebuilt here from the surface alone: magnitude
// A_i K (P(u, v) - h), along the chart's outward normal, the kernel's per-point forces only
// telling which points are inside the hull. What this checks is everything after the law:
// the frames (R_BS, the cloud's pose in B), the moment about B's origin, the moment's transfer
// to C's origin, the signs on both bodies, and the projection through the prescribed tibia.
TEST(Contacts, GeneralisedForcesAreTheVirtualWorkOfThePointForces) {
  const Model& m = BendFrom90();
  Workspace ws(m);
  ExpectSettled(m, ws);
  ws.u.setZero();
  Forward(m, ws);
  struct Frozen {
    size_t pair;
    Eigen::Vector3d p_C, F_B;  // the point in C (m), its force on C in B (N)
  };
  std::vector<Frozen> frozen;
  double total = 0.0;
  for (size_t k = 0; k < m.contacts.size(); ++k) {
    const ContactPair& pair = m.contacts[k];
    const BodyKinematics& kb = ws.body[pair.surface_body];
    const BodyKinematics& kc = ws.body[pair.cloud_body];
    const ContactScratch& s = ws.contact_scratch[k];
    int in_contact = 0;
    for (int b = 0; b < pair.cloud.num_blocks(); ++b) {
      if (!s.block_evaluated[b]) continue;
      for (int i = pair.cloud.block_begin[b]; i < pair.cloud.block_begin[b + 1]; ++i) {
        if (!(s.force_N[i] > 0.0)) continue;
        const Eigen::Vector3d p_C(pair.cloud.x[i], pair.cloud.y[i], pair.cloud.z[i]);
        const Eigen::Vector3d p_B =
            kb.R_WB.transpose() * (kc.R_WB * p_C + kc.p_WoBo_W - kb.p_WoBo_W);
        const Eigen::Vector3d p_S = pair.surface.R_BS.transpose() * (p_B - pair.surface.p_BoSo_B);
        const Eigen::Vector3d chart = pair.surface.Chart_S(p_S);
        const double depth = pair.surface.Height(chart[0], chart[1]) - chart[2];
        const double f = pair.cloud.area[i] * pair.material.foundation_modulus_N_per_m3 * depth;
        EXPECT_NEAR(s.force_N[i], f, 1e-9 * std::max(1.0, f)) << pair.name << " point " << i;
        const Eigen::Vector3d n_B = pair.surface.R_BS * pair.surface.Normal_S(chart[0], chart[1]);
        frozen.push_back({k, p_C, f * n_B.normalized()});
        total += f;
        ++in_contact;
      }
    }
    EXPECT_GT(in_contact, 10) << pair.name;  // every articulation carries load
  }
  ASSERT_GT(total, 1000.0);  // N: the deep bend's settled contact
  auto work = [&](const VectorQ& q) {
    Workspace w(m);
    w.q = q;
    w.u.setZero();
    ComputeKinematics(m, w);
    double sum = 0.0;
    for (const Frozen& pf : frozen) {
      const ContactPair& pair = m.contacts[pf.pair];
      const BodyKinematics& kb = w.body[pair.surface_body];
      const BodyKinematics& kc = w.body[pair.cloud_body];
      const Eigen::Vector3d p_B =
          kb.R_WB.transpose() * (kc.R_WB * pf.p_C + kc.p_WoBo_W - kb.p_WoBo_W);
      sum += pf.F_B.dot(p_B);
    }
    return sum;  // J
  };
  // h = 1e-7 rad or m: the contact's depths are ~0.1 mm.
  ExpectIsTheGradientOf(m, ws.qfrc[kContactForce], 1.0, work, ws.q, 1e-7, 1e-6);
}

TEST(Settle, SettlesABendThatStartsAt90Degrees) {
  // From the zero-height placement at 90 deg the joint search alone stops short of the
  // residuals (the quadriceps starts unloaded); the second search reaches them.
  const Model& m = BendFrom90();
  Workspace ws(m);
  ExpectSettled(m, ws);
  EXPECT_GT(ws.quadriceps_force_N, 1000.0);
}

// The settled state, evaluated afresh in a new workspace by the equations of motion, has every
// generalised force within MODEL.md §8's 5 N and 0.5 N m (flexion included: the settled F_Q
// holds it). This checks the equilibrium itself, not settle's own bookkeeping: a settle that
// stopped early or reported the residuals of another state fails here.
TEST(Settle, TheSettledStateIsInEquilibriumWhenEvaluatedAfresh) {
  const Model& m = DefaultModel();
  Workspace ws(m);
  ASSERT_TRUE(ExpectSettled(m, ws).converged);
  EXPECT_GT(ws.quadriceps_force_N, 0.0);
  Workspace fresh(m);
  fresh.q = ws.q;
  fresh.u.setZero();
  fresh.time_s = 0.0;
  fresh.quadriceps_force_N = ws.quadriceps_force_N;
  Forward(m, fresh);
  const VectorQ r = fresh.qfrc_applied - fresh.qfrc_bias;
  for (int i = 0; i < kNq; ++i) {
    const bool rotation = i <= kKneeRotation || (i >= kPfFlexion && i <= kPfSpin);
    EXPECT_LT(std::abs(r[i]), rotation ? 0.5 : 5.0) << CoordinateName(i);
  }
}

// The fixed-bearing hinge has no ligament about its femur: the femur floats in the clearances
// of its slot and of its box's walls, and the pin body turns freely in the tray, so that the
// Jacobian of the residuals is singular there and a Newton step is either unbounded or turned
// back by the wall it meets. Both Newton searches stop short (89 N, 6 N m); the spec's
// reference method (each unknown stepped by its residual's sign) reaches the tolerances, and the
// state is an equilibrium when evaluated afresh, the pin body's rotation included.
TEST(Settle, SettlesTheFixedBearingHingeByTheResidualsSigns) {
  Config c = Config::Defaults();
  c.Set("implant.type=\"fixed_hinge\"");
  const Model m = BuildModel(c);
  Workspace ws(m);
  const SettleResult r = ExpectSettled(m, ws);
  EXPECT_TRUE(r.by_sign) << r.message;
  EXPECT_TRUE(r.patella_plausible) << r.message;
  Workspace fresh(m);
  fresh.q = ws.q;
  fresh.u.setZero();
  fresh.quadriceps_force_N = ws.quadriceps_force_N;
  Forward(m, fresh);
  const VectorQ residual = fresh.qfrc_applied - fresh.qfrc_bias;
  for (int i = 0; i < kNq; ++i) {
    if (!m.active[i]) continue;
    const bool translation = (i >= kKneeTx && i <= kKneeTz) || (i >= kPfTx && i <= kPfTz);
    EXPECT_LT(std::abs(residual[i]), translation ? 5.0 : 0.5) << CoordinateName(i);
  }
}

// A state whose residuals are not finite (here a bundle whose ends coincide, so that its
// direction is 0/0) is not settled, and its residuals read NaN rather than the largest finite
// ones: std::max would drop a NaN and report a degenerate state as 0 N, 0 N m.
TEST(Settle, ANonFiniteResidualIsReportedAsNaNAndNotSettled) {
  Config c = Config::Defaults();
  c.MergeToml(
      "[subject.ligaments.lcl]\ninsertion_body = \"femur\"\n"
      "insertion_mm = [-2.0, 3.3, 39.5]\n",  // its origin
      "test", false);
  const Model m = BuildModel(c);
  Workspace ws(m);
  const SettleResult r = Settle(m, ws);
  EXPECT_FALSE(r.converged) << r.message;
  EXPECT_TRUE(std::isnan(r.max_force_residual_N) || std::isnan(r.max_moment_residual_N_m))
      << r.message;
}

}  // namespace
}  // namespace genu

namespace genu {
namespace {

TEST(SharedParts, PlacementVariantsShareOneImplantGeometryAndBuildTheSameModel) {
  SharedParts shared;
  Config a = Config::Defaults(), b = Config::Defaults(), c = Config::Defaults();
  b.Set("implant.placement.tibial_slope_deg=3");
  c.Set("implant.femur.distal_radius_mm=42");
  const Model ma = BuildModel(a, &shared);
  const Model mb = BuildModel(b, &shared);
  EXPECT_EQ(shared.builds(), 1u);
  const Model mc = BuildModel(c, &shared);
  EXPECT_EQ(shared.builds(), 2u);
  // The shared geometry gives exactly the model an unshared build gives.
  const Model mb_alone = BuildModel(b);
  ASSERT_EQ(mb.contacts.size(), mb_alone.contacts.size());
  for (size_t i = 0; i < mb.contacts.size(); ++i) {
    EXPECT_EQ(mb.contacts[i].cloud.x, mb_alone.contacts[i].cloud.x);
    EXPECT_EQ(mb.contacts[i].cloud.y, mb_alone.contacts[i].cloud.y);
  }
  EXPECT_EQ(mb.q_initial, mb_alone.q_initial);
  EXPECT_NE(ma.R_TI, mb.R_TI);
  EXPECT_NE(ma.contacts[0].cloud.y, mc.contacts[0].cloud.y);
}

TEST(SharedParts, TheGeometryKeyHoldsTheFileThatSetARelativePath) {
  Config a = Config::Defaults(), b = Config::Defaults();
  a.MergeToml("[implant]\ntype = \"pcr\"\n", "one/knee.toml", false);
  b.MergeToml("[implant]\ntype = \"pcr\"\n", "two/knee.toml", false);
  EXPECT_NE(SharedParts::ImplantGeometryKey(a), SharedParts::ImplantGeometryKey(b));
  Config c = Config::Defaults();
  c.Set("implant.placement.tibial_slope_deg=2");
  EXPECT_EQ(SharedParts::ImplantGeometryKey(c),
            SharedParts::ImplantGeometryKey(Config::Defaults()));
}

}  // namespace
}  // namespace genu
