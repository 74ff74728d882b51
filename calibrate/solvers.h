// The optimisers behind calibration: Ceres (trust-region least squares, bounded) and NLopt
// (derivative-free local and global), behind one interface over a residual function.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace genu {

// residuals(x) -> r; the objective is 0.5 * |r|^2.
using ResidualFunction = std::function<std::vector<double>(const std::vector<double>& x)>;

// residuals at many points at once (e.g. in parallel): xs -> one residual vector per point.
using BatchResidualFunction =
    std::function<std::vector<std::vector<double>>(const std::vector<std::vector<double>>& xs)>;

struct Bounds {
  std::vector<double> lower, upper;
};

struct FitResult {
  std::vector<double> x;
  double cost = 0.0;  // 0.5 |r|^2 at x
  int evaluations = 0;
  std::string message;
};

// Levenberg-Marquardt (Ceres trust region) with central-difference derivatives.
FitResult FitCeres(const ResidualFunction& residuals, int num_residuals, std::vector<double> x0,
                   const Bounds& bounds);

// The same with the central-difference Jacobian computed here: the 2n perturbed points of one
// Jacobian (x +- step e_i, kept within the bounds) go to `residuals` as one batch, so they can
// run in parallel. `step` is absolute in x; `max_evaluations` bounds the points evaluated
// (a Jacobian costs 2n), checked between iterations. An exception of `residuals` aborts the
// solve and is rethrown once Ceres has returned.
FitResult FitCeresBatched(const BatchResidualFunction& residuals, int num_residuals,
                          std::vector<double> x0, const Bounds& bounds, double step,
                          int max_evaluations);

// The central-difference Jacobian [residual][parameter] at x (one batch of 2n points).
std::vector<std::vector<double>> CentralJacobian(const BatchResidualFunction& residuals,
                                                 const std::vector<double>& x, const Bounds& bounds,
                                                 double step);

// NLopt with the named algorithm ("bobyqa", "crs2", "isres", "direct"). NLopt calls the
// objective one point at a time, on the calling thread. The random numbers of crs2 and
// isres come from NLopt's generator, seeded with `seed` (it is per thread, so fits on
// different threads do not disturb each other). An exception of `residuals` stops the
// optimisation and is rethrown.
FitResult FitNlopt(const ResidualFunction& residuals, std::vector<double> x0, const Bounds& bounds,
                   const std::string& algorithm, int max_evaluations, std::uint64_t seed = 1);

std::string CeresVersion();
std::string NloptVersion();

}  // namespace genu
