// OpenSim bodies, frames and joints => every body's pose in ground at the default coordinates
#include "import/osim_skeleton.h"

#include <sstream>

namespace genu::osim_detail {

Skeleton::Skeleton(const Document& doc) : doc_(doc) {
  frames_["ground"] = Frame{};
  for (const XMLElement* b : Children(doc.model(), "BodySet", "objects")) {
    const std::string name = b->Attribute("name") ? b->Attribute("name") : "";
    if (b->Name() != std::string("Body")) doc.Fail(b, "only <Body> elements are understood here");
    BodyData& body = bodies_[name];
    body.element = b;
    body.mass_kg = doc.Number(b, "mass");
    if (!(body.mass_kg >= 0.0)) doc.Fail(b, "mass must be >= 0");
    body.com = doc.Vector3(b, "mass_center");
    const std::vector<double> I = doc.Numbers(b, "inertia", 6);  // xx yy zz xy xz yz
    body.inertia << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
    frames_[name] = Frame{};
    body_order_.push_back(name);
    for (const XMLElement* f : Children(b, "components")) {
      if (f->Name() == std::string("PhysicalOffsetFrame")) AddOffset(f, name, name + "/");
    }
  }
  for (const XMLElement* j : Children(doc.model(), "JointSet", "objects")) {
    const std::string jname = j->Attribute("name") ? j->Attribute("name") : "";
    for (const XMLElement* f : Children(j, "frames")) {
      if (f->Name() == std::string("PhysicalOffsetFrame")) AddOffset(f, "", jname + "/");
    }
    for (const XMLElement* c : Children(j, "coordinates")) {
      coordinates_[c->Attribute("name") ? c->Attribute("name") : ""] =
          doc.NumberOr(c, "default_value", 0.0);
    }
    JointData data;
    data.element = j;
    data.parent_frame = Resolve(doc.Text(j, "socket_parent_frame"), jname, j);
    data.child_frame = Resolve(doc.Text(j, "socket_child_frame"), jname, j);
    data.parent_body = BodyOf(data.parent_frame);
    data.child_body = BodyOf(data.child_frame);
    joints_[jname] = data;
    joint_of_child_[data.child_body] = jname;
  }
  for (const Pending& p : pending_) {
    if (!p.resolved) doc.Fail(p.element, "socket_parent \"" + p.parent + "\" names no frame");
  }
}

std::string Skeleton::Resolve(std::string socket, const std::string& joint,
                              const XMLElement* where) const {
  for (const char* prefix : {"/bodyset/", "/jointset/", "/"}) {
    if (socket.rfind(prefix, 0) == 0) {
      socket = socket.substr(std::string(prefix).size());
      break;
    }
  }
  if (!joint.empty() && frames_.count(joint + "/" + socket)) return joint + "/" + socket;
  if (frames_.count(socket)) return socket;
  std::string valid;
  for (const auto& [k, f] : frames_) valid += (valid.empty() ? "" : ", ") + k;
  doc_.Fail(where, "frame \"" + socket + "\" not found (frames: " + valid + ")");
}

std::string Skeleton::BodyOf(std::string frame) const {
  while (!frames_.at(frame).parent.empty()) frame = frames_.at(frame).parent;
  return frame;
}

Pose Skeleton::InBody(std::string frame) const {
  Pose X;
  while (!frames_.at(frame).parent.empty()) {
    X = frames_.at(frame).X_parent_frame * X;
    frame = frames_.at(frame).parent;
  }
  return X;
}

Pose Skeleton::BodyPose(const std::string& body) {
  if (body == "ground") return Pose{};
  if (auto it = pose_cache_.find(body); it != pose_cache_.end()) return it->second;
  auto j = joint_of_child_.find(body);
  if (j == joint_of_child_.end()) {
    doc_.Fail(bodies_.count(body) ? bodies_.at(body).element : doc_.model(),
              "no joint has body \"" + body + "\" as its child");
  }
  const JointData& joint = joints_.at(j->second);
  const Pose X_parent_F = InBody(joint.parent_frame);
  const Pose X_child_M = InBody(joint.child_frame);
  const Pose X_FM = JointTransform(joint.element);
  const Pose X = BodyPose(joint.parent_body) * X_parent_F * X_FM * X_child_M.Inverse();
  pose_cache_[body] = X;
  return X;
}

const JointData* Skeleton::JointBetween(const std::string& a, const std::string& b) const {
  for (const auto& [name, j] : joints_) {
    if ((j.parent_body == a && j.child_body == b) || (j.parent_body == b && j.child_body == a)) {
      return &j;
    }
  }
  return nullptr;
}

std::vector<std::string> Skeleton::Subtree(const std::string& root) const {
  std::vector<std::string> out;
  for (const std::string& b : body_order_) {
    for (std::string c = b;;) {
      if (c == root) {
        out.push_back(b);
        break;
      }
      auto j = joint_of_child_.find(c);
      if (j == joint_of_child_.end()) break;
      c = joints_.at(j->second).parent_body;
    }
  }
  return out;
}

void Skeleton::AddOffset(const XMLElement* f, const std::string& owner_body,
                         const std::string& key_prefix) {
  std::string parent = doc_.Text(f, "socket_parent");
  if (parent == "..") parent = owner_body;
  Frame frame;
  frame.X_parent_frame.R = BodyFixedXyz(doc_.Vector3(f, "orientation"));
  frame.X_parent_frame.p = doc_.Vector3(f, "translation");
  const char* name = f->Attribute("name");
  if (!name) doc_.Fail(f, "a PhysicalOffsetFrame without a name attribute");
  pending_.push_back({key_prefix + name, parent, f});
  frame.parent = "";  // resolved below
  frames_[key_prefix + name] = frame;
  // Parents may be declared later; resolve every pending parent once all are known.
  for (auto& p : pending_) {
    if (p.resolved) continue;
    std::string s = p.parent;
    for (const char* prefix : {"/bodyset/", "/jointset/", "/"}) {
      if (s.rfind(prefix, 0) == 0) {
        s = s.substr(std::string(prefix).size());
        break;
      }
    }
    if (frames_.count(s)) {
      frames_[p.key].parent = s;
      p.resolved = true;
    }
  }
}

Pose Skeleton::JointTransform(const XMLElement* j) const {
  const std::string type = j->Name();
  if (type == "WeldJoint") return Pose{};
  if (type == "PinJoint") {
    const std::vector<const XMLElement*> coords = Children(j, "coordinates");
    const double q = coords.empty() ? 0.0 : doc_.NumberOr(coords[0], "default_value", 0.0);
    return Pose{AxisRotation(Eigen::Vector3d::UnitZ(), q), Eigen::Vector3d::Zero()};
  }
  if (type != "CustomJoint") {
    doc_.Fail(j, "joint type not understood (understood: CustomJoint, WeldJoint, PinJoint)");
  }
  const XMLElement* st = j->FirstChildElement("SpatialTransform");
  if (!st) doc_.Fail(j, "missing <SpatialTransform>");
  Pose X;
  int index = 0;
  for (const XMLElement* axis = st->FirstChildElement("TransformAxis"); axis;
       axis = axis->NextSiblingElement("TransformAxis"), ++index) {
    const XMLElement* coords = axis->FirstChildElement("coordinates");
    std::istringstream names(coords && coords->GetText() ? coords->GetText() : "");
    std::vector<std::string> args;
    for (std::string n; names >> n;) args.push_back(n);
    if (args.size() > 1) doc_.Fail(axis, "functions of several coordinates are not understood");
    double x = 0.0;
    if (!args.empty()) {
      auto c = coordinates_.find(args[0]);
      if (c == coordinates_.end()) doc_.Fail(axis, "unknown coordinate \"" + args[0] + "\"");
      x = c->second;
    }
    const XMLElement* fn = nullptr;
    for (const XMLElement* e = axis->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string n = e->Name();
      if (n != "coordinates" && n != "axis") fn = e;
    }
    const double value = fn ? Evaluate(fn, x) : 0.0;
    const Eigen::Vector3d a = doc_.Vector3(axis, "axis");
    if (a.norm() == 0.0) doc_.Fail(axis, "zero axis");
    if (index < 3) {
      X.R = X.R * AxisRotation(a, value);
    } else {
      X.p += value * a.normalized();
    }
  }
  if (index != 6)
    doc_.Fail(st, "expected 6 TransformAxis elements, found " + std::to_string(index));
  return X;
}

double Skeleton::Evaluate(const XMLElement* fn, double x) const {
  const std::string type = fn->Name();
  if (type == "Constant") return doc_.Number(fn, "value");
  if (type == "LinearFunction") {
    const std::vector<double> c = doc_.Numbers(fn, "coefficients", 2);
    return c[0] * x + c[1];
  }
  if (type == "PolynomialFunction") {  // highest power first
    double out = 0.0;
    for (double c : doc_.Numbers(fn, "coefficients", 0)) out = out * x + c;
    return out;
  }
  if (type == "MultiplierFunction") {
    const XMLElement* inner = fn->FirstChildElement("function");
    if (!inner || !inner->FirstChildElement()) doc_.Fail(fn, "missing <function>");
    return doc_.Number(fn, "scale") * Evaluate(inner->FirstChildElement(), x);
  }
  doc_.Fail(fn,
            "function type not understood on a joint genu needs (understood: Constant, "
            "LinearFunction, PolynomialFunction, MultiplierFunction)");
}

Composite Compose(const std::vector<std::pair<const BodyData*, Pose>>& parts) {
  Composite c;
  for (const auto& [b, X] : parts) {
    c.mass_kg += b->mass_kg;
    c.com += b->mass_kg * (X * b->com);
  }
  if (c.mass_kg > 0.0) c.com /= c.mass_kg;
  for (const auto& [b, X] : parts) {
    const Eigen::Vector3d d = X * b->com - c.com;
    c.inertia += X.R * b->inertia * X.R.transpose() +
                 b->mass_kg * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return c;
}

}  // namespace genu::osim_detail
