// .osim file => OsimImport: the model imported in the OpenSim joint frames, then again in the
// mesh implant's component frames when the implant can be built from its meshes
#include "import/osim.h"

#include <unistd.h>

#include <Eigen/Geometry>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "import/osim_importer.h"
#include "model/config.h"
#include "model/implant_mesh.h"

namespace genu {
namespace {

namespace fs = std::filesystem;

using osim_detail::GroodSuntayAngles;
using osim_detail::ImplantFit;
using osim_detail::Importer;
using osim_detail::Num;
using osim_detail::Pose;
using osim_detail::Vec;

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
  auto deg = [](double rad) { return std::abs(rad) < 1e-12 ? 0.0 : rad * kDegPerRad; };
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
    const double angle = Eigen::AngleAxisd(component[b].R).angle() * kDegPerRad;
    r << "  " << name << ": origin " << Vec(component[b].p, 1e3) << " mm, rotated " << Num(angle)
      << " deg\n";
  }
  r << "tray placement: slope " << Num(fit.slope_deg) << " deg, varus " << Num(fit.varus_deg)
    << " deg, rotation " << Num(fit.rotation_deg) << " deg\n";
  r << DescribeMeshImplant(implant);
  out.report += r.str();
  return out;
}

}  // namespace genu
