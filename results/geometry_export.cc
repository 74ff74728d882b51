#include "results/geometry_export.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <stdexcept>

#include "engine/kinematics.h"
#include "engine/units.h"
#include "model/config.h"
#include "model/model_builder.h"

namespace genu {
namespace {

void WriteStl(const std::filesystem::path& path, const std::vector<Triangle>& tris,
              const std::string& name) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  char header[80] = {0};
  std::snprintf(header, sizeof header, "genu %s, ground frame, mm", name.c_str());
  out.write(header, 80);
  const std::uint32_t n = static_cast<std::uint32_t>(tris.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (const Triangle& t : tris) {
    Eigen::Vector3f normal = (t.b - t.a).cross(t.c - t.a);
    if (normal.norm() > 0) normal.normalize();
    const Eigen::Vector3f* vectors[4] = {&normal, &t.a, &t.b, &t.c};
    for (const Eigen::Vector3f* v : vectors)
      out.write(reinterpret_cast<const char*>(v->data()), 12);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
}

// Joins a grid of optional points (row-major, nu x nv) into triangles.
std::vector<Triangle> GridTriangles(const std::vector<Eigen::Vector3d>& p,
                                    const std::vector<bool>& have, int nu, int nv,
                                    const Eigen::Isometry3d& X_NB) {
  std::vector<Triangle> tris;
  auto at = [&](int i, int j) -> Eigen::Vector3f {
    return (X_NB * (1e3 * p[i * nv + j])).cast<float>();
  };
  for (int i = 0; i + 1 < nu; ++i) {
    for (int j = 0; j + 1 < nv; ++j) {
      if (!have[i * nv + j] || !have[(i + 1) * nv + j] || !have[i * nv + j + 1] ||
          !have[(i + 1) * nv + j + 1]) {
        continue;
      }
      tris.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      tris.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  return tris;
}

std::vector<Triangle> SurfaceTriangles(const PolynomialSurface& s, int n,
                                       const Eigen::Isometry3d& X_NB) {
  const double u0 = s.bounds.u_min, u1 = s.bounds.u_max, v0 = s.bounds.v_min, v1 = s.bounds.v_max;
  std::vector<Eigen::Vector3d> p(n * n);
  std::vector<bool> have(n * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double u = u0 + (u1 - u0) * i / (n - 1), v = v0 + (v1 - v0) * j / (n - 1);
      have[i * n + j] = s.hull.Contains(u, v);
      p[i * n + j] = s.p_BoSo_B + s.R_BS * s.Point_S(u, v);
    }
  }
  // Milli-metres are applied in GridTriangles; p is in metres of the body frame.
  return GridTriangles(p, have, n, n, X_NB);
}

// Bins a cloud on a chart (a, b) -> mean point per bin, then triangulates the bin grid.
std::vector<Triangle> CloudTriangles(const PointCloud& c, bool cylindrical, double bin_m,
                                     const Eigen::Isometry3d& X_NB) {
  auto chart = [&](int k, double& a, double& b) {
    if (cylindrical) {  // about the body's Z axis through its origin: (radius x angle, z)
      a = std::atan2(c.y[k], c.x[k]);
      b = c.z[k];
    } else {  // the Y-Z plane
      a = c.y[k];
      b = c.z[k];
    }
  };
  double a_min = 1e30, a_max = -1e30, b_min = 1e30, b_max = -1e30;
  for (int k = 0; k < c.size(); ++k) {
    double a, b;
    chart(k, a, b);
    a_min = std::min(a_min, a), a_max = std::max(a_max, a);
    b_min = std::min(b_min, b), b_max = std::max(b_max, b);
  }
  const double da = cylindrical ? bin_m / 0.03 : bin_m;  // ~30 mm radius for the angle bins
  const int na = std::max(2, int((a_max - a_min) / da) + 1);
  const int nb = std::max(2, int((b_max - b_min) / bin_m) + 1);
  std::vector<Eigen::Vector3d> sum(na * nb, Eigen::Vector3d::Zero());
  std::vector<int> count(na * nb, 0);
  for (int k = 0; k < c.size(); ++k) {
    double a, b;
    chart(k, a, b);
    const int i = std::min(na - 1, int((a - a_min) / da));
    const int j = std::min(nb - 1, int((b - b_min) / bin_m));
    sum[i * nb + j] += Eigen::Vector3d(c.x[k], c.y[k], c.z[k]);
    ++count[i * nb + j];
  }
  std::vector<bool> have(na * nb);
  for (int k = 0; k < na * nb; ++k) {
    have[k] = count[k] > 0;
    if (have[k]) sum[k] /= count[k];
  }
  return GridTriangles(sum, have, na, nb, X_NB);
}

size_t NearestSample(const std::vector<double>& t, double time_s) {
  size_t best = 0;
  for (size_t i = 1; i < t.size(); ++i) {
    if (std::abs(t[i] - time_s) < std::abs(t[best] - time_s)) best = i;
  }
  return best;
}

}  // namespace

Model ModelOfRun(const RunRecord& run) {
  Config config;
  config.MergeToml(run.config_toml, "the result file's configuration", true);
  config.AddMissingSharedKeys();  // a file from before the turning parts' keys
  return BuildModel(config);
}

VectorQ CoordinatesAtSample(const RunRecord& run, const Model& model, size_t i) {
  auto channel = [&](const char* name) -> double {
    const Channel* c = run.Find(name);
    if (!c || c->values.empty()) throw std::runtime_error(std::string("no channel ") + name);
    if (i >= c->values.size()) {
      throw std::runtime_error(std::string("channel ") + name + ": no sample " + std::to_string(i) +
                               " (it has " + std::to_string(c->values.size()) + ")");
    }
    return c->values[i];
  };
  // The bearing's and the pin's rotations (files written before they existed: 0).
  auto optional_channel = [&](const char* name) {
    const Channel* c = run.Find(name);
    return c && i < c->values.size() ? c->values[i] : 0.0;
  };
  VectorQ q = VectorQ::Zero();
  q[kBearingRotation] = optional_channel("bearing_rotation_deg") * kRadPerDeg;
  q[kPinRotation] = optional_channel("pin_rotation_deg") * kRadPerDeg;
  q[kKneeFlexion] = channel("flexion_deg") * kRadPerDeg;
  q[kKneeAdduction] = -channel("varus_deg") * kRadPerDeg;
  q[kKneeRotation] = channel("internal_rotation_deg") * kRadPerDeg;
  // The femur's channels are in the insert frame, which the bearing turns on the tray about
  // the tray's Y axis through its axis point a: p_Tray = a + R_y (p_I - a).
  const Eigen::Vector3d p_IF(channel("femur_ap_mm"), channel("femur_si_mm"),
                             channel("femur_ml_mm"));
  const Eigen::Vector3d a = model.bearing.p_TrayoAxis_Tray;
  const Eigen::Vector3d p_TrayF =
      a + Eigen::AngleAxisd(q[kBearingRotation], Eigen::Vector3d::UnitY()) * (1e-3 * p_IF - a);
  const Eigen::Vector3d p_TF = model.p_ToIo_T + model.R_TI * p_TrayF;
  q.segment<3>(kKneeTx) = p_TF;
  q[kPfFlexion] = channel("patella_flexion_deg") * kRadPerDeg;
  q[kPfTilt] = channel("patella_tilt_deg") * kRadPerDeg;
  q[kPfSpin] = channel("patella_spin_deg") * kRadPerDeg;
  q[kPfTx] = 1e-3 * channel("patella_ap_mm");
  q[kPfTy] = 1e-3 * channel("patella_si_mm");
  q[kPfTz] = 1e-3 * channel("patella_ml_shift_mm");
  return q;
}

BodyPosesMm PosesAt(const Model& model, const VectorQ& q, double time_s) {
  std::array<Mat3<double>, kNumBodies> R;
  std::array<Vec3<double>, kNumBodies> p;
  BodyPoses<double>(model, q.data(), time_s, R, p);
  BodyPosesMm X_NB;
  for (int b = 0; b < kNumBodies; ++b) {
    Eigen::Matrix3d Rb;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) Rb(r, c) = R[b].m[r][c];
    }
    X_NB[b] = Eigen::Isometry3d::Identity();
    X_NB[b].linear() = Rb;
    X_NB[b].translation() = 1e3 * Eigen::Vector3d(p[b].x, p[b].y, p[b].z);  // mm
  }
  return X_NB;
}

std::vector<ComponentMesh> ComponentMeshes(const Model& model, const BodyPosesMm& X_NB,
                                           double coarsening) {
  // At coarsening 1: 80 x 80 surface grids and 1 mm cloud bins (the CAD export).
  const int grid = std::max(8, static_cast<int>(std::lround(80 / coarsening)));
  const double bin_m = 1.0e-3 * coarsening;
  std::vector<ComponentMesh> meshes;
  for (const ContactPair& pair : model.contacts) {
    const bool condyle = pair.cloud_body == kFemur;
    meshes.push_back({std::string(BodyName(pair.cloud_body)) + "_" + pair.name, pair.cloud_body,
                      CloudTriangles(pair.cloud, condyle, bin_m, X_NB[pair.cloud_body])});
    meshes.push_back({std::string(BodyName(pair.surface_body)) + "_" + pair.name, pair.surface_body,
                      SurfaceTriangles(pair.surface, grid, X_NB[pair.surface_body])});
  }
  return meshes;
}

std::vector<ExportedPart> ExportGeometry(const RunRecord& run, double time_s,
                                         const std::string& folder, double* sample_time_s) {
  const Model model = ModelOfRun(run);

  // The coordinates at the nearest recorded sample, from the channels that carry them.
  const Channel* time = run.Find("time_s");
  if (!time || time->values.empty()) throw std::runtime_error("no channel time_s");
  const size_t i = NearestSample(time->values, time_s);
  if (sample_time_s) *sample_time_s = time->values[i];
  const BodyPosesMm X_NB = PosesAt(model, CoordinatesAtSample(run, model, i), time->values[i]);

  // GridTriangles scales body-frame metres to mm before applying X_NB (mm).
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (!std::filesystem::is_directory(folder)) {
    throw std::runtime_error("cannot create the output folder " + folder);
  }
  const std::filesystem::path dir(folder);
  std::vector<ExportedPart> parts;
  for (const ComponentMesh& mesh : ComponentMeshes(model, X_NB, 1.0)) {
    const std::string file = mesh.name + ".stl";
    WriteStl(dir / file, mesh.triangles, file);
    parts.push_back({file, static_cast<int>(mesh.triangles.size())});
  }
  std::ofstream json(dir / "transforms.json");
  json << "{\"time_s\": " << time->values[i] << ", \"units\": \"mm\", \"frame\": \"ground\","
       << " \"bodies\": {";
  for (int b = 0; b < kNumBodies; ++b) {
    json << (b ? ", " : "") << "\"" << BodyName(b) << "\": [";
    const Eigen::Matrix4d T = X_NB[b].matrix();
    for (int r = 0; r < 4; ++r) {
      json << (r ? ", " : "") << "[";
      for (int c = 0; c < 4; ++c) json << (c ? ", " : "") << T(r, c);
      json << "]";
    }
    json << "]";
  }
  json << "}}\n";
  return parts;
}

}  // namespace genu
