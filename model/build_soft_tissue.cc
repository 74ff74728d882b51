#include "model/build_steps.h"

#include "engine/kinematics.h"

namespace genu {
namespace build {
namespace {

// subject.ligaments.*.ligament: the structure a bundle belongs to.
LigamentStructure ParseStructure(const Config& c, const std::string& path) {
  const std::string s = c.String(path);
  if (s == "acl") return LigamentStructure::kAcl;
  if (s == "pcl") return LigamentStructure::kPcl;
  if (s == "mcl") return LigamentStructure::kMcl;
  if (s == "lcl") return LigamentStructure::kLcl;
  if (s == "patellar") return LigamentStructure::kPatellar;
  if (s == "other") return LigamentStructure::kOther;
  c.Problem(path, "must be \"acl\", \"pcl\", \"mcl\", \"lcl\", \"patellar\" or \"other\"");
  return LigamentStructure::kOther;
}

// The implant family's soft-tissue rule (MODEL.md §6), as the implant's data: whether it keeps
// each cruciate and collateral (implant.retained_ligaments). No family resects the others.
bool Retained(const Config& c, LigamentStructure s) {
  switch (s) {
    case LigamentStructure::kAcl:
      return c.Bool("implant.retained_ligaments.acl");
    case LigamentStructure::kPcl:
      return c.Bool("implant.retained_ligaments.pcl");
    case LigamentStructure::kMcl:
      return c.Bool("implant.retained_ligaments.mcl");
    case LigamentStructure::kLcl:
      return c.Bool("implant.retained_ligaments.lcl");
    case LigamentStructure::kPatellar:
    case LigamentStructure::kOther:
      return true;
  }
  return true;
}

// An implant from meshes keeps its family's rule: the family's template fixes what it resects.
void CheckMeshFamilyRule(const Config& c) {
  if (c.String("implant.type") != "mesh") return;
  const std::string family = c.String("implant.family");
  for (const char* s : {"acl", "pcl", "mcl", "lcl"}) {
    const std::string path = std::string("implant.retained_ligaments.") + s;
    c.CheckFixed(path, Config::TemplateFileOf(path, family),
                 " for implant.family = \"" + family + "\"");
  }
}

}  // namespace

void ReadSoftTissue(const Config& c, Model& m) {
  CheckMeshFamilyRule(c);
  for (const std::string& name : c.Children("subject.ligaments")) {
    const std::string p = "subject.ligaments." + name;
    const LigamentStructure structure = ParseStructure(c, p + ".ligament");
    if (!Retained(c, structure)) continue;
    LigamentBundle lig;
    lig.name = name;
    lig.structure = structure;
    lig.origin = {ParseBody(c, p + ".origin_body"), c.Vector3(p + ".origin_mm") * kMetresPerMm};
    lig.insertion = {ParseBody(c, p + ".insertion_body"),
                     c.Vector3(p + ".insertion_mm") * kMetresPerMm};
    lig.law.stiffness_N_per_m = c.Number(p + ".stiffness_N_per_mm") / kMetresPerMm;
    lig.law.reference_strain = c.Number(p + ".e1_strain");
    lig.law.damping_s = c.Number(p + ".damping_s");
    // The reference-pose strain is turned into a slack length once the pose is known.
    lig.law.slack_length_m = c.Number(p + ".reference_pose_strain");
    m.ligaments.push_back(lig);
  }
  for (const std::string& name : c.Children("subject.muscles")) {
    const std::string p = "subject.muscles." + name;
    MuscleFibre f;
    f.name = name;
    f.group = ParseMuscleGroup(c, p + ".group");
    f.origin = {ParseBody(c, p + ".origin_body"), c.Vector3(p + ".origin_mm") * kMetresPerMm};
    f.insertion = {ParseBody(c, p + ".insertion_body"),
                   c.Vector3(p + ".insertion_mm") * kMetresPerMm};
    f.share = c.Number(p + ".share");
    m.muscles.push_back(f);
  }
  // Wrap cylinders (engine/wrapping.h): every fibre of the named group wraps on its cylinder.
  for (const std::string& name : c.Children("subject.wrapping")) {
    const std::string p = "subject.wrapping." + name;
    if (!c.Bool(p + ".enabled")) continue;
    WrapCylinder cyl;
    cyl.name = name;
    cyl.body = ParseBody(c, p + ".body");
    cyl.p_BoC_B = c.Vector3(p + ".center_mm") * kMetresPerMm;
    cyl.radius_m = c.Number(p + ".radius_mm") * kMetresPerMm;
    const MuscleGroup g = ParseMuscleGroup(c, p + ".group");
    m.wrap_cylinders.push_back(cyl);
    for (MuscleFibre& f : m.muscles) {
      if (f.group == g) f.wrap_cylinder = static_cast<int>(m.wrap_cylinders.size()) - 1;
    }
  }
}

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
  spec.q.segment<3>(kKneeFlexion) = knee_deg * kRadPerDeg;
  spec.q.segment<3>(kKneeTx) = knee_mm * kMetresPerMm;
  spec.q.segment<3>(kPfFlexion) = pf_deg * kRadPerDeg;
  spec.q.segment<3>(kPfTx) = pf_mm * kMetresPerMm;
  return spec;
}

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

}  // namespace build

}  // namespace genu
