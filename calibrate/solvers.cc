#include "calibrate/solvers.h"

#include <ceres/ceres.h>
#include <ceres/version.h>
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

namespace genu {
namespace {

struct CeresFunctor {
  const ResidualFunction* residuals;
  int num_parameters;
  int num_residuals;
  int* evaluations;
  bool operator()(double const* const* parameters, double* out) const {
    std::vector<double> x(parameters[0], parameters[0] + num_parameters);
    const std::vector<double> r = (*residuals)(x);
    ++*evaluations;
    if (static_cast<int>(r.size()) != num_residuals) return false;
    for (int i = 0; i < num_residuals; ++i) {
      if (!std::isfinite(r[i])) return false;  // Ceres shrinks the step and tries again.
      out[i] = r[i];
    }
    return true;
  }
};

double HalfSquaredNorm(const std::vector<double>& r) {
  double s = 0.0;
  for (double v : r) s += v * v;
  return 0.5 * s;
}

// The perturbed points of a central-difference Jacobian: x + h e_i, x - h e_i per parameter,
// each side clamped to the bounds.
std::vector<std::vector<double>> PerturbedPoints(const std::vector<double>& x, const Bounds& bounds,
                                                 double step) {
  std::vector<std::vector<double>> points;
  for (size_t i = 0; i < x.size(); ++i) {
    std::vector<double> plus = x, minus = x;
    plus[i] = x[i] + step;
    minus[i] = x[i] - step;
    if (!bounds.upper.empty()) plus[i] = std::min(plus[i], bounds.upper[i]);
    if (!bounds.lower.empty()) minus[i] = std::max(minus[i], bounds.lower[i]);
    points.push_back(plus);
    points.push_back(minus);
  }
  return points;
}

class BatchedCost : public ceres::CostFunction {
 public:
  BatchedCost(const BatchResidualFunction* residuals, int n, int m, const Bounds* bounds,
              double step, int* evaluations, std::exception_ptr* error)
      : residuals_(residuals),
        bounds_(bounds),
        step_(step),
        evaluations_(evaluations),
        error_(error) {
    mutable_parameter_block_sizes()->push_back(n);
    set_num_residuals(m);
  }
  // An exception of the residual function (e.g. an interruption) is kept for the caller to
  // rethrow once Ceres has returned, and the budget callback aborts the solve at the end of
  // the iteration. Until then Ceres gets zeros (quietly; a failed evaluation would be logged),
  // which are never used.
  bool Evaluate(double const* const* parameters, double* out, double** jacobians) const override {
    if (!*error_) {
      try {
        return EvaluateOrThrow(parameters, out, jacobians);
      } catch (...) {
        *error_ = std::current_exception();
      }
    }
    const int n = parameter_block_sizes()[0];
    const int m = num_residuals();
    std::fill(out, out + m, 0.0);
    if (jacobians && jacobians[0]) std::fill(jacobians[0], jacobians[0] + m * n, 0.0);
    return true;
  }

 private:
  bool EvaluateOrThrow(double const* const* parameters, double* out, double** jacobians) const {
    const int n = parameter_block_sizes()[0];
    const int m = num_residuals();
    const std::vector<double> x(parameters[0], parameters[0] + n);
    // The point itself (Ceres asks again for the Jacobian at a point it has just accepted, so
    // the last one is remembered), then, when asked, the 2n perturbations as one batch.
    std::vector<std::vector<double>> r;
    if (x == last_x_) {
      r.push_back(last_r_);
      --*evaluations_;
    } else {
      r = (*residuals_)({x});
      last_x_ = x;
      last_r_ = r.empty() ? std::vector<double>() : r[0];
    }
    const bool want_jacobian = jacobians && jacobians[0];
    std::vector<std::vector<double>> points{x};
    if (want_jacobian) {
      for (std::vector<double>& p : PerturbedPoints(x, *bounds_, step_)) points.push_back(p);
      const std::vector<std::vector<double>> perturbed =
          (*residuals_)(std::vector<std::vector<double>>(points.begin() + 1, points.end()));
      r.insert(r.end(), perturbed.begin(), perturbed.end());
    }
    *evaluations_ += static_cast<int>(points.size());
    if (r.size() != points.size()) return false;
    for (const std::vector<double>& ri : r) {
      if (static_cast<int>(ri.size()) != m) return false;
      for (double v : ri) {
        if (!std::isfinite(v)) return false;  // Ceres shrinks the step and tries again.
      }
    }
    for (int k = 0; k < m; ++k) out[k] = r[0][k];
    if (want_jacobian) {
      for (int i = 0; i < n; ++i) {
        const double h = points[1 + 2 * i][i] - points[2 + 2 * i][i];
        for (int k = 0; k < m; ++k) {
          jacobians[0][k * n + i] = h > 0 ? (r[1 + 2 * i][k] - r[2 + 2 * i][k]) / h : 0.0;
        }
      }
    }
    return true;
  }

