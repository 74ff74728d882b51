#include "import/osim.h"

#include <tinyxml2.h>
#include <unistd.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include "model/config.h"
#include "model/implant_mesh.h"

namespace genu {
namespace {

namespace fs = std::filesystem;
using tinyxml2::XMLElement;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// A rigid transform X_AB: frame B's orientation and origin in frame A.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Pose operator*(const Pose& b) const { return {R * b.R, R * b.p + p}; }
  Eigen::Vector3d operator*(const Eigen::Vector3d& v) const { return R * v + p; }
  Pose Inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
};

Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& axis, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
}

// OpenSim's frame orientations and wrap-object rotations: a body-fixed X-Y-Z sequence.
Eigen::Matrix3d BodyFixedXyz(const Eigen::Vector3d& a) {
  return AxisRotation(Eigen::Vector3d::UnitX(), a.x()) *
         AxisRotation(Eigen::Vector3d::UnitY(), a.y()) *
         AxisRotation(Eigen::Vector3d::UnitZ(), a.z());
}

// Shortest text that reads back to the same double.
std::string Num(double v) {
  if (v == 0.0) return "0.0";
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, end);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string Vec(const Eigen::Vector3d& v, double scale = 1.0) {
  return "[" + Num(scale * v.x()) + ", " + Num(scale * v.y()) + ", " + Num(scale * v.z()) + "]";
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

bool BareKey(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

// The .osim document with its error context.
class Document {
 public:
  explicit Document(const std::string& path) : path_(path) {
    if (!fs::exists(path)) throw OsimError(path + ": no such file");
    if (doc_.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
      throw OsimError(path + ": malformed XML: " + std::string(doc_.ErrorStr()));
    }
    const XMLElement* root = doc_.FirstChildElement("OpenSimDocument");
    model_ = root ? root->FirstChildElement("Model") : nullptr;
    if (!model_)
      throw OsimError(path + ": no <OpenSimDocument><Model> element (not an OpenSim 4 model)");
  }
  const XMLElement* model() const { return model_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void Fail(const XMLElement* e, const std::string& what) const {
    throw OsimError(path_ + ": " + Where(e) + ": " + what);
  }
  // "<ForceSet>/<Blankevoort1991Ligament name="PT1">/<slack_length>"
  static std::string Where(const XMLElement* e) {
    std::vector<std::string> parts;
    for (; e; e = e->Parent() ? e->Parent()->ToElement() : nullptr) {
      std::string part = e->Name();
      if (part == "objects" || part == "OpenSimDocument") continue;
      if (const char* n = e->Attribute("name")) part += " name=\"" + std::string(n) + "\"";
      parts.push_back("<" + part + ">");
      if (part.rfind("Model", 0) == 0) break;
    }
    std::string out;
    for (auto it = parts.rbegin(); it != parts.rend(); ++it) out += (out.empty() ? "" : "/") + *it;
    return out;
  }

  std::string Text(const XMLElement* parent, const char* child) const {
    const XMLElement* e = parent->FirstChildElement(child);
    if (!e) Fail(parent, std::string("missing <") + child + ">");
    return e->GetText() ? e->GetText() : "";
  }
  std::vector<double> Numbers(const XMLElement* parent, const char* child, size_t n) const {
    const std::string text = Text(parent, child);
    std::istringstream in(text);
    std::vector<double> out;
    std::string token;
    while (in >> token) {
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (*end != '\0' || !std::isfinite(v)) {
        Fail(parent->FirstChildElement(child), "\"" + text + "\": not a list of finite numbers");
      }
      out.push_back(v);
    }
    if (n && out.size() != n) {
      Fail(parent->FirstChildElement(child),
           "\"" + text + "\": expected " + std::to_string(n) + " numbers");
    }
    return out;
  }
  double Number(const XMLElement* parent, const char* child) const {
    return Numbers(parent, child, 1)[0];
  }
  double NumberOr(const XMLElement* parent, const char* child, double fallback) const {
    return parent->FirstChildElement(child) ? Number(parent, child) : fallback;
  }
  Eigen::Vector3d Vector3(const XMLElement* parent, const char* child) const {
    const std::vector<double> v = Numbers(parent, child, 3);
    return {v[0], v[1], v[2]};
  }

 private:
  std::string path_;
  tinyxml2::XMLDocument doc_;
  const XMLElement* model_ = nullptr;
};

std::vector<const XMLElement*> Children(const XMLElement* parent, const char* path_a,
                                        const char* path_b = nullptr) {
  std::vector<const XMLElement*> out;
  const XMLElement* set = parent ? parent->FirstChildElement(path_a) : nullptr;
  if (set && path_b) set = set->FirstChildElement(path_b);
  if (!set) return out;
  for (const XMLElement* e = set->FirstChildElement(); e; e = e->NextSiblingElement()) {
    out.push_back(e);
  }
  return out;
}

struct Frame {
  std::string parent;  // a frame key, or "" for a body (its own frame) and for ground
  Pose X_parent_frame;
};

struct BodyData {
  const XMLElement* element = nullptr;
  double mass_kg = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, body axes
};

struct JointData {
  const XMLElement* element = nullptr;
  std::string parent_frame, child_frame;  // frame keys
  std::string parent_body, child_body;
};

// The model's frames, coordinates and joints, posed at the default coordinates.
class Skeleton {
 public:
  explicit Skeleton(const Document& doc) : doc_(doc) {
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

  // A socket path ("/bodyset/femur_r", "/bodyset/femur_r/femur_implant", "femur_r_offset" in a
  // joint, "/jointset/knee_r/femur_r_offset", "/ground") => frame key.
  std::string Resolve(std::string socket, const std::string& joint, const XMLElement* where) const {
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

  std::string BodyOf(std::string frame) const {
    while (!frames_.at(frame).parent.empty()) frame = frames_.at(frame).parent;
    return frame;
  }
  // X_body_frame of a frame in its body.
  Pose InBody(std::string frame) const {
    Pose X;
    while (!frames_.at(frame).parent.empty()) {
      X = frames_.at(frame).X_parent_frame * X;
      frame = frames_.at(frame).parent;
    }
    return X;
  }

  // X_ground_body at the default coordinates.
  Pose BodyPose(const std::string& body) {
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
  Pose FramePose(const std::string& frame) { return BodyPose(BodyOf(frame)) * InBody(frame); }

  const std::map<std::string, BodyData>& bodies() const { return bodies_; }
  const std::vector<std::string>& body_order() const { return body_order_; }
  const std::map<std::string, JointData>& joints() const { return joints_; }
  // The joint between two bodies (either way round), or nullptr.
  const JointData* JointBetween(const std::string& a, const std::string& b) const {
    for (const auto& [name, j] : joints_) {
      if ((j.parent_body == a && j.child_body == b) || (j.parent_body == b && j.child_body == a)) {
        return &j;
      }
    }
    return nullptr;
  }
  // Bodies whose chain to ground passes through `root` (root included).
  std::vector<std::string> Subtree(const std::string& root) const {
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

 private:
  void AddOffset(const XMLElement* f, const std::string& owner_body,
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

  // The CustomJoint SpatialTransform (three rotations applied in order, each about its axis in
  // the frame the previous ones produced, then three translations along the parent frame's
  // axes), or a WeldJoint / PinJoint, at the default coordinates: X_FM.
  Pose JointTransform(const XMLElement* j) const {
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

  double Evaluate(const XMLElement* fn, double x) const {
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

  struct Pending {
    std::string key, parent;
    const XMLElement* element;
    bool resolved = false;
  };
  const Document& doc_;
  std::map<std::string, Frame> frames_;
  std::vector<Pending> pending_;
  std::map<std::string, BodyData> bodies_;
  std::vector<std::string> body_order_;
  std::map<std::string, double> coordinates_;
  std::map<std::string, JointData> joints_;
  std::map<std::string, std::string> joint_of_child_;
  std::map<std::string, Pose> pose_cache_;
};

// Mass, COM and inertia of bodies composed in a common frame G.
struct Composite {
  double mass_kg = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, G axes
};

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

// Grood-Suntay angles of R_TF = R_y(q2) R_x(q1) R_z(q0) (docs/frames.md).
Eigen::Vector3d GroodSuntayAngles(const Eigen::Matrix3d& R) {
  const double q1 = std::asin(std::clamp(-R(1, 2), -1.0, 1.0));
  const double q0 = std::atan2(R(1, 0), R(1, 1));
  const double q2 = std::atan2(R(0, 2), R(2, 2));
  return {q0, q1, q2};
}

// Does the straight segment a-b (ground) enter a wrap object's volume?
bool SegmentCrosses(const Document& doc, const XMLElement* w, const Pose& X_ground_wrap,
                    const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Pose X_wg = X_ground_wrap.Inverse();
  const Eigen::Vector3d pa = X_wg * a, pb = X_wg * b;
  const std::string type = w->Name();
  constexpr int kSamples = 2000;
  for (int i = 0; i <= kSamples; ++i) {
    const Eigen::Vector3d p = pa + (pb - pa) * (static_cast<double>(i) / kSamples);
    if (type == "WrapEllipsoid") {
      const Eigen::Vector3d d = doc.Vector3(w, "dimensions");
      if (p.cwiseQuotient(d).squaredNorm() < 1.0) return true;
    } else if (type == "WrapCylinder") {
      const double r = doc.Number(w, "radius"), half = 0.5 * doc.Number(w, "length");
      if (p.x() * p.x() + p.y() * p.y() < r * r && std::abs(p.z()) < half) return true;
    } else if (type == "WrapSphere") {
      const double r = doc.Number(w, "radius");
      if (p.squaredNorm() < r * r) return true;
    } else {
      return false;
    }
  }
  return false;
}

// Length of the shortest path from a to b (ground) outside a convex wrap object (ellipsoid,
// cylinder taken as infinite, sphere): a string of 60 points pulled tight, each moved to the
// midpoint of its neighbours and pushed back onto the surface (radially) when inside, 3000
// times. It estimates the length of an OpenSim path in contact with its wrap object; the
// shortest side is taken, whatever the object's quadrant.
double WrappedLength(const Document& doc, const XMLElement* w, const Pose& X_ground_wrap,
                     const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Pose X_wg = X_ground_wrap.Inverse();
  const std::string type = w->Name();
  Eigen::Vector3d scale =
      Eigen::Vector3d::Ones();  // the surface is |p / scale| = 1 (in xy for a cylinder)
  if (type == "WrapEllipsoid") scale = doc.Vector3(w, "dimensions");
  if (type == "WrapCylinder" || type == "WrapSphere") scale.setConstant(doc.Number(w, "radius"));
  const bool cylinder = type == "WrapCylinder";
  constexpr int kPoints = 60, kIterations = 3000;
  std::vector<Eigen::Vector3d> p(kPoints + 2);
  const Eigen::Vector3d pa = X_wg * a, pb = X_wg * b;
  for (int i = 0; i < kPoints + 2; ++i)
    p[i] = pa + (pb - pa) * (static_cast<double>(i) / (kPoints + 1));
  for (int it = 0; it < kIterations; ++it) {
    for (int i = 1; i <= kPoints; ++i) {
      p[i] = 0.5 * (p[i - 1] + p[i + 1]);
      Eigen::Vector3d u = p[i].cwiseQuotient(scale);
      if (cylinder) u.z() = 0.0;
      const double r = u.norm();
      if (r < 1.0 && r > 0.0) {
        if (cylinder) {
          p[i].head<2>() /= r;
        } else {
          p[i] /= r;
        }
      }
    }
  }
  double length = 0.0;
  for (int i = 0; i + 1 < kPoints + 2; ++i) length += (p[i + 1] - p[i]).norm();
  return length;
}

struct GenuPoint {
  int body = -1;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // genu body frame, m
  Eigen::Vector3d ground = Eigen::Vector3d::Zero();
  std::string osim_body;
};

// Genu's muscle groups for the OpenSim names of the Rajagopal / gait2392 families.
const char* MuscleGroupOf(const std::string& base) {
  static const std::map<std::string, const char*> groups = {
      {"recfem", "quadriceps"},     {"rect_fem", "quadriceps"},  {"vaslat", "quadriceps"},
      {"vas_lat", "quadriceps"},    {"vasmed", "quadriceps"},    {"vas_med", "quadriceps"},
      {"vasint", "quadriceps"},     {"vas_int", "quadriceps"},   {"bflh", "hamstrings"},
      {"bifemlh", "hamstrings"},    {"bfsh", "hamstrings"},      {"bifemsh", "hamstrings"},
      {"semimem", "hamstrings"},    {"semiten", "hamstrings"},   {"gaslat", "gastrocnemius"},
      {"lat_gas", "gastrocnemius"}, {"gasmed", "gastrocnemius"}, {"med_gas", "gastrocnemius"},
  };
  auto it = groups.find(base);
  return it == groups.end() ? nullptr : it->second;
}

// What the mesh implant makes of the meshes: genu's body frames in the OpenSim joint frames
// (identity: the joint frames themselves), the tray's placement angles in the tibia, and the
// trochlea's fit degree (0: the template's).
struct ImplantFit {
  std::array<Pose, kNumBodies> component{};
  double slope_deg = 0.0, varus_deg = 0.0, rotation_deg = 0.0;
  int trochlea_fit_degree = 0;
};

class Importer {
 public:
  // component[b]: genu's frame of body b in its OpenSim joint frame (identity: the joint frame
  // itself; the mesh implant's derived component frames otherwise).
  Importer(const std::string& path, const OsimImportOptions& options, const ImplantFit& fit)
      : doc_(path), skeleton_(doc_), options_(options), fit_(fit), component_(fit.component) {}

  OsimImport Run() {
    out_.source_path = doc_.path();
    out_.model_name = doc_.model()->Attribute("name") ? doc_.model()->Attribute("name") : "";
    if (out_.model_name.empty() || !BareKey(out_.model_name)) {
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

 private:
  void Unsupported(const std::string& line) { out_.unsupported.push_back(line); }

  void CheckUnits() {
    const XMLElement* m = doc_.model();
    if (const XMLElement* u = m->FirstChildElement("length_units")) {
      if (u->GetText() && std::string(u->GetText()) != "meters" &&
          std::string(u->GetText()) != "m") {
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

  std::string Need(const std::string& name) {
    if (!skeleton_.bodies().count(name)) {
      std::string valid;
      for (const std::string& b : skeleton_.body_order()) valid += (valid.empty() ? "" : ", ") + b;
      doc_.Fail(doc_.model(), "no body \"" + name + "\" (bodies: " + valid +
                                  "); genu imports the knee of side \"" + options_.side + "\"");
    }
    return name;
  }

  const JointData& NeedJoint(const std::string& a, const std::string& b, const char* what) {
    const JointData* j = skeleton_.JointBetween(a, b);
    if (!j)
      doc_.Fail(doc_.model(),
                std::string("no joint between ") + a + " and " + b + " (" + what + ")");
    return *j;
  }

  void FindBodies() {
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

  // Genu body frames in their OpenSim bodies.
  void SetFrames() {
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

  GenuPoint Point(const std::string& socket, const Eigen::Vector3d& location,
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

  void Segments() {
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

  void Ligaments() {
    const auto wraps = WrapObjects();
    for (const XMLElement* f : Children(doc_.model(), "ForceSet", "objects")) {
      if (f->Name() != std::string("Blankevoort1991Ligament")) continue;
      const std::string name = f->Attribute("name") ? f->Attribute("name") : "";
      OsimBundle b;
      b.name = name;
      b.linear_stiffness_N = doc_.Number(f, "linear_stiffness");
      b.slack_length_m = doc_.Number(f, "slack_length");
      if (!(b.linear_stiffness_N >= 0.0))
        doc_.Fail(f->FirstChildElement("linear_stiffness"), "must be >= 0");
      if (!(b.slack_length_m > 0.0)) doc_.Fail(f->FirstChildElement("slack_length"), "must be > 0");
      const double transition = doc_.NumberOr(f, "transition_strain", 0.06);
      const double damping = doc_.NumberOr(f, "damping_coefficient", 0.003);
      if (!(transition > 0.0)) doc_.Fail(f->FirstChildElement("transition_strain"), "must be > 0");
      const XMLElement* path = f->FirstChildElement("GeometryPath");
      if (!path) doc_.Fail(f, "missing <GeometryPath>");
      std::vector<GenuPoint> pts;
      for (const XMLElement* p : Children(path, "PathPointSet", "objects")) {
        if (p->Name() != std::string("PathPoint")) {
          Unsupported("ligament " + name + ": " + p->Name() + " " +
                      (p->Attribute("name") ? p->Attribute("name") : "") +
                      " treated as a fixed path point at its location");
        }
        pts.push_back(Point(doc_.Text(p, "socket_parent_frame"), doc_.Vector3(p, "location"), p));
      }
      if (pts.size() < 2) doc_.Fail(path, "a ligament path needs at least two points");
      for (size_t i = 0; i + 1 < pts.size(); ++i)
        b.default_length_m += (pts[i + 1].ground - pts[i].ground).norm();
      bool unmapped = false;
      for (const GenuPoint& g : pts) {
        if (g.body < 0) unmapped = true;
      }
      if (unmapped) {
        Unsupported("ligament " + name +
                    ": attached to a body genu does not represent; not imported");
        continue;
      }
      // Wrap objects: the segments whose straight line crosses one are measured around it.
      std::vector<double> segment(pts.size() - 1);
      for (size_t i = 0; i + 1 < pts.size(); ++i)
        segment[i] = (pts[i + 1].ground - pts[i].ground).norm();
      for (const XMLElement* w : Children(path, "PathWrapSet", "objects")) {
        const std::string wname = doc_.Text(w, "wrap_object");
        b.wrap_objects.push_back(wname);
        auto it = wraps.find(wname);
        bool crossed = false;
        if (it != wraps.end()) {
          for (size_t i = 0; i + 1 < pts.size(); ++i) {
            if (SegmentCrosses(doc_, it->second.first, it->second.second, pts[i].ground,
                               pts[i + 1].ground)) {
              crossed = true;
              segment[i] =
                  std::max(segment[i], WrappedLength(doc_, it->second.first, it->second.second,
                                                     pts[i].ground, pts[i + 1].ground));
            }
          }
        } else {
          Unsupported("ligament " + name + ": wrap object " + wname + " not found");
        }
        if (crossed) b.wraps_crossed.push_back(wname);
      }
      for (double l : segment) b.wrapped_length_m += l;
      // The segment genu keeps: the first one between two different genu bodies; every other
      // segment is held at its default-pose length (within one body it is constant anyway).
      int keep = -1;
      for (size_t i = 0; i + 1 < pts.size(); ++i) {
        if (pts[i].body != pts[i + 1].body) {
          const bool knee = pts[i].body != kPelvis && pts[i + 1].body != kPelvis;
          if (keep < 0 || (knee && (pts[keep].body == kPelvis || pts[keep + 1].body == kPelvis))) {
            keep = static_cast<int>(i);
          }
        }
      }
      if (keep < 0) {
        Unsupported("ligament " + name +
                    ": every point on one genu body (constant length); not imported");
        continue;
      }
      const GenuPoint &o = pts[keep], &ins = pts[keep + 1];
      const double kept = (ins.ground - o.ground).norm();
      b.frozen_length_m = b.default_length_m - kept;
      if (pts.size() > 2) {
        Unsupported("ligament " + name + ": " + std::to_string(pts.size()) +
                    "-point path; genu keeps the " + o.osim_body + " -> " + ins.osim_body +
                    " segment and holds the other " + Num(1e3 * b.frozen_length_m) +
                    " mm at their default-pose length");
      }
      if (!b.wrap_objects.empty()) {
        std::string list;
        for (const std::string& w : b.wrap_objects) {
          const bool c =
              std::find(b.wraps_crossed.begin(), b.wraps_crossed.end(), w) != b.wraps_crossed.end();
          list += (list.empty() ? "" : ", ") + w +
                  (c ? " (in contact at the default pose: the path is " +
                           Num(1e3 * (b.wrapped_length_m - b.default_length_m)) +
                           " mm longer than the straight line, strain " +
                           Num(b.wrapped_length_m / b.slack_length_m - 1.0) +
                           (options_.match_wrapped_strain
                                ? "; genu's bundle keeps that strain)"
                                : "; genu's bundle keeps the slack length: strain " +
                                      Num(b.default_length_m / b.slack_length_m - 1.0) + ")")
                     : " (clear at the default pose)");
        }
        Unsupported("ligament " + name + ": wrap objects not modelled, straight line: " + list);
      }
      double l0 = 0.0, e1 = 0.0, k_N_per_m = 0.0, strain = 0.0;
      if (options_.match_wrapped_strain && b.wrapped_length_m > b.default_length_m + 1e-9) {
        // In contact with a wrap object: genu's straight bundle gets the path's strain and
        // stiffness per unit strain at the default pose, L0' = L' / (1 + e), k' = k_N / L0'.
        b.strain_matched = true;
        b.frozen_length_m = 0.0;
        strain = b.wrapped_length_m / b.slack_length_m - 1.0;
        l0 = kept / (1.0 + strain);
        e1 = 0.5 * transition;
        k_N_per_m = b.linear_stiffness_N / l0;
      } else {
        // Genu's law with the same force for every length of the kept segment: L0' = L0 - frozen,
        // e1 L0 unchanged, k (N/m) = k_N / L0 unchanged (docs/osim_import.md).
        l0 = b.slack_length_m - b.frozen_length_m;
        if (!(l0 > 0.0)) {
          Unsupported("ligament " + name +
                      ": the held path parts exceed the slack length; not imported");
          continue;
        }
        e1 = 0.5 * transition * b.slack_length_m / l0;
        k_N_per_m = b.linear_stiffness_N / b.slack_length_m;
        strain = kept / l0 - 1.0;
      }
      std::ostringstream t;
      t << "\n# " << name << ": " << o.osim_body << " -> " << ins.osim_body
        << "; .osim slack length " << Num(1e3 * b.slack_length_m) << " mm, "
        << Num(b.linear_stiffness_N) << " N per unit strain\n";
      t << "[subject.ligaments." << (BareKey(name) ? name : Quote(name)) << "]\n";
      t << "origin_body = " << Quote(BodyName(o.body)) << "\n";
      t << "origin_mm = " << Vec(o.p, 1e3) << "\n";
      t << "insertion_body = " << Quote(BodyName(ins.body)) << "\n";
      t << "insertion_mm = " << Vec(ins.p, 1e3) << "\n";
      t << "stiffness_n_per_mm = " << Num(k_N_per_m * 1e-3) << "\n";
      t << "reference_pose_strain = " << Num(strain) << "\n";
      t << "e1_strain = " << Num(e1) << "\n";
      t << "damping_s = " << Num(damping) << "\n";
      ligament_toml_ += t.str();
      out_.ligaments.push_back(b);
    }
  }

  // name -> (element, X_ground_wrap)
  std::map<std::string, std::pair<const XMLElement*, Pose>> WrapObjects() {
    std::map<std::string, std::pair<const XMLElement*, Pose>> out;
    for (const std::string& body : skeleton_.body_order()) {
      for (const XMLElement* w :
           Children(skeleton_.bodies().at(body).element, "WrapObjectSet", "objects")) {
        Pose X;
        X.R = BodyFixedXyz(doc_.Vector3(w, "xyz_body_rotation"));
        X.p = doc_.Vector3(w, "translation");
        const bool needed = genu_body_.count(body) > 0;
        out[w->Attribute("name") ? w->Attribute("name") : ""] = {
            w, needed ? skeleton_.BodyPose(body) * X : X};
        wrap_body_[w->Attribute("name") ? w->Attribute("name") : ""] = body;
      }
    }
    return out;
  }

  void Muscles() {
    const auto wraps = WrapObjects();
    struct Fibre {
      std::string name, group;
      GenuPoint origin, insertion;
      double max_force_N;
      std::vector<std::string> wraps;
    };
    std::vector<Fibre> fibres;
    const std::string suffix = "_" + options_.side;
    for (const XMLElement* f : Children(doc_.model(), "ForceSet", "objects")) {
      const std::string type = f->Name();
      if (type.find("Muscle") == std::string::npos) continue;
      const std::string name = f->Attribute("name") ? f->Attribute("name") : "";
      const bool this_side = name.size() > suffix.size() &&
                             name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
      const std::string base = this_side ? name.substr(0, name.size() - suffix.size()) : name;
      const char* group = this_side ? MuscleGroupOf(base) : nullptr;
      std::vector<GenuPoint> pts;
      const XMLElement* path = f->FirstChildElement("GeometryPath");
      for (const XMLElement* p : Children(path, "PathPointSet", "objects")) {
        if (group && p->Name() != std::string("PathPoint")) {
          Unsupported("muscle " + name + ": " + p->Name() + " " +
                      (p->Attribute("name") ? p->Attribute("name") : "") +
                      " treated as a fixed path point at its location");
        }
        pts.push_back(Point(doc_.Text(p, "socket_parent_frame"), doc_.Vector3(p, "location"), p));
      }
      if (!group) {
        bool femur = false, shank = false;
        for (const GenuPoint& g : pts) {
          femur = femur || g.body == kFemur || g.body == kPelvis;
          shank = shank || g.body == kTibia || g.body == kPatella || g.body == kFoot;
        }
        const bool knee_crossing = femur && shank;
        if (this_side || knee_crossing) {
          Unsupported("muscle " + name + " (" + type + ")" +
                      (knee_crossing ? ", crosses the knee," : "") +
                      " not mapped: genu's muscle groups are the quadriceps, hamstrings and "
                      "gastrocnemius (MODEL.md 5.2)");
        } else {
          Unsupported("muscle " + name + ": other side, not mapped");
        }
        continue;
      }
      if (pts.size() < 2 ||
          std::any_of(pts.begin(), pts.end(), [](const GenuPoint& g) { return g.body < 0; })) {
        Unsupported("muscle " + name +
                    ": a path point on a body genu does not represent; not mapped");
        continue;
      }
      // Genu's straight line: the segment that enters the path's last body.
      size_t first_last = pts.size() - 1;
      while (first_last > 0 && pts[first_last - 1].body == pts.back().body) --first_last;
      if (first_last == 0) {
        Unsupported("muscle " + name + ": every point on one body; not mapped");
        continue;
      }
      Fibre fib{
          base, group, pts[first_last - 1], pts[first_last], doc_.Number(f, "max_isometric_force"),
          {}};
      for (const XMLElement* w : Children(path, "PathWrapSet", "objects"))
        fib.wraps.push_back(doc_.Text(w, "wrap_object"));
      if (pts.size() > 2) {
        Unsupported("muscle " + name + ": " + std::to_string(pts.size()) +
                    "-point path; genu's line is its " + pts[first_last - 1].osim_body + " -> " +
                    pts[first_last].osim_body + " segment");
      }
      fibres.push_back(fib);
    }
    if (!fibres.empty()) {
      Unsupported(
          "muscles: fibre-tendon dynamics (Millard2012 etc.) not modelled; each fibre carries a "
          "fixed "
          "share (its max_isometric_force over its group's) of the group force genu prescribes or "
          "controls");
    }
    std::map<std::string, double> group_force;
    for (const Fibre& f : fibres) group_force[f.group] += f.max_force_N;
    std::ostringstream t;
    for (const Fibre& f : fibres) {
      t << "\n# " << f.name << ": " << f.origin.osim_body << " -> " << f.insertion.osim_body
        << "; max isometric force " << Num(f.max_force_N) << " N\n";
      t << "[subject.muscles." << f.name << "]\n";
      t << "group = " << Quote(f.group) << "\n";
      t << "origin_body = " << Quote(BodyName(f.origin.body)) << "\n";
      t << "origin_mm = " << Vec(f.origin.p, 1e3) << "\n";
      t << "insertion_body = " << Quote(BodyName(f.insertion.body)) << "\n";
      t << "insertion_mm = " << Vec(f.insertion.p, 1e3) << "\n";
      t << "share = " << Num(f.max_force_N / group_force[f.group]) << "\n";
    }
    muscle_toml_ = t.str();
    // Wrapping: genu wraps every fibre of a group over one cylinder about a body's Z axis. Per
    // group, the cylinder most fibres name (by share) when it is a cylinder parallel to Z.
    std::ostringstream w;
    for (const auto& [group, total] : group_force) {
      std::map<std::string, double> votes;
      for (const Fibre& f : fibres) {
        if (f.group == group) {
          for (const std::string& name : f.wraps) votes[name] += f.max_force_N;
        }
      }
      if (votes.empty()) continue;
      const std::string chosen = std::max_element(votes.begin(), votes.end(), [](auto& a, auto& b) {
                                   return a.second < b.second;
                                 })->first;
      for (const Fibre& f : fibres) {
        if (f.group != group) continue;
        for (const std::string& name : f.wraps) {
          if (name != chosen)
            Unsupported("muscle " + f.name + ": wrap object " + name +
                        " not modelled (genu wraps the " + group + " over " + chosen + ")");
        }
        if (std::find(f.wraps.begin(), f.wraps.end(), chosen) == f.wraps.end()) {
          Unsupported("muscle " + f.name + ": genu wraps it over " + chosen +
                      " with the rest of its group");
        }
      }
      auto it = wraps.find(chosen);
      if (it == wraps.end()) continue;
      const XMLElement* e = it->second.first;
      const std::string body = wrap_body_[chosen];
      auto gb = genu_body_.find(body);
      if (e->Name() != std::string("WrapCylinder") || gb == genu_body_.end()) {
        Unsupported("wrap object " + chosen + " (" + e->Name() + " on " + body +
                    "): genu wraps over cylinders on its bodies only; the " + group +
                    " run straight");
        continue;
      }
      const Pose X_bw = X_frame_[gb->second].Inverse() * it->second.second;
      const Eigen::Vector3d axis = X_bw.R.col(2);
      const double tilt_deg = std::acos(std::min(1.0, std::abs(axis.z()))) * kRadToDeg;
      if (tilt_deg > 1.0) {
        Unsupported("wrap object " + chosen + ": axis " + Num(tilt_deg) + " deg from the " +
                    BodyName(gb->second) + " Z axis; genu's cylinder runs along Z");
      }
      const std::string quadrant = doc_.Text(e, "quadrant");
      if (quadrant != "x" && quadrant != "+x" && quadrant != "all") {
        Unsupported("wrap object " + chosen + ": quadrant \"" + quadrant +
                    "\"; genu's cylinder wraps over its +X (anterior) face");
      }
      Unsupported("wrap object " + chosen + ": finite length " +
                  Num(1e3 * doc_.Number(e, "length")) +
                  " mm not modelled (genu's cylinder is infinite)");
      w << "\n# " << chosen << " (WrapCylinder on " << body << ", quadrant " << quadrant << ")\n";
      w << "[subject.wrapping." << chosen << "]\n";
      w << "enabled = true\n";
      w << "group = " << Quote(group) << "\n";
      w << "body = " << Quote(BodyName(gb->second)) << "\n";
      w << "center_mm = " << Vec(X_bw.p, 1e3) << "\n";
      w << "radius_mm = " << Num(1e3 * doc_.Number(e, "radius")) << "\n";
    }
    wrapping_toml_ = w.str();
  }

  // The Smith2018 contact meshes => genu's mesh implant (docs/implant_mesh.md).
  void Contact() {
    std::map<std::string, const XMLElement*> meshes;
    for (const XMLElement* m : Children(doc_.model(), "ContactGeometrySet", "objects")) {
      if (m->Name() != std::string("Smith2018ContactMesh")) {
        Unsupported(std::string("contact geometry ") + m->Name() + " " +
                    (m->Attribute("name") ? m->Attribute("name") : "") + " not mapped");
        continue;
      }
      meshes[m->Attribute("name") ? m->Attribute("name") : ""] = m;
    }
    std::optional<double> E, nu, thickness;
    for (const auto& [name, m] : meshes) {
      const std::string frame = skeleton_.Resolve(doc_.Text(m, "socket_frame"), "", m);
      const std::string body = skeleton_.BodyOf(frame);
      auto gb = genu_body_.find(body);
      const double e = doc_.Number(m, "elastic_modulus"), v = doc_.Number(m, "poissons_ratio"),
                   h = doc_.Number(m, "thickness");
      if (gb == genu_body_.end() ||
          (gb->second != kFemur && gb->second != kTibia && gb->second != kPatella)) {
        Unsupported("contact mesh " + name + " on " + body +
                    ": not a femoral, tibial or patellar component");
        continue;
      }
      if (m->FirstChildElement("scale_factors")) {
        const Eigen::Vector3d s = doc_.Vector3(m, "scale_factors");
        if ((s - Eigen::Vector3d::Ones()).norm() > 1e-12)
          doc_.Fail(m->FirstChildElement("scale_factors"),
                    "only scale factors 1 1 1 are understood");
      }
      const std::string file = doc_.Text(m, "mesh_file");
      const fs::path dir = fs::path(doc_.path()).parent_path();
      fs::path found;
      for (const fs::path& candidate : {dir / file, dir / "Geometry" / file}) {
        if (fs::exists(candidate)) {
          found = candidate;
          break;
        }
      }
      if (found.empty()) {
        Unsupported("contact mesh " + name + ": file \"" + file +
                    "\" not found next to the model or in its Geometry folder");
        continue;
      }
      // Meshes stay in the joint frames: the mesh implant derives its component frames from them.
      const Pose X_genu_file = X_joint_[gb->second].Inverse() * skeleton_.FramePose(frame);
      auto load = [&](const fs::path& p) {
        TriangleMesh mesh = ReadStl(p.string());
        for (Eigen::Vector3d& c : mesh.corners) c = X_genu_file * c;
        return mesh;
      };
      if (E && (*E != e || *nu != v || *thickness != h)) {
        Unsupported(
            "contact mesh " + name +
            ": material differs from the other meshes'; genu uses one material (the first)");
      }
      if (!E) {
        E = e;
        nu = v;
        thickness = h;
      }
      if (gb->second == kFemur) {
        out_.meshes.emplace_back("femoral_component.stl", load(found));
        femur_mesh_ = "meshes/femoral_component.stl";
      } else if (gb->second == kPatella) {
        out_.meshes.emplace_back("patellar_button.stl", load(found));
        patella_mesh_ = "meshes/patellar_button.stl";
      } else {
        // Genu wants each plateau as its own surface: split at the area-weighted mean ML position.
        const TriangleMesh insert = load(found);
        double area = 0.0, z = 0.0;
        for (int t = 0; t < insert.num_triangles(); ++t) {
          const double a = insert.Area(t);
          area += a;
          z += a * (insert.corner(t, 0).z() + insert.corner(t, 1).z() + insert.corner(t, 2).z()) /
               3.0;
        }
        const double z_split = z / area;
        TriangleMesh lateral, medial;
        for (int t = 0; t < insert.num_triangles(); ++t) {
          const double zc =
              (insert.corner(t, 0).z() + insert.corner(t, 1).z() + insert.corner(t, 2).z()) / 3.0;
          TriangleMesh& half = zc > z_split ? lateral : medial;
          for (int k = 0; k < 3; ++k) half.corners.push_back(insert.corner(t, k));
        }
        out_.meshes.emplace_back("insert_lateral.stl", lateral);
        out_.meshes.emplace_back("insert_medial.stl", medial);
        insert_split_mm_ = 1e3 * z_split;
        has_insert_ = true;
        // The insert's solid (its underside is the tray plane), when it sits beside the contact
        // surface as "<name> decimated.stl" (the JAM naming).
        std::string stem = found.filename().string();
        const std::string tag = " contact.stl";
        if (stem.size() > tag.size() &&
            stem.compare(stem.size() - tag.size(), tag.size(), tag) == 0) {
          const fs::path solid =
              found.parent_path() / (stem.substr(0, stem.size() - tag.size()) + " decimated.stl");
          if (fs::exists(solid)) {
            out_.meshes.emplace_back("insert_solid.stl", load(solid));
            insert_base_ = "meshes/insert_solid.stl";
          }
        }
      }
    }
    if (E) {
      material_e_mpa_ = *E * 1e-6;
      material_nu_ = *nu;
      material_thickness_mm_ = *thickness * 1e3;
      Unsupported("contact: Smith2018 layer thickness " + Num(material_thickness_mm_) +
                  " mm not used (genu measures the polyethylene thickness on the meshes, "
                  "docs/implant_mesh.md)");
    }
  }

  void OtherForces() {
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
      Unsupported(std::string("force ") + (f->Attribute("name") ? f->Attribute("name") : "") +
                  " (" + type + ") not mapped");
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
      Unsupported(
          "joints held at their default coordinates (bodies composed or not represented): " + held);
    }
  }

  void WriteTexts() {
    const std::string src = fs::path(doc_.path()).filename().string();
    std::ostringstream s;
    s << "# Subject " << out_.model_name << ", imported from " << src
      << " by genu import-osim (docs/osim_import.md).\n"
      << "# Frames: genu's femur, tibia, patella, foot and pelvis are the OpenSim joint frames of "
         "the knee, the\n"
      << "# patellofemoral joint, the ankle and the hip at the model's default pose (X anterior, Y "
         "superior, Z\n"
      << "# lateral); millimetres.\n\n";
    s << "[subject]\nname = " << Quote(out_.model_name) << "\n";
    s << "body_mass_kg = " << Num(total_mass_kg_) << "\n";
    s << "height_m = " << Num(height_m_)
      << (options_.height_m > 0.0
              ? "\n"
              : "  # estimated: (thigh + shank) / (0.245 + 0.246), Winter 2009\n");
    s << "\n[subject.landmarks]\n";
    s << "hip_center_femur_mm = " << Vec(hip_in_femur_, 1e3) << "\n";
    s << "ankle_center_tibia_mm = " << Vec(ankle_in_tibia_, 1e3) << "\n";
    s << "foot_ground_point_foot_mm = " << Vec(foot_ground_, 1e3)
      << "  # midway between the heel (calcaneus origin) and the toes' joint\n";
    auto segment = [&](int b, const std::string& what, double share) {
      const Composite& c = segments_[b];
      s << "\n# " << what << "\n[subject.segments." << BodyName(b) << "]\n";
      s << "mass_fraction = " << Num(share * c.mass_kg / total_mass_kg_) << "\n";
      s << "com_mm = " << Vec(c.com, 1e3) << "\n";
      const Eigen::Vector3d k(std::sqrt(c.inertia(0, 0) / c.mass_kg),
                              std::sqrt(c.inertia(1, 1) / c.mass_kg),
                              std::sqrt(c.inertia(2, 2) / c.mass_kg));
      s << "gyration_radii_mm = " << Vec(k, 1e3) << "\n";
      const double off = std::max(
          {std::abs(c.inertia(0, 1)), std::abs(c.inertia(0, 2)), std::abs(c.inertia(1, 2))});
      if (off > 1e-9 * c.inertia.diagonal().maxCoeff()) {
        Unsupported(std::string("segment ") + BodyName(b) + ": products of inertia up to " +
                    Num(off) + " kg m^2 dropped (" +
                    Num(100.0 * off / c.inertia.diagonal().maxCoeff()) +
                    " % of the largest moment); genu takes radii of gyration about the frame axes");
      }
    };
    std::string foot_names, hat_names;
    for (const std::string& b : foot_parts_) foot_names += (foot_names.empty() ? "" : " + ") + b;
    for (const std::string& b : hat_) hat_names += (hat_names.empty() ? "" : " + ") + b;
    segment(kFoot, foot_names, 1.0);
    segment(kTibia, tibia_, 1.0);
    segment(kFemur, femur_, 1.0);
    segment(kPatella, patella_, 1.0);
    segment(kPelvis,
            "head-arms-trunk: " + hat_names +
                "; half its mass (one leg's share, docs/reference_subject.md), COM and radii of "
                "the whole",
            0.5);
    const Eigen::Matrix<double, kNq, 1>& q = out_.q_default;
    s << "\n# The .osim default pose in genu's coordinates (docs/frames.md): the slack lengths "
         "hold there.\n";
    s << "[subject.reference_pose]\nsource = \"given\"\n";
    s << "knee_angles_deg = " << Vec(q.segment<3>(kKneeFlexion), kRadToDeg) << "\n";
    s << "knee_translation_mm = " << Vec(q.segment<3>(kKneeTx), 1e3) << "\n";
    s << "pf_angles_deg = " << Vec(q.segment<3>(kPfFlexion), kRadToDeg) << "\n";
    s << "pf_translation_mm = " << Vec(q.segment<3>(kPfTx), 1e3) << "\n";
    s << "\n# Ligaments: Blankevoort1991Ligament bundles. stiffness = linear_stiffness / "
         "slack_length;\n"
      << "# reference_pose_strain = the path length at the default pose / slack_length - 1; e1 = "
         "transition_strain / 2.\n";
    s << ligament_toml_;
    s << "\n# Muscles: the knee's quadriceps, hamstrings and gastrocnemius; the line of each is "
         "the path segment\n"
      << "# that enters its insertion body. share = max_isometric_force / the group's sum.\n";
    s << muscle_toml_;
    s << wrapping_toml_;
    out_.subject_toml = s.str();

    std::ostringstream im;
    im << "# Implant of " << out_.model_name << ", imported from " << src
       << " by genu import-osim: the Smith2018 contact meshes,\n"
       << "# re-expressed in genu's body frames (meshes/), as a mesh implant "
          "(docs/implant_mesh.md).\n";
    im << "[implant]\ntype = \"mesh\"\nfamily = \"pcr\"\nstl_unit = \"m\"\nfile_axes = \"+x +y "
          "+z\"\n";
    im << "\n[implant.femur]\nstl_file = " << Quote(femur_mesh_) << "\n";
    im << "\n[implant.insert]\nlateral_stl_file = " << Quote(insert_lateral())
       << "\nmedial_stl_file = " << Quote(insert_medial())
       << "  # split at z = " << Num(insert_split_mm_) << " mm in the tibia frame\n";
    im << "base_stl_file = " << Quote(insert_base_) << "\n";
    if (fit_.trochlea_fit_degree > 0) {
      im << "\n# The template's degree leaves a residual above its tolerance on this component.\n"
         << "[implant.trochlea]\nfit_degree = " << fit_.trochlea_fit_degree << "\n";
    }
    im << "\n[implant.patella]\nstl_file = " << Quote(patella_mesh_) << "\n";
    if (material_e_mpa_ > 0.0) {
      im << "\n# Smith2018ContactMesh material (its " << Num(material_thickness_mm_)
         << " mm layer: genu measures the meshes)\n";
      im << "[implant.material]\nyoungs_modulus_mpa = " << Num(material_e_mpa_)
         << "\npoisson_ratio = " << Num(material_nu_) << "\n";
    }
    im << "\n# The tray's orientation in the tibia (the OpenSim knee frame) as genu's placement:\n"
       << "# R_TI = R_y(rotation) R_x(-varus) R_z(slope). The femoral and patellar meshes carry "
          "theirs.\n"
       << "[implant.placement]\ntibial_slope_deg = " << Num(fit_.slope_deg)
       << "\ntibial_varus_deg = " << Num(fit_.varus_deg)
       << "\ntibial_rotation_deg = " << Num(fit_.rotation_deg)
       << "\nfemoral_rotation_deg = 0.0\npatellar_height_mm = 0.0\n";
    out_.implant_toml = im.str();
    const bool implant = !femur_mesh_.empty() && has_insert_ && !patella_mesh_.empty();
    if (!implant && !options_.parametric_implant) {
      std::string why;
      for (const std::string& line : out_.unsupported) {
        if (line.rfind("contact mesh ", 0) == 0) why += "; " + line;
      }
      throw OsimError(doc_.path() +
                      ": the model lacks a femoral, tibial or patellar Smith2018ContactMesh" + why +
                      " (give the mesh files, or pass --parametric-implant to import it on "
                      "genu's default parametric implant)");
    }
    if (!implant) {
      out_.implant_toml.clear();
      Unsupported(
          "implant: the model lacks a femoral, tibial or patellar Smith2018ContactMesh; no "
          "implant.toml is written and run.toml uses genu's default parametric implant");
    }

    std::ostringstream run;
    run << "# Run file for " << out_.model_name
        << " (genu import-osim): the subject (subject.toml) and the implant\n"
        << "# (implant.toml) in one configuration, over the default activity and solver settings.\n"
        << "#   genu simulate run.toml -o " << out_.model_name << ".h5\n\n";
    run << out_.subject_toml << (implant ? "\n" + out_.implant_toml : std::string());
    out_.run_toml = run.str();

    std::ostringstream r;
    r << "genu import-osim report for " << doc_.path() << "\n";
    r << "model " << out_.model_name << ": " << skeleton_.body_order().size() << " bodies, "
      << joints_seen_.size() << " joints, total mass " << Num(total_mass_kg_) << " kg\n";
    r << "default pose in genu coordinates: knee flexion/adduction/rotation "
      << Vec(q.segment<3>(kKneeFlexion), kRadToDeg) << " deg, femur origin in tibia "
      << Vec(q.segment<3>(kKneeTx), 1e3) << " mm; patella "
      << Vec(q.segment<3>(kPfFlexion), kRadToDeg) << " deg, " << Vec(q.segment<3>(kPfTx), 1e3)
      << " mm\n";
    r << "ligament bundles imported: " << out_.ligaments.size() << "\n";
    for (const OsimBundle& b : out_.ligaments) {
      r << "  " << b.name << ": default length " << Num(1e3 * b.default_length_m) << " mm, slack "
        << Num(1e3 * b.slack_length_m) << " mm, strain "
        << Num(b.default_length_m / b.slack_length_m - 1.0);
      if (b.frozen_length_m > 0.0) r << ", held " << Num(1e3 * b.frozen_length_m) << " mm";
      if (b.wrapped_length_m > b.default_length_m) {
        r << ", path around its wrap object " << Num(1e3 * b.wrapped_length_m) << " mm (strain "
          << Num(b.wrapped_length_m / b.slack_length_m - 1.0)
          << ", kept by genu's straight bundle)";
      }
      r << "\n";
    }
    r << "not represented or approximated (" << out_.unsupported.size() << "):\n";
    for (const std::string& u : out_.unsupported) r << "  " << u << "\n";
    out_.report = r.str();
  }

  std::string insert_lateral() const { return has_insert_ ? "meshes/insert_lateral.stl" : ""; }
  std::string insert_medial() const { return has_insert_ ? "meshes/insert_medial.stl" : ""; }

  Document doc_;
  Skeleton skeleton_;
  OsimImportOptions options_;
  OsimImport out_;
  std::string femur_, tibia_, patella_, talus_, pelvis_;
  std::vector<std::string> foot_parts_, hat_, joints_seen_;
  std::map<std::string, int> genu_body_;
  std::map<std::string, std::string> wrap_body_;
  ImplantFit fit_;
  std::array<Pose, kNumBodies> component_;
  std::array<Pose, kNumBodies> X_joint_;  // the OpenSim joint frames in ground, default pose
  std::array<Pose, kNumBodies> X_frame_;  // genu body frames in ground at the default pose
  std::array<Composite, kNumBodies> segments_;
  Eigen::Vector3d hip_in_femur_, ankle_in_tibia_, foot_ground_;
  double total_mass_kg_ = 0.0, height_m_ = 0.0;
  std::string ligament_toml_, muscle_toml_, wrapping_toml_;
  std::string femur_mesh_, patella_mesh_, insert_base_;
  double insert_split_mm_ = 0.0;
  bool has_insert_ = false;
  double material_e_mpa_ = 0.0, material_nu_ = 0.0, material_thickness_mm_ = 0.0;
};

}  // namespace

OsimImport ImportOsim(const std::string& osim_path, const OsimImportOptions& options) {
  if (options.side != "r") {
    throw OsimError(osim_path + ": side \"" + options.side +
                    "\": only the right knee (\"r\") is imported so far");
  }
  ImplantFit fit;
  OsimImport joint_frames = Importer(osim_path, options, fit).Run();
  bool complete = false;
  for (const auto& [name, mesh] : joint_frames.meshes) complete |= name == "patellar_button.stl";
  if (!complete || joint_frames.meshes.size() < 4) return joint_frames;

  // The mesh implant derives its component frames from the meshes (docs/implant_mesh.md); genu's
  // femur and patella are those frames, the tibia keeps the OpenSim knee frame's axes with the
  // tray's origin, and the tray's orientation becomes the placement angles. The subject is then
  // imported again in these frames. The trochlea's fit degree is raised to the template's
  // maximum when the default does not fit.
  static std::atomic<int> scratch_count{0};
  const fs::path scratch =
      fs::temp_directory_path() /
      ("genu_import_osim_" + std::to_string(getpid()) + "_" + std::to_string(scratch_count++));
  MeshImplant implant;
  std::string failure;
  for (const int degree : {0, 12}) {
    try {
      fit.trochlea_fit_degree = degree;
      const OsimImport attempt =
          degree == 0 ? joint_frames : Importer(osim_path, options, fit).Run();
      WriteOsimImport(attempt, scratch.string());
      Config c = Config::Defaults();
      c.MergeFile((scratch / "implant.toml").string());
      implant = BuildMeshImplant(MeshImplantParamsFromConfig(c));
      failure.clear();
      break;
    } catch (const std::exception& e) {
      failure = e.what();
    }
  }
  std::error_code ec;
  fs::remove_all(scratch, ec);
  if (!failure.empty()) {
    const std::string line = "implant: the mesh implant cannot be built from the meshes (" +
                             failure + "); the subject keeps the OpenSim joint frames";
    joint_frames.unsupported.push_back(line);
    joint_frames.report += "  " + line + "\n";
    return joint_frames;
  }
  auto pose = [](const ComponentFrame& f) { return Pose{f.R_GX, f.p_GoXo_G}; };
  fit.component[kFemur] = pose(implant.femur);
  fit.component[kPatella] = pose(implant.patella);
  fit.component[kTibia] = Pose{Eigen::Matrix3d::Identity(), implant.insert.p_GoXo_G};
  fit.component[kInsert] = pose(implant.insert);
  const Eigen::Vector3d tray = GroodSuntayAngles(implant.insert.R_GX);  // (slope, -varus, rotation)
  auto deg = [](double rad) { return std::abs(rad) < 1e-12 ? 0.0 : rad * kRadToDeg; };
  fit.slope_deg = deg(tray[0]);
  fit.varus_deg = -deg(tray[1]);
  fit.rotation_deg = deg(tray[2]);
  const std::array<Pose, kNumBodies>& component = fit.component;
  OsimImport out = Importer(osim_path, options, fit).Run();
  std::ostringstream r;
  r << "genu frames in the OpenSim joint frames (femur, patella: the mesh implant's component "
       "frames; tibia: the knee frame's axes at the tray's origin):\n";
  const std::pair<const char*, int> bodies[] = {
      {"femur", kFemur}, {"tibia", kTibia}, {"patella", kPatella}};
  for (const auto& [name, b] : bodies) {
    const double angle = Eigen::AngleAxisd(component[b].R).angle() * kRadToDeg;
    r << "  " << name << ": origin " << Vec(component[b].p, 1e3) << " mm, rotated " << Num(angle)
      << " deg\n";
  }
  r << "tray placement: slope " << Num(fit.slope_deg) << " deg, varus " << Num(fit.varus_deg)
    << " deg, rotation " << Num(fit.rotation_deg) << " deg\n";
  r << DescribeMeshImplant(implant);
  out.report += r.str();
  return out;
}

void WriteOsimImport(const OsimImport& imported, const std::string& out_dir) {
  const fs::path dir(out_dir);
  std::error_code ec;
  fs::create_directories(dir / "meshes", ec);
  if (ec) throw std::runtime_error(out_dir + ": cannot create the directory: " + ec.message());
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream out(dir / name);
    out << text;
    if (!out) throw std::runtime_error((dir / name).string() + ": cannot write");
  };
  write("subject.toml", imported.subject_toml);
  if (!imported.implant_toml.empty()) write("implant.toml", imported.implant_toml);
  write("run.toml", imported.run_toml);
  write("import_report.txt", imported.report);
  for (const auto& [name, mesh] : imported.meshes)
    WriteBinaryStl((dir / "meshes" / name).string(), mesh);
}

}  // namespace genu
