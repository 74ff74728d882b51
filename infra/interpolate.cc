#include "infra/interpolate.h"

#include <algorithm>
#include <limits>

namespace genu {

double InterpolateAt(const std::vector<double>& x, const std::vector<double>& y, double at) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (x.empty() || x.size() != y.size()) return kNaN;
  if (at < x.front() - 1e-9 || at > x.back() + 1e-9) return kNaN;
  // The first j with x[j + 1] >= at (the last sample when none is).
  const size_t j =
      static_cast<size_t>(std::lower_bound(x.begin() + 1, x.end(), at) - x.begin()) - 1;
  if (j + 1 >= x.size() || x[j + 1] == x[j]) return y[j];
  const double w = std::clamp((at - x[j]) / (x[j + 1] - x[j]), 0.0, 1.0);
  return y[j] + w * (y[j + 1] - y[j]);
}

std::vector<double> ResampleOverActivity(const std::vector<double>& x, const std::vector<double>& y,
                                         int points) {
  std::vector<double> out(points, std::numeric_limits<double>::quiet_NaN());
  if (x.empty() || y.size() != x.size()) return out;
  for (int i = 0; i < points; ++i) out[i] = InterpolateAt(x, y, 100.0 * i / (points - 1));
  return out;
}

}  // namespace genu
