#include "model/mesh_steps.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "model/surface_fit.h"

namespace genu::mesh_detail {

std::string Mm(double v_m, int precision) {
  std::ostringstream s;
  s.precision(precision);
  s << std::fixed << v_m / kMetresPerMm << " mm";
  return s.str();
}

[[noreturn]] void Refuse(const MeshFileKey& file, const std::string& what) {
  throw ConfigError(file.Describe() + ": " + what);
}

TriangleMesh ReadMesh(const MeshFileKey& file, const MeshImplantParams& p) {
  TriangleMesh mesh;
  try {
    mesh = ReadStl(file.path, p.metres_per_unit);
  } catch (const StlError& e) {
    throw ConfigError(file.Describe() + ": " + e.what());
  }
  // A knee component spans millimetres to centimetres: a mesh far outside that was read in the
  // wrong unit (and would be sampled into millions of points).
  Eigen::Vector3d lo = mesh.corners[0], hi = mesh.corners[0];
  for (const Eigen::Vector3d& c : mesh.corners) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  const double extent = (hi - lo).maxCoeff();
  constexpr double kMinExtent = 5.0 * kMetresPerMm, kMaxExtent = 300.0 * kMetresPerMm;
  if (extent < kMinExtent || extent > kMaxExtent) {
    std::string hint;
    for (const char* unit : {"mm", "cm", "m", "in"}) {
      const double e = extent / p.metres_per_unit * MetresPerUnit(unit);
      if (e >= kMinExtent && e <= kMaxExtent) {
        hint = std::string("; are the units ") + unit + "? set implant.stl_unit = \"" + unit + "\"";
        break;
      }
    }
    Refuse(file, "the component spans " + Mm(extent, 1) + " (its largest side, at " +
                     std::to_string(p.metres_per_unit) +
                     " m per file unit: implant.stl_unit), outside the 5 mm to 300 mm of a knee "
                     "component" +
                     hint);
  }
  for (Eigen::Vector3d& c : mesh.corners) c = p.A_GFile * c;
  return mesh;
}

TriangleMesh Transformed(const TriangleMesh& mesh_G, const ComponentFrame& frame) {
  TriangleMesh out;
  out.corners.reserve(mesh_G.corners.size());
  for (const Eigen::Vector3d& c : mesh_G.corners) {
    out.corners.push_back(frame.R_GX.transpose() * (c - frame.p_GoXo_G));
  }
  return out;
}

Eigen::Vector3d OrthogonalTo(const Eigen::Vector3d& a, const Eigen::Vector3d& n) {
  return (a - a.dot(n) * n).normalized();
}

std::vector<Sample> SubTriangleSamples(const TriangleMesh& mesh, double spacing_m) {
  std::vector<Sample> out;
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d a = mesh.corner(t, 0), b = mesh.corner(t, 1), c = mesh.corner(t, 2);
    const Eigen::Vector3d area_vector = mesh.AreaVector(t);
    const double area = area_vector.norm();
    if (!(area > 0.0)) continue;
    const Eigen::Vector3d n = area_vector / area;
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int k = std::max(1, static_cast<int>(std::ceil(longest / spacing_m)));
    const Eigen::Vector3d e1 = (b - a) / k, e2 = (c - a) / k;
    const double share = area / (k * k);
    for (int i = 0; i < k; ++i) {
      for (int j = 0; i + j < k; ++j) {
        out.push_back({a + (i + 1.0 / 3) * e1 + (j + 1.0 / 3) * e2, n, share});
        if (i + j < k - 1) out.push_back({a + (i + 2.0 / 3) * e1 + (j + 2.0 / 3) * e2, n, share});
      }
    }
  }
  return out;
}