  const BatchResidualFunction* residuals_;
  const Bounds* bounds_;
  double step_;
  int* evaluations_;
  std::exception_ptr* error_;
  mutable std::vector<double> last_x_, last_r_;
};

// Stops the solver once the evaluation budget is spent, or aborts it after an exception of
// the residual function.
class EvaluationBudget : public ceres::IterationCallback {
 public:
  EvaluationBudget(const int* evaluations, int max, const std::exception_ptr* error)
      : evaluations_(evaluations), max_(max), error_(error) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (*error_) return ceres::SOLVER_ABORT;
    return *evaluations_ >= max_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const int* evaluations_;
  int max_;
  const std::exception_ptr* error_;
};

}  // namespace

std::vector<std::vector<double>> CentralJacobian(const BatchResidualFunction& residuals,
                                                 const std::vector<double>& x, const Bounds& bounds,
                                                 double step) {
  const std::vector<std::vector<double>> points = PerturbedPoints(x, bounds, step);
  const std::vector<std::vector<double>> r = residuals(points);
  const size_t n = x.size();
  const size_t m = r.empty() ? 0 : r[0].size();
  std::vector<std::vector<double>> jacobian(m, std::vector<double>(n, 0.0));
  for (size_t i = 0; i < n; ++i) {
    const double h = points[2 * i][i] - points[2 * i + 1][i];
    for (size_t k = 0; k < m; ++k) {
      jacobian[k][i] = h > 0 ? (r[2 * i][k] - r[2 * i + 1][k]) / h : 0.0;
    }
  }
  return jacobian;
}

// Levenberg-Marquardt over a small dense problem, quiet.
static ceres::Solver::Options TrustRegionOptions() {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 100;
  options.logging_type = ceres::SILENT;
  return options;
}

FitResult FitCeresBatched(const BatchResidualFunction& residuals, int num_residuals,
                          std::vector<double> x0, const Bounds& bounds, double step,
                          int max_evaluations) {
  FitResult result;
  const int n = static_cast<int>(x0.size());
  std::exception_ptr error;
  ceres::Problem problem;
  problem.AddResidualBlock(
      new BatchedCost(&residuals, n, num_residuals, &bounds, step, &result.evaluations, &error),
      nullptr, x0.data());
  for (int i = 0; i < n; ++i) {
    if (!bounds.lower.empty()) problem.SetParameterLowerBound(x0.data(), i, bounds.lower[i]);
    if (!bounds.upper.empty()) problem.SetParameterUpperBound(x0.data(), i, bounds.upper[i]);
  }
  EvaluationBudget budget(&result.evaluations, max_evaluations, &error);
  ceres::Solver::Options options = TrustRegionOptions();
  options.num_threads = 1;  // parallelism is in the batch
  options.callbacks.push_back(&budget);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (error) std::rethrow_exception(error);
  result.x = x0;
  result.cost = summary.final_cost;
  result.message = summary.BriefReport();
  return result;
}

FitResult FitCeres(const ResidualFunction& residuals, int num_residuals, std::vector<double> x0,
                   const Bounds& bounds) {
  FitResult result;
  const int n = static_cast<int>(x0.size());
  auto* cost = new ceres::DynamicNumericDiffCostFunction<CeresFunctor, ceres::CENTRAL>(
      new CeresFunctor{&residuals, n, num_residuals, &result.evaluations});
  cost->AddParameterBlock(n);
  cost->SetNumResiduals(num_residuals);
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, x0.data());
  for (int i = 0; i < n; ++i) {
    if (!bounds.lower.empty()) problem.SetParameterLowerBound(x0.data(), i, bounds.lower[i]);
    if (!bounds.upper.empty()) problem.SetParameterUpperBound(x0.data(), i, bounds.upper[i]);
  }
  const ceres::Solver::Options options = TrustRegionOptions();
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  result.x = x0;
  result.cost = summary.final_cost;
  result.message = summary.BriefReport();
  return result;
}

