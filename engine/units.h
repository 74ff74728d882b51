// The unit conversions, defined once. Inside the engine lengths are metres and angles radians;
// configuration keys, channels and outcomes carry mm and deg in their names (docs/frames.md).
#pragma once

#include <numbers>

namespace genu {

inline constexpr double kMetresPerMm = 1e-3;
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;

}  // namespace genu