PointCloud BinnedCloud(const std::vector<Sample>& samples, double spacing_m) {
  struct Cell {
    Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
    double area = 0.0;
    std::vector<int> members;
  };
  std::map<std::tuple<long, long, long>, Cell> cells;
  for (int i = 0; i < static_cast<int>(samples.size()); ++i) {
    const Eigen::Vector3d& p = samples[i].p;
    const auto key = std::make_tuple(static_cast<long>(std::floor(p.x() / spacing_m)),
                                     static_cast<long>(std::floor(p.y() / spacing_m)),
                                     static_cast<long>(std::floor(p.z() / spacing_m)));
    Cell& cell = cells[key];
    cell.weighted += samples[i].area * p;
    cell.area += samples[i].area;
    cell.members.push_back(i);
  }
  PointCloud cloud;
  for (const auto& [key, cell] : cells) {
    const Eigen::Vector3d mean = cell.weighted / cell.area;
    int best = cell.members.front();
    for (int i : cell.members) {
      if ((samples[i].p - mean).squaredNorm() < (samples[best].p - mean).squaredNorm()) best = i;
    }
    cloud.Add(samples[best].p.x(), samples[best].p.y(), samples[best].p.z(), cell.area);
  }
  return cloud;
}

bool FitFacetCenter(const std::vector<Sample>& s, Eigen::Vector2d* center, double* radius) {
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  double area = 0.0;
  for (const Sample& p : s) {
    const Eigen::Vector2d m = p.normal.head<2>().normalized();
    const Eigen::Matrix2d P = Eigen::Matrix2d::Identity() - m * m.transpose();
    A += p.area * P;
    b += p.area * P * p.p.head<2>();
    area += p.area;
  }
  if (s.size() < 3 || !(std::abs(A.determinant()) > 1e-6 * area * area)) return false;
  *center = A.inverse() * b;
  double sum = 0.0;
  for (const Sample& p : s) sum += p.area * (p.p.head<2>() - *center).norm();
  *radius = sum / area;
  return center->allFinite();
}

void OrientNormals(std::vector<Sample>& samples, const Eigen::Vector3d& towards) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Sample& s : samples) sum += s.area * s.normal;
  if (sum.dot(towards) >= 0.0) return;
  for (Sample& s : samples) s.normal = -s.normal;
}

double PosteriorAngle(double x, double y) { return std::atan2(-x, -y); }

ComponentFrame FemoralFrame(const MeshImplantParams& p, const std::vector<Sample>& samples_G,
                            MeshImplant& out) {
  // Split at the mesh's ML middle, fit each condyle's flexion facet.
  double z_lo = std::numeric_limits<double>::infinity(), z_hi = -z_lo;
  for (const Sample& s : samples_G) {
    z_lo = std::min(z_lo, s.p.z());
    z_hi = std::max(z_hi, s.p.z());
  }
  const double z_mid = 0.5 * (z_lo + z_hi);
  Eigen::Vector3d centers[2];
  double radii[2];
  for (int side = 0; side < 2; ++side) {  // 0 lateral (+Z), 1 medial
    std::vector<Sample> facet;
    double z_sum = 0.0, area = 0.0;
    for (const Sample& s : samples_G) {
      if ((s.p.z() > z_mid) != (side == 0)) continue;
      const double phi = PosteriorAngle(s.normal.x(), s.normal.y());
      if (phi < p.facet_start_deg * kRadPerDeg || phi > p.facet_end_deg * kRadPerDeg) continue;
      if (std::abs(s.normal.z()) > 0.5) continue;
      facet.push_back(s);
      z_sum += s.area * s.p.z();
      area += s.area;
    }
    Eigen::Vector2d c;
    double r = 0.0;
    const char* name = side == 0 ? "lateral" : "medial";
    if (!FitFacetCenter(facet, &c, &r) || r < 5 * kMetresPerMm || r > 100 * kMetresPerMm) {
      Refuse(p.femur_file, std::string("the posterior facet of the ") + name + " condyle (" +
                               std::to_string(facet.size()) +
                               " samples with normals between implant.femur.facet_start_deg and "
                               "facet_end_deg) does not fit a circle of radius 5 to 100 mm; check "
                               "implant.file_axes and the facet angles");
    }
    centers[side] = Eigen::Vector3d(c.x(), c.y(), z_sum / area);
    radii[side] = r;
  }
  out.lateral_facet_radius_m = radii[0];
  out.medial_facet_radius_m = radii[1];
  ComponentFrame f;
  const Eigen::Vector3d z = (centers[0] - centers[1]).normalized();
  const Eigen::Vector3d x = OrthogonalTo(Eigen::Vector3d::UnitX(), z);
  f.R_GX.col(0) = x;
  f.R_GX.col(1) = z.cross(x);
  f.R_GX.col(2) = z;
  f.p_GoXo_G = 0.5 * (centers[0] + centers[1]);
  return f;
}

