// Smith2018ContactMesh => meshes/*.stl in genu's body frames (the insert split into its two
// plateaus) and the implant's material
#include "import/osim_importer.h"

#include <filesystem>
#include <optional>

#include "model/stl.h"

namespace genu::osim_detail {

namespace fs = std::filesystem;

void Importer::Contact() {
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
        doc_.Fail(m->FirstChildElement("scale_factors"), "only scale factors 1 1 1 are understood");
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
      Unsupported("contact mesh " + name +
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
        z +=
            a * (insert.corner(t, 0).z() + insert.corner(t, 1).z() + insert.corner(t, 2).z()) / 3.0;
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

}  // namespace genu::osim_detail
