// MeshLab "PickedPoints" XML (.pp) => named points, in the file's unit (MeshLab writes the mesh's
// own coordinates; the Grand Challenge files are in metres).
//
//   <PickedPoints> ... <point active="1" name="aPCL" x="0.0088" y="-0.0164" z="0.0081"/> ...
//
// Points with active="0" are skipped; commented-out points are not points.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace genu {

struct PickedPoint {
  std::string name;
  Eigen::Vector3d p;  // in the file's frame and unit
};

// The largest coordinate a landmark may have, in the file's unit: a kilometre in metres or a
// metre in micrometres is not a knee.
inline constexpr double kMaxPickedCoordinate = 1e6;

// Throws std::runtime_error naming the file for a missing or malformed file, a point without a
// name, a coordinate that is not a finite number or lies beyond kMaxPickedCoordinate, and a
// name used twice.
std::vector<PickedPoint> ReadPickedPoints(const std::string& path);

// The point called `name`; throws std::runtime_error naming the file and listing the names.
const PickedPoint& FindPickedPoint(const std::vector<PickedPoint>& points, const std::string& name,
                                   const std::string& path);

}  // namespace genu