void CheckFit(const FitCheck& c, const SurfaceFitReport& r, int degree,
              const std::string& degree_key) {
  if (r.rms_residual_m > c.tolerance_m) {
    Refuse(*c.file, "the " + c.what + " fit's RMS residual " + Mm(r.rms_residual_m) + " exceeds " +
                        c.tolerance_key + " = " + Mm(c.tolerance_m) + " (degree " +
                        std::to_string(degree) + "; raise " + degree_key + " or the tolerance)");
  }
  if (r.max_residual_m > c.max_m) {
    Refuse(*c.file, "the " + c.what + " fit's largest residual " + Mm(r.max_residual_m) +
                        " exceeds " + c.max_key + " = " + Mm(c.max_m) + " (degree " +
                        std::to_string(degree) + "; raise " + degree_key + " or the tolerance)");
  }
}

PolynomialSurface MakeSurface(PolynomialSurface::Chart chart, const Eigen::Vector3d& p_BoSo_B,
                              const std::vector<double>& us, const std::vector<double>& vs,
                              const std::vector<double>& hs, int degree, const ConvexHull& hull,
                              const MeshFileKey& file, SurfaceFitReport* report) {
  PolynomialFit fit;
  try {
    fit = FitPolynomialSurface(us, vs, hs, degree);
  } catch (const std::invalid_argument& e) {
    Refuse(file, std::string("cannot fit the surface: ") + e.what());
  }
  report->rms_residual_m = fit.rms_residual_m;
  report->max_residual_m = fit.max_residual_m;
  return FittedSurface(chart, p_BoSo_B, fit, hull);
}

ConvexHull Simplified(const ConvexHull& hull) {
  std::vector<double> u = hull.u, v = hull.v;
  auto triangle = [&](size_t k) {
    const size_t n = u.size(), a = (k + n - 1) % n, b = (k + 1) % n;
    return 0.5 * std::abs((u[k] - u[a]) * (v[b] - v[a]) - (v[k] - v[a]) * (u[b] - u[a]));
  };
  double area = 0.0;
  for (size_t k = 0; k < u.size(); ++k) {
    const size_t k1 = (k + 1) % u.size();
    area += 0.5 * (u[k] * v[k1] - u[k1] * v[k]);
  }
  double lost = 0.0;
  while (u.size() > 8) {
    size_t best = 0;
    for (size_t k = 1; k < u.size(); ++k) {
      if (triangle(k) < triangle(best)) best = k;
    }
    if (lost + triangle(best) > 0.002 * area) break;
    lost += triangle(best);
    u.erase(u.begin() + best);
    v.erase(v.begin() + best);
  }
  ConvexHull out;
  out.u = u;
  out.v = v;
  out.UpdateEdges();
  return out;
}

ConvexHull HullOf(const std::vector<double>& u, const std::vector<double>& v,
                  const MeshFileKey& file) {
  std::vector<std::pair<double, double>> points;
  for (size_t i = 0; i < u.size(); ++i) points.emplace_back(u[i], v[i]);
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  std::vector<double> pu, pv;
  for (const auto& [a, b] : points) {
    pu.push_back(a);
    pv.push_back(b);
  }
  ConvexHull hull;
  try {
    hull = ConvexHullOf(pu, pv);
  } catch (const std::invalid_argument& e) {
    Refuse(file, std::string("the projected outline has no area: ") + e.what());
  }
  return Simplified(hull);
}