FitResult FitNlopt(const ResidualFunction& residuals, std::vector<double> x0, const Bounds& bounds,
                   const std::string& algorithm, int max_evaluations, std::uint64_t seed) {
  nlopt::algorithm algo;
  if (algorithm == "bobyqa") {
    algo = nlopt::LN_BOBYQA;
  } else if (algorithm == "crs2") {
    algo = nlopt::GN_CRS2_LM;
  } else if (algorithm == "isres") {
    algo = nlopt::GN_ISRES;
  } else if (algorithm == "direct") {
    algo = nlopt::GN_DIRECT_L;
  } else {
    throw std::invalid_argument("nlopt algorithm = \"" + algorithm +
                                "\"; valid: bobyqa, crs2, isres, direct");
  }
  FitResult result;
  nlopt::opt opt(algo, static_cast<unsigned>(x0.size()));
  if (!bounds.lower.empty()) opt.set_lower_bounds(bounds.lower);
  if (!bounds.upper.empty()) opt.set_upper_bounds(bounds.upper);
  opt.set_maxeval(max_evaluations);
  // The random numbers of the global methods (crs2, isres) come from NLopt's per-thread
  // generator: seeded here, on the thread that runs the whole optimisation.
  nlopt::srand(static_cast<unsigned long>(seed));
  opt.set_xtol_rel(1e-10);
  opt.set_ftol_abs(1e-14);
  // An exception of the residual function (e.g. an interruption) stops NLopt and is
  // rethrown here as it was (NLopt's wrapper would turn it into a generic failure).
  struct Data {
    const ResidualFunction* f;
    int* evaluations;
    nlopt::opt* opt;
    std::exception_ptr error;
  } data{&residuals, &result.evaluations, &opt, nullptr};
  opt.set_min_objective(
      [](const std::vector<double>& x, std::vector<double>&, void* d) -> double {
        auto* data = static_cast<Data*>(d);
        if (data->error) return std::numeric_limits<double>::max();
        double c = 0.0;
        try {
          c = HalfSquaredNorm((*data->f)(x));
        } catch (...) {
          data->error = std::current_exception();
          data->opt->force_stop();
          return std::numeric_limits<double>::max();
        }
        ++*data->evaluations;
        // A failed evaluation is a large cost, never a crash.
        return std::isfinite(c) ? c : std::numeric_limits<double>::max();
      },
      &data);
  double best = 0.0;
  try {
    const nlopt::result r = opt.optimize(x0, best);
    result.message = "nlopt result " + std::to_string(static_cast<int>(r));
  } catch (const std::exception& e) {
    result.message = std::string("nlopt stopped: ") + e.what();
  }
  if (data.error) std::rethrow_exception(data.error);
  result.x = x0;
  result.cost = best;
  return result;
}

std::string CeresVersion() { return CERES_VERSION_STRING; }

std::string NloptVersion() {
  return std::to_string(nlopt::version_major()) + "." + std::to_string(nlopt::version_minor()) +
         "." + std::to_string(nlopt::version_bugfix());
}

}  // namespace genu
