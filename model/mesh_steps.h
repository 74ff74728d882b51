// The steps of an implant from meshes (model/implant_mesh.h composes them in
// BuildMeshImplant): reading and mapping a file's triangles, sampling them, the femoral and
// patellar frames, the fitted plateaus and trochlea with their hulls. Internal to model/.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <string>
#include <vector>

#include "engine/contact.h"
#include "engine/convex_hull.h"
#include "engine/polynomial_surface.h"
#include "engine/units.h"
#include "model/implant_mesh.h"
#include "model/stl.h"

namespace genu::mesh_detail {

std::string Mm(double v_m, int precision = 3);

[[noreturn]] void Refuse(const MeshFileKey& file, const std::string& what);

// Reading and mapping
// A mesh in G: the file's triangles scaled to metres and mapped to genu's axes. A signed
// permutation with determinant +1 keeps the vertex order's orientation.
TriangleMesh ReadMesh(const MeshFileKey& file, const MeshImplantParams& p);

TriangleMesh Transformed(const TriangleMesh& mesh_G, const ComponentFrame& frame);

// The unit vector a made orthogonal to the unit vector n.
Eigen::Vector3d OrthogonalTo(const Eigen::Vector3d& a, const Eigen::Vector3d& n);

// Sampling
struct Sample {
  Eigen::Vector3d p;       // m
  Eigen::Vector3d normal;  // unit, from the vertex order (orientation as the mesh's)
  double area;             // m^2
};

// Stratified samples: k^2 sub-triangle centroids per triangle.
std::vector<Sample> SubTriangleSamples(const TriangleMesh& mesh, double spacing_m);

// One point per occupied cube of side `spacing`: the sample nearest to the cube's
// area-weighted mean, carrying the cube's summed area. Cubes in lexicographic order.
PointCloud BinnedCloud(const std::vector<Sample>& samples, double spacing_m);

// Femoral frame
// The sagittal centre of a facet: the point nearest, in least squares, to the lines along the
// samples' normals projected on the sagittal (x, y) plane. A torus's normals all pass through its
// sagittal circle's centre, whatever their coronal angle, so this is exact for a toroidal
// condyle (a circle fit to the points is not: off-crest points lie on smaller circles).
// The radius is the area-weighted mean distance of the samples from that centre.
bool FitFacetCenter(const std::vector<Sample>& s, Eigen::Vector2d* center, double* radius);

// Orients a sample set's normals so that their area-weighted sum points along `towards`.
void OrientNormals(std::vector<Sample>& samples, const Eigen::Vector3d& towards);

// The angle of a direction (x, y) from distal (-Y) going posteriorly (-X), as in the PCR.
double PosteriorAngle(double x, double y);

ComponentFrame FemoralFrame(const MeshImplantParams& p, const std::vector<Sample>& samples_G,
                            MeshImplant& out);

// Fitted surfaces
struct FitCheck {
  const MeshFileKey* file;
  std::string what;           // "lateral plateau"
  std::string tolerance_key;  // "implant.insert.fit_tolerance_mm"
  std::string max_key;
  double tolerance_m, max_m;
};

void CheckFit(const FitCheck& c, const SurfaceFitReport& r, int degree,
              const std::string& degree_key);

PolynomialSurface MakeSurface(PolynomialSurface::Chart chart, const Eigen::Vector3d& p_BoSo_B,
                              const std::vector<double>& us, const std::vector<double>& vs,
                              const std::vector<double>& hs, int degree, const ConvexHull& hull,
                              const MeshFileKey& file, SurfaceFitReport* report);

// Fewer hull edges for the contact kernel's per-point test: drops, one at a time, the vertex whose
// removal loses the least area (the triangle it makes with its neighbours), while the total loss
// stays below 0.2 % of the hull's area. Removing a vertex of a convex polygon keeps it convex
// and inside the original.
ConvexHull Simplified(const ConvexHull& hull);

// The hull of distinct (u, v) points (a mesh repeats every vertex in each of its triangles).
ConvexHull HullOf(const std::vector<double>& u, const std::vector<double>& v,
                  const MeshFileKey& file);

// A plateau in I: the fit about its lowest vertex, the hull of its projected vertices.
PolynomialSurface Plateau(const TriangleMesh& mesh_I, const MeshImplantParams& p,
                          const MeshFileKey& file, const std::string& side,
                          SurfaceFitReport* report, Eigen::Vector3d* dwell_I);

// The tray plane from the insert solid's underside: the down-facing triangles (normal within
// 10 deg of -Y, either orientation) whose centroids lie within 0.5 mm of the lowest one.
void TrayPlane(const TriangleMesh& base_G, const MeshFileKey& file, Eigen::Vector3d* up,
               Eigen::Vector3d* point);

// Patella
ComponentFrame PatellarFrame(const TriangleMesh& mesh_G, const MeshFileKey& file);

// Keeps, of the chart samples (u = angle, v = z, h = r), those that face the patella: within
// 0.5 mm of the largest radius of their 1 deg x 1 mm chart cell (the notch walls and any
// surface behind the articulating one are dropped).
void KeepOutermost(std::vector<double>& u, std::vector<double>& v, std::vector<double>& h);

}  // namespace genu::mesh_detail