PolynomialSurface Plateau(const TriangleMesh& mesh_I, const MeshImplantParams& p,
                          const MeshFileKey& file, const std::string& side,
                          SurfaceFitReport* report, Eigen::Vector3d* dwell_I) {
  Eigen::Vector3d low = mesh_I.corners.front();
  for (const Eigen::Vector3d& c : mesh_I.corners) {
    if (c.y() < low.y()) low = c;
  }
  // The articulating dish: the triangles within fit_height of the lowest vertex (the flat rims
  // and the eminence the dish runs into are left out).
  TriangleMesh dish;
  const double top = low.y() + p.insert_fit_height_mm * kMetresPerMm;
  for (int t = 0; t < mesh_I.num_triangles(); ++t) {
    if (mesh_I.corner(t, 0).y() > top || mesh_I.corner(t, 1).y() > top ||
        mesh_I.corner(t, 2).y() > top) {
      continue;
    }
    for (int k = 0; k < 3; ++k) dish.corners.push_back(mesh_I.corner(t, k));
  }
  if (dish.num_triangles() < 10) {
    Refuse(file, "fewer than 10 triangles of the " + side +
                     " plateau lie within implant.insert.fit_height_mm of its lowest point");
  }
  std::vector<double> hu, hv, us, vs, hs;
  for (const Eigen::Vector3d& c : dish.corners) {
    hu.push_back(c.x() - low.x());
    hv.push_back(c.z() - low.z());
  }
  const ConvexHull hull = HullOf(hu, hv, file);
  for (const Sample& s : SubTriangleSamples(dish, 0.5 * kMetresPerMm)) {
    us.push_back(s.p.x() - low.x());
    vs.push_back(s.p.z() - low.z());
    hs.push_back(s.p.y() - low.y());
  }
  for (const Eigen::Vector3d& c : dish.corners) {
    us.push_back(c.x() - low.x());
    vs.push_back(c.z() - low.z());
    hs.push_back(c.y() - low.y());
  }
  PolynomialSurface s = MakeSurface(PolynomialSurface::Chart::kCartesian, low, us, vs, hs,
                                    p.insert_fit_degree, hull, file, report);
  CheckFit({&file, side + " plateau", "implant.insert.fit_tolerance_mm",
            "implant.insert.fit_max_residual_mm", p.insert_fit_tolerance_mm * kMetresPerMm,
            p.insert_fit_max_residual_mm * kMetresPerMm},
           *report, p.insert_fit_degree, "implant.insert.fit_degree");
  // The dwell point: the fitted surface's lowest point over the hull (0.1 mm grid).
  double best = std::numeric_limits<double>::infinity();
  const double step = 0.1 * kMetresPerMm;
  for (double u = hull.u_min; u <= hull.u_max; u += step) {
    for (double v = hull.v_min; v <= hull.v_max; v += step) {
      if (!hull.Contains(u, v)) continue;
      const double h = s.Height(u, v);
      if (h < best) {
        best = h;
        *dwell_I = low + Eigen::Vector3d(u, h, v);
      }
    }
  }
  return s;
}

void TrayPlane(const TriangleMesh& base_G, const MeshFileKey& file, Eigen::Vector3d* up,
               Eigen::Vector3d* point) {
  struct Face {
    Eigen::Vector3d area_down, centroid;
  };
  std::vector<Face> faces;
  double lowest = std::numeric_limits<double>::infinity();
  for (int t = 0; t < base_G.num_triangles(); ++t) {
    Eigen::Vector3d a = base_G.AreaVector(t);
    const double area = a.norm();
    if (!(area > 0.0) || std::abs(a.y()) < std::cos(10 * kRadPerDeg) * area) continue;
    if (a.y() > 0.0) a = -a;
    const Eigen::Vector3d c = (base_G.corner(t, 0) + base_G.corner(t, 1) + base_G.corner(t, 2)) / 3;
    faces.push_back({a, c});
    lowest = std::min(lowest, c.y());
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), weighted = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (const Face& f : faces) {
    if (f.centroid.y() > lowest + 0.5 * kMetresPerMm) continue;
    sum += f.area_down;
    weighted += f.area_down.norm() * f.centroid;
    area += f.area_down.norm();
  }
  if (!(area > 0.0)) {
    Refuse(file, "has no downward-facing triangles (within 10 deg of -Y) to define the tray plane");
  }
  *up = -sum.normalized();
  *point = weighted / area;
}

