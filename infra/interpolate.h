// Piecewise-linear interpolation of a sampled curve y(x), x non-decreasing (activity %, time):
// the one interpolator of the sweep's resampled channels and the calibration's targets.
#pragma once

#include <vector>

namespace genu {

// y at `at`: linear on the first segment [x_j, x_j+1] with x_j+1 >= at (a repeated x gives the
// first of its values); NaN when `at` lies outside [x_0, x_n] by more than 1e-9, or x and y
// differ in length or are empty.
double InterpolateAt(const std::vector<double>& x, const std::vector<double>& y, double at);

// y at `points` evenly spaced values of x from 0 to 100 (activity %), NaN beyond the samples (a
// run that ended early).
std::vector<double> ResampleOverActivity(const std::vector<double>& x, const std::vector<double>& y,
                                         int points);

}  // namespace genu
