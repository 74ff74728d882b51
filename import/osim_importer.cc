// OpenSim bodies and joints => genu's bodies, frames, default pose and segments; the rest =>
// `unsupported`
#include "import/osim_importer.h"

#include <cmath>
#include <filesystem>
#include <set>

namespace genu::osim_detail {

namespace fs = std::filesystem;

OsimImport Importer::Run() {
  out_.source_path = doc_.path();
  out_.model_name = doc_.model()->Attribute("name") ? doc_.model()->Attribute("name") : "";
  if (out_.model_name.empty() || !IsBareTomlKey(out_.model_name)) {
    out_.model_name = fs::path(doc_.path()).stem().string();
  }
  CheckUnits();
  FindBodies();
  SetFrames();
  Segments();
  Ligaments();
  Muscles();
  Contact();
  OtherForces();
  WriteTexts();
  return std::move(out_);
}

void Importer::CheckUnits() {
  const XMLElement* m = doc_.model();
  if (const XMLElement* u = m->FirstChildElement("length_units")) {
    if (u->GetText() && std::string(u->GetText()) != "meters" && std::string(u->GetText()) != "m") {
      doc_.Fail(u, std::string("\"") + u->GetText() + "\": only metres are understood");
    }
  }
  if (m->FirstChildElement("gravity")) {
    const Eigen::Vector3d g = doc_.Vector3(m, "gravity");
    if (std::abs(g.y() + 9.81) > 0.05 || std::abs(g.x()) + std::abs(g.z()) > 1e-9) {
      Unsupported("gravity " + Vec(g) + " m/s^2: genu uses (0, -9.81, 0)");
    }
  }
}

std::string Importer::Need(const std::string& name) {
  if (!skeleton_.bodies().count(name)) {
    std::string valid;
    for (const std::string& b : skeleton_.body_order()) valid += (valid.empty() ? "" : ", ") + b;
    doc_.Fail(doc_.model(), "no body \"" + name + "\" (bodies: " + valid +
                                "); genu imports the knee of side \"" + options_.side + "\"");
  }
  return name;
}

const JointData& Importer::NeedJoint(const std::string& a, const std::string& b, const char* what) {
  const JointData* j = skeleton_.JointBetween(a, b);
  if (!j)
    doc_.Fail(doc_.model(), std::string("no joint between ") + a + " and " + b + " (" + what + ")");
  return *j;
}

void Importer::FindBodies() {
  const std::string s = "_" + options_.side;
  femur_ = Need("femur" + s);
  tibia_ = Need("tibia" + s);
  patella_ = Need("patella" + s);
  talus_ = Need("talus" + s);
  for (const std::string& b : skeleton_.body_order()) {
    if (b == "calcn" + s || b == "toes" + s) foot_parts_.push_back(b);
  }
  foot_parts_.insert(foot_parts_.begin(), talus_);
}

void Importer::SetFrames() {
  // Hip: the joint whose child is the femur; its parent body is the pelvis.
  const JointData* hip = nullptr;
  for (const auto& [n, j] : skeleton_.joints()) {
    if (j.child_body == femur_) hip = &j;
  }
  if (!hip) doc_.Fail(doc_.model(), "no joint has " + femur_ + " as its child (the hip)");
  pelvis_ = hip->parent_body;
  const JointData& knee = NeedJoint(femur_, tibia_, "the knee");
  const JointData& pf = NeedJoint(femur_, patella_, "the patellofemoral joint");
  const JointData& ankle = NeedJoint(tibia_, talus_, "the ankle");
  auto on = [](const JointData& j, const std::string& body) {
    return j.parent_body == body ? j.parent_frame : j.child_frame;
  };
  X_joint_[kFemur] = skeleton_.FramePose(on(knee, femur_));
  X_joint_[kTibia] = skeleton_.FramePose(on(knee, tibia_));
  X_joint_[kPatella] = skeleton_.FramePose(on(pf, patella_));
  X_joint_[kFoot] = skeleton_.FramePose(on(ankle, talus_));
  X_joint_[kPelvis] = skeleton_.FramePose(on(*hip, pelvis_));
  X_joint_[kInsert] = X_joint_[kTibia];
  for (int b = 0; b < kNumBodies; ++b) {
    X_frame_[b] = X_joint_[b] * component_[b];
    out_.R_JointGenu[b] = component_[b].R;
    out_.p_JointoGenuo_Joint[b] = component_[b].p;
  }
  out_.tibial_slope_deg = fit_.slope_deg;
  out_.tibial_varus_deg = fit_.varus_deg;
  out_.tibial_rotation_deg = fit_.rotation_deg;
  hip_in_femur_ = (X_frame_[kFemur].Inverse() * skeleton_.FramePose(on(*hip, femur_))).p;
  ankle_in_tibia_ = (X_frame_[kTibia].Inverse() * skeleton_.FramePose(on(ankle, tibia_))).p;
  // Genu bodies of the OpenSim bodies: the leg's own, and the head-arms-trunk.
  genu_body_[femur_] = kFemur;
  genu_body_[tibia_] = kTibia;
  genu_body_[patella_] = kPatella;
  for (const std::string& b : foot_parts_) genu_body_[b] = kFoot;
  std::set<std::string> legs;
  for (const auto& [n, j] : skeleton_.joints()) {
    if (j.parent_body == pelvis_ && j.child_body.rfind("femur", 0) == 0) {
      for (const std::string& b : skeleton_.Subtree(j.child_body)) legs.insert(b);
    }
  }
  for (const std::string& b : skeleton_.Subtree(pelvis_)) {
    if (!legs.count(b)) {
      genu_body_[b] = kPelvis;
      hat_.push_back(b);
    }
  }
  for (const std::string& b : skeleton_.body_order()) {
    if (!genu_body_.count(b)) {
      Unsupported("body " + b + " (" + Num(skeleton_.bodies().at(b).mass_kg) +
                  " kg): not part of genu's leg or head-arms-trunk (contralateral leg); its "
                  "mass counts in body_mass_kg only");
    }
  }
  // The default pose in genu's coordinates.
  const Pose X_TF = X_frame_[kTibia].Inverse() * X_frame_[kFemur];
  const Pose X_FP = X_frame_[kFemur].Inverse() * X_frame_[kPatella];
  const Eigen::Vector3d knee_angles = GroodSuntayAngles(X_TF.R);
  const Eigen::Vector3d pf_angles = GroodSuntayAngles(X_FP.R);
  out_.q_default.segment<3>(kKneeFlexion) = knee_angles;
  out_.q_default.segment<3>(kKneeTx) = X_TF.p;
  out_.q_default.segment<3>(kPfFlexion) = pf_angles;
  out_.q_default.segment<3>(kPfTx) = X_FP.p;
}

GenuPoint Importer::Point(const std::string& socket, const Eigen::Vector3d& location,
                          const XMLElement* where) {
  const std::string frame = skeleton_.Resolve(socket, "", where);
  GenuPoint g;
  g.osim_body = skeleton_.BodyOf(frame);
  g.ground = skeleton_.FramePose(frame) * location;
  auto it = genu_body_.find(g.osim_body);
  if (it != genu_body_.end()) {
    g.body = it->second;
    g.p = X_frame_[g.body].Inverse() * g.ground;
  }
  return g;
}

void Importer::Segments() {
  total_mass_kg_ = 0.0;
  for (const auto& [n, b] : skeleton_.bodies()) total_mass_kg_ += b.mass_kg;
  if (!(total_mass_kg_ > 0.0)) doc_.Fail(doc_.model(), "the bodies' masses sum to zero");
  auto compose = [&](const std::vector<std::string>& names, int genu) {
    std::vector<std::pair<const BodyData*, Pose>> parts;
    for (const std::string& n : names) {
      parts.emplace_back(&skeleton_.bodies().at(n),
                         X_frame_[genu].Inverse() * skeleton_.BodyPose(n));
    }
    return Compose(parts);
  };
  segments_[kFoot] = compose(foot_parts_, kFoot);
  segments_[kTibia] = compose({tibia_}, kTibia);
  segments_[kFemur] = compose({femur_}, kFemur);
  segments_[kPatella] = compose({patella_}, kPatella);
  segments_[kPelvis] = compose(hat_, kPelvis);
  // Foot-ground point: midway between the calcaneus origin (heel) and the toes' joint centre.
  const std::string calcn = "calcn_" + options_.side, toes = "toes_" + options_.side;
  if (skeleton_.bodies().count(calcn) && skeleton_.bodies().count(toes)) {
    const Eigen::Vector3d heel = skeleton_.BodyPose(calcn).p;
    const Eigen::Vector3d mtp = skeleton_.BodyPose(toes).p;
    foot_ground_ = X_frame_[kFoot].Inverse() * (0.5 * (heel + mtp));
  } else {
    foot_ground_ = Eigen::Vector3d(0.04, -0.05, 0.0);
    Unsupported("foot: no calcn_" + options_.side + " and toes_" + options_.side +
                " bodies; foot-ground point set to (40, -50, 0) mm below the ankle");
  }
  // Height from the thigh and shank lengths (Winter 2009: 0.245 H and 0.246 H).
  const double thigh = hip_in_femur_.norm();
  const double shank = ankle_in_tibia_.norm();
  height_m_ = options_.height_m > 0.0 ? options_.height_m : (thigh + shank) / (0.245 + 0.246);
}

void Importer::OtherForces() {
  std::map<std::string, int> counts;
  for (const XMLElement* f : Children(doc_.model(), "ForceSet", "objects")) {
    const std::string type = f->Name();
    if (type == "Blankevoort1991Ligament" || type.find("Muscle") != std::string::npos) continue;
    if (type == "Smith2018ArticularContactForce") {
      const std::string formulation = f->FirstChildElement("elastic_foundation_formulation")
                                          ? doc_.Text(f, "elastic_foundation_formulation")
                                          : "";
      Unsupported(
          std::string("force ") + (f->Attribute("name") ? f->Attribute("name") : "") +
          " (Smith2018ArticularContactForce, " + formulation +
          " elastic foundation): replaced by genu's articular contact on the imported meshes");
      continue;
    }
    Unsupported(std::string("force ") + (f->Attribute("name") ? f->Attribute("name") : "") + " (" +
                type + ") not mapped");
  }
  for (const char* set : {"ConstraintSet", "ControllerSet", "ProbeSet", "ComponentSet"}) {
    for (const XMLElement* e : Children(doc_.model(), set, "objects")) {
      Unsupported(std::string(set) + " element " + e->Name() + " " +
                  (e->Attribute("name") ? e->Attribute("name") : "") + " not mapped");
    }
  }
  int markers = static_cast<int>(Children(doc_.model(), "MarkerSet", "objects").size());
  if (markers)
    Unsupported("markers: " + std::to_string(markers) + " not mapped (genu has no markers)");
  // Joints: genu's own chain replaces the hip, knee, patellofemoral and ankle joints; every
  // other joint is held at its default coordinates, which place the composed segments.
  std::string held;
  for (const auto& [n, j] : skeleton_.joints()) {
    joints_seen_.push_back(n);
    const bool chain = (j.child_body == femur_) || (j.child_body == tibia_) ||
                       (j.child_body == patella_) || (j.child_body == talus_);
    if (!chain) held += (held.empty() ? "" : ", ") + n;
  }
  if (!held.empty()) {
    Unsupported("joints held at their default coordinates (bodies composed or not represented): " +
                held);
  }
}

}  // namespace genu::osim_detail