ComponentFrame PatellarFrame(const TriangleMesh& mesh_G, const MeshFileKey& file) {
  // Rim: the edges used by one triangle only.
  std::map<std::pair<std::tuple<double, double, double>, std::tuple<double, double, double>>, int>
      edges;
  auto key = [](const Eigen::Vector3d& v) { return std::make_tuple(v.x(), v.y(), v.z()); };
  for (int t = 0; t < mesh_G.num_triangles(); ++t) {
    for (int k = 0; k < 3; ++k) {
      auto a = key(mesh_G.corner(t, k)), b = key(mesh_G.corner(t, (k + 1) % 3));
      if (b < a) std::swap(a, b);
      ++edges[{a, b}];
    }
  }
  Eigen::Vector3d rim = Eigen::Vector3d::Zero();
  double rim_length = 0.0;
  for (const auto& [e, count] : edges) {
    if (count != 1) continue;
    const Eigen::Vector3d a(std::get<0>(e.first), std::get<1>(e.first), std::get<2>(e.first));
    const Eigen::Vector3d b(std::get<0>(e.second), std::get<1>(e.second), std::get<2>(e.second));
    const double len = (b - a).norm();
    rim += 0.5 * len * (a + b);
    rim_length += len;
  }
  if (!(rim_length > 0.0)) {
    Refuse(file,
           "the patellar button mesh is closed; give its articulating surface (an open mesh whose "
           "rim lies on the resection plane)");
  }
  rim /= rim_length;
  Eigen::Vector3d area_vector = Eigen::Vector3d::Zero(), centroid = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (int t = 0; t < mesh_G.num_triangles(); ++t) {
    area_vector += mesh_G.AreaVector(t);
    centroid +=
        mesh_G.Area(t) * (mesh_G.corner(t, 0) + mesh_G.corner(t, 1) + mesh_G.corner(t, 2)) / 3.0;
    area += mesh_G.Area(t);
  }
  centroid /= area;
  Eigen::Vector3d x = area_vector.normalized();
  if ((rim - centroid).dot(x) < 0.0) x = -x;  // X points from the dome to the resection plane
  ComponentFrame f;
  const Eigen::Vector3d y = OrthogonalTo(Eigen::Vector3d::UnitY(), x);
  f.R_GX.col(0) = x;
  f.R_GX.col(1) = y;
  f.R_GX.col(2) = x.cross(y);
  f.p_GoXo_G = rim;
  return f;
}

void KeepOutermost(std::vector<double>& u, std::vector<double>& v, std::vector<double>& h) {
  std::map<std::pair<long, long>, double> outer;
  auto cell = [&](size_t i) {
    return std::make_pair(static_cast<long>(std::floor(u[i] / kRadPerDeg)),
                          static_cast<long>(std::floor(v[i] / kMetresPerMm)));
  };
  for (size_t i = 0; i < u.size(); ++i) {
    auto [it, inserted] = outer.emplace(cell(i), h[i]);
    if (!inserted) it->second = std::max(it->second, h[i]);
  }
  size_t n = 0;
  for (size_t i = 0; i < u.size(); ++i) {
    if (h[i] < outer.at(cell(i)) - 0.5 * kMetresPerMm) continue;
    u[n] = u[i];
    v[n] = v[i];
    h[n] = h[i];
    ++n;
  }
  u.resize(n);
  v.resize(n);
  h.resize(n);
}

}  // namespace genu::mesh_detail
