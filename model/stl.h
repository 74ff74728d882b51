// STL file (binary or ASCII) => triangle soup in metres.
//
// Binary: an 80-byte header, a little-endian uint32 triangle count n, then n records of 50 bytes
// (normal and three vertices as 12 float32, a uint16 attribute), so the file holds exactly
// 84 + 50 n bytes. ASCII: "solid NAME", then per triangle "facet normal nx ny nz / outer loop /
// vertex x y z (three times) / endloop / endfacet", then "endsolid". A file whose size is
// 84 + 50 n for its own count n is read as binary even if its header starts with "solid" (many
// exporters write that); any other file must be ASCII.
//
// The stored facet normals are ignored: orientation comes from the vertex order
// (counter-clockwise seen from outside), as every consumer here recomputes normals.
#pragma once

#include <Eigen/Core>

#include <stdexcept>
#include <string>
#include <vector>

namespace genu {

// A problem with an STL file; the message names the file and what is wrong with it.
class StlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TriangleMesh {
  std::vector<Eigen::Vector3d> corners;  // 3 per triangle, in order, m (3 ntriangles)

  int num_triangles() const { return static_cast<int>(corners.size() / 3); }
  const Eigen::Vector3d& corner(int t, int k) const { return corners[3 * t + k]; }
  // (c1 - c0) x (c2 - c0) / 2: the area vector, along the right-handed normal, m^2.
  Eigen::Vector3d AreaVector(int t) const;
  double Area(int t) const { return AreaVector(t).norm(); }
  double TotalArea() const;
};

// Metres per unit for a unit name: "m", "cm", "mm", "in"; throws std::invalid_argument listing
// the valid names otherwise.
double MetresPerUnit(const std::string& unit);

// Reads a binary or ASCII STL whose coordinates are in units of `metres_per_unit` metres.
// Throws StlError naming the file for a missing or unreadable file, an empty file, a binary file
// whose size is not 84 + 50 n, an ASCII syntax error (with its line), a vertex that is not
// finite, no triangles, or a zero total area.
TriangleMesh ReadStl(const std::string& path, double metres_per_unit = 1.0);

// Writes a binary STL (coordinates in metres, facet normals from the vertex order); throws
// StlError when the file cannot be written. For tests and exports.
void WriteBinaryStl(const std::string& path, const TriangleMesh& mesh);

}  // namespace genu
