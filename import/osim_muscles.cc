// The knee's muscles => [subject.muscles.<name>] (a straight line and a share of its group's
// force); each group's wrap cylinder => [subject.wrapping.<name>]
#include "import/osim_importer.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace genu::osim_detail {

namespace {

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

}  // namespace

void Importer::Muscles() {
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
    t << "group = " << TomlString(f.group) << "\n";
    t << "origin_body = " << TomlString(BodyName(f.origin.body)) << "\n";
    t << "origin_mm = " << Vec(f.origin.p, 1e3) << "\n";
    t << "insertion_body = " << TomlString(BodyName(f.insertion.body)) << "\n";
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
    const double tilt_deg = std::acos(std::min(1.0, std::abs(axis.z()))) * kDegPerRad;
    if (tilt_deg > 1.0) {
      Unsupported("wrap object " + chosen + ": axis " + Num(tilt_deg) + " deg from the " +
                  BodyName(gb->second) + " Z axis; genu's cylinder runs along Z");
    }
    const std::string quadrant = doc_.Text(e, "quadrant");
    if (quadrant != "x" && quadrant != "+x" && quadrant != "all") {
      Unsupported("wrap object " + chosen + ": quadrant \"" + quadrant +
                  "\"; genu's cylinder wraps over its +X (anterior) face");
    }
    Unsupported("wrap object " + chosen + ": finite length " + Num(1e3 * doc_.Number(e, "length")) +
                " mm not modelled (genu's cylinder is infinite)");
    w << "\n# " << chosen << " (WrapCylinder on " << body << ", quadrant " << quadrant << ")\n";
    w << "[subject.wrapping." << chosen << "]\n";
    w << "enabled = true\n";
    w << "group = " << TomlString(group) << "\n";
    w << "body = " << TomlString(BodyName(gb->second)) << "\n";
    w << "center_mm = " << Vec(X_bw.p, 1e3) << "\n";
    w << "radius_mm = " << Num(1e3 * doc_.Number(e, "radius")) << "\n";
  }
  wrapping_toml_ = w.str();
}

}  // namespace genu::osim_detail
