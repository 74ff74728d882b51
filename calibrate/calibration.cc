#include "calibrate/calibration.h"

#include <fcntl.h>
#include <unistd.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "calibrate/evaluation_journal.h"
#include "calibrate/solvers.h"
#include "infra/h5.h"
#include "infra/parallel.h"
#include "results/run_file.h"

namespace genu {
namespace {

using h5::Handle;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void Check(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5: cannot write " + what);
}

// A contiguous 2-D double dataset rows x cols (row-major) with units and description.
void WriteMatrix(hid_t parent, const std::string& name, const std::vector<double>& values,
                 hsize_t rows, hsize_t cols, const std::string& units,
                 const std::string& description) {
  const hsize_t dims[2] = {rows, cols};
  Handle space(H5Screate_simple(2, dims, nullptr));
  Handle set(H5Dcreate2(parent, name.c_str(), H5T_NATIVE_DOUBLE, space.id(), H5P_DEFAULT,
                        H5P_DEFAULT, H5P_DEFAULT));
  if (!set.valid()) throw std::runtime_error("HDF5: cannot create dataset " + name);
  if (rows * cols > 0) {
    Check(H5Dwrite(set.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          name);
  }
  h5::WriteStringAttribute(set.id(), "units", units);
  h5::WriteStringAttribute(set.id(), "description", description);
}

void WriteStrings(hid_t parent, const std::string& name, const std::vector<std::string>& values,
                  const std::string& description) {
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.id(), H5T_VARIABLE);
  H5Tset_cset(type.id(), H5T_CSET_UTF8);
  const hsize_t dims[1] = {values.size()};
  Handle space(H5Screate_simple(1, dims, nullptr));
  Handle set(H5Dcreate2(parent, name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT));
  if (!set.valid()) throw std::runtime_error("HDF5: cannot create dataset " + name);
  std::vector<const char*> p;
  for (const std::string& s : values) p.push_back(s.c_str());
  if (!values.empty()) {
    Check(H5Dwrite(set.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), name);
  }
  h5::WriteStringAttribute(set.id(), "description", description);
}

void WriteNumbers(hid_t parent, const std::string& name, const std::vector<double>& values,
                  const std::string& units, const std::string& description) {
  h5::WriteChannel(parent, name, values, units, description);
}

// fsync of a file or a folder (best effort for the folder).
void SyncPath(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// Puts a complete file in place: synced, renamed over `path`, the folder synced, so a crash
// leaves either the previous file or the new one.
void SyncAndRename(const std::string& partial, const std::string& path) {
  SyncPath(partial);
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec)
    throw std::runtime_error("cannot rename " + partial + " to " + path + ": " + ec.message());
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  SyncPath(dir.empty() ? "." : dir.string());
}

void WriteCalibContents(const std::string& path, const CalibSpec& spec, const CalibResult& result);

double HalfSquaredNorm(const std::vector<double>& r) {
  double s = 0.0;
  for (double v : r) s += v * v;
  return 0.5 * s;
}

// Each target's measured and simulated series at the result, with its RMS and peak errors
// (in the channel's units).
std::vector<TargetFit> TargetFits(const CalibSpec& spec, const std::vector<std::string>& units,
                                  const TargetSeries& series) {
  std::vector<TargetFit> fits;
  for (size_t t = 0; t < spec.targets.size(); ++t) {
    const CalibTarget& target = spec.targets[t];
    TargetFit f;
    f.name = target.name;
    f.channel = target.channel;
    f.units = units[t];
    f.activity_pct = target.activity_pct;
    f.measured = target.values;
    f.simulated = series.simulated[t];
    double sum = 0.0, peak = 0.0;
    for (size_t i = 0; i < f.measured.size(); ++i) {
      const double e = f.simulated[i] - f.measured[i];
      sum += e * e;
      peak = std::max(peak, std::abs(e));
      if (!std::isfinite(e)) peak = kInf;
    }
    f.rms_error = f.measured.empty() ? 0.0 : std::sqrt(sum / f.measured.size());
    f.peak_error = peak;
    fits.push_back(std::move(f));
  }
  return fits;
}

}  // namespace

void ParameterStatistics(const CalibSpec& spec, const std::vector<std::vector<double>>& jacobian,
                         int num_residuals, CalibResult& result) {
  const int p = static_cast<int>(spec.parameters.size());
  const int m = num_residuals;
  Eigen::MatrixXd J(m, p);
  for (int k = 0; k < m; ++k) {
    for (int j = 0; j < p; ++j) J(k, j) = jacobian[k][j];
  }
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  const double s2 = m > p ? 2.0 * (result.cost - result.prior_cost) / (m - p) : kInf;
  // (J^T J)^-1 by its eigen decomposition; directions with eigenvalues below a relative
  // threshold are ones the data do not determine.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(JtJ);
  const Eigen::VectorXd lambda = eig.eigenvalues();
  const Eigen::MatrixXd V = eig.eigenvectors();
  const double largest = lambda.size() ? lambda.maxCoeff() : 0.0;
  Eigen::MatrixXd inverse = Eigen::MatrixXd::Zero(p, p);
  std::vector<double> null_weight(p, 0.0);
  for (int k = 0; k < p; ++k) {
    if (largest > 0 && lambda(k) > 1e-12 * largest) {
      inverse += V.col(k) * V.col(k).transpose() / lambda(k);
    } else {
      for (int j = 0; j < p; ++j) null_weight[j] += V(j, k) * V(j, k);
    }
  }
  result.standard_error.assign(p, kInf);
  result.correlation.assign(static_cast<size_t>(p) * p, std::numeric_limits<double>::quiet_NaN());
  for (int j = 0; j < p; ++j) {
    const CalibParameter& param = spec.parameters[j];
    if (null_weight[j] > 1e-6) {
      result.warnings.push_back(param.path +
                                ": the data do not determine it (J^T J is singular in its "
                                "direction; the targets do not change with it)" +
                                (param.HasPrior() ? ": its prior alone sets it" : ""));
      continue;
    }
    result.standard_error[j] = param.scale * std::sqrt(std::max(0.0, s2 * inverse(j, j)));
    const double relative = result.standard_error[j] / std::max(std::abs(result.values[j]), 1e-300);
    if (!(relative <= kLargeRelativeStandardError)) {
      std::ostringstream w;
      w << param.path << ": standard error " << result.standard_error[j] << " is "
        << 100.0 * relative << " % of its value " << result.values[j]
        << ": the data determine it poorly";
      result.warnings.push_back(w.str());
    }
  }
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) {
      const double d = inverse(i, i) * inverse(j, j);
      if (null_weight[i] > 1e-6 || null_weight[j] > 1e-6 || !(d > 0)) continue;
      result.correlation[static_cast<size_t>(i) * p + j] = inverse(i, j) / std::sqrt(d);
    }
  }
  for (int i = 0; i < p; ++i) {
    for (int j = i + 1; j < p; ++j) {
      const double c = result.correlation[static_cast<size_t>(i) * p + j];
      if (std::abs(c) > kHighCorrelation) {
        std::ostringstream w;
        w << spec.parameters[i].path << " and " << spec.parameters[j].path << ": correlation " << c
          << ": the data determine only a combination of the two";
        result.warnings.push_back(w.str());
      }
    }
  }
}

CalibResult RunCalibration(const CalibSpec& spec, int threads) {
  CalibOptions options;
  options.threads = threads;
  return RunCalibration(spec, options);
}

CalibResult RunCalibration(const CalibSpec& spec, const CalibOptions& options) {
  CalibObjective objective(spec);
  objective.set_threads(options.threads);
  objective.set_stop(options.stop);
  if (options.progress) objective.set_progress(options.progress);
  std::unique_ptr<EvaluationJournal> journal;
  if (!options.journal.empty()) {
    journal = std::make_unique<EvaluationJournal>(
        options.journal, CalibIdentity(spec, spec.BaseConfig()), options.restart);
    objective.set_journal(journal.get());
  }
  const int m = objective.num_residuals();
  Bounds bounds;
  for (const CalibParameter& param : spec.parameters) {
    bounds.lower.push_back(param.lower / param.scale);
    bounds.upper.push_back(param.upper / param.scale);
  }
  // Every start is fitted on its own copy of the objective, the starts in parallel: each
  // start's path depends only on its own evaluations, so the result does not depend on the
  // thread count (nor on which evaluations a journal answered).
  struct StartFit {
    FitResult fit;
    std::vector<Evaluation> history;
  };
  const std::vector<std::vector<double>> starts = spec.StartPoints();
  std::vector<StartFit> fits = ParallelMap(starts.size(), options.threads, [&](std::size_t s) {
    CalibObjective own = objective.ForStart(static_cast<int>(s));
    const BatchResidualFunction batch = [&](const std::vector<std::vector<double>>& xs) {
      return own.EvaluateScaled(xs, xs.size() > 1);
    };
    const ResidualFunction single = [&](const std::vector<double>& x) {
      return own.EvaluateScaled({x}, false)[0];
    };
    const std::vector<double> x0 = own.ToScaled(starts[s]);
    StartFit out;
    if (spec.solver == CalibSolver::kCeres) {
      out.fit = FitCeresBatched(batch, m, x0, bounds, spec.difference_step, spec.max_evaluations);
    } else {
      out.fit = FitNlopt(single, x0, bounds, CalibSolverName(spec.solver), spec.max_evaluations,
                         spec.seed + s);
    }
    out.history = own.history();
    return out;
  });
  CalibResult result;
  std::vector<double> best_x;
  double best_cost = kInf;
  for (size_t s = 0; s < fits.size(); ++s) {
    const FitResult& fit = fits[s].fit;
    result.messages.push_back(fit.message);
    // A start's result is the best completed point it evaluated: the solver's own return
    // (Ceres: the last accepted step) unless a trial step or a Jacobian perturbation did better.
    double start_cost = fit.cost;
    std::vector<double> start_x = fit.x;
    for (const Evaluation& e : fits[s].history) {
      if (e.status_code == kVariantCompleted && e.cost < start_cost) {
        start_cost = e.cost;
        start_x = objective.ToScaled(e.values);
      }
    }
    result.start_cost.push_back(start_cost);
    if (start_cost < best_cost || best_x.empty()) {
      best_cost = start_cost;
      best_x = start_x;
      result.best_start = static_cast<int>(s);
    }
    result.history.insert(result.history.end(), fits[s].history.begin(), fits[s].history.end());
  }
  // The optimum once more (its series and status), then the Jacobian there. A perturbation of
  // that Jacobian can land on a better point than any the solver evaluated (the fit had not
  // converged along that direction). Then the result moves there and the Jacobian is taken
  // again, at most twice, so that the result is the best point evaluated and its statistics
  // are its own.
  CalibObjective at_optimum = objective.ForStart(result.best_start);
  const BatchResidualFunction batch = [&](const std::vector<std::vector<double>>& xs) {
    return at_optimum.EvaluateScaled(xs, xs.size() > 1);
  };
  std::vector<std::vector<double>> jacobian;
  for (int round = 0;; ++round) {
    result.values = objective.FromScaled(best_x);
    const TargetSeries series = at_optimum.SeriesScaled(best_x);
    const std::vector<double> r = objective.Residuals(series, result.values);
    result.cost = HalfSquaredNorm(r);
    result.prior_cost =
        HalfSquaredNorm(std::vector<double>(r.end() - objective.num_prior_residuals(), r.end()));
    result.status_code = series.status_code;
    result.reason = series.reason;
    if (series.status_code != kVariantCompleted) {
      result.warnings.push_back("the run at the optimum did not complete (" + series.reason +
                                "): every start failed");
    }
    result.targets = TargetFits(spec, objective.target_units(), series);
    const size_t before = at_optimum.history().size();
    jacobian = CentralJacobian(batch, best_x, bounds, spec.difference_step);
    double better_cost = result.cost;
    std::vector<double> better_values;
    for (size_t i = before; i < at_optimum.history().size(); ++i) {
      const Evaluation& e = at_optimum.history()[i];
      if (e.status_code == kVariantCompleted && e.cost < better_cost) {
        better_cost = e.cost;
        better_values = e.values;
      }
    }
    if (better_values.empty()) break;
    std::ostringstream why;
    why << "a perturbation of the Jacobian at the result (cost " << result.cost << ") had cost "
        << better_cost;
    if (round == 2) {
      result.warnings.push_back(why.str() +
                                ": the fit has not converged; run it again from the "
                                "result");
      break;
    }
    result.warnings.push_back(why.str() + ": the result moved there");
    best_x = objective.ToScaled(better_values);
  }
  ParameterStatistics(spec, jacobian, m - objective.num_prior_residuals(), result);
  result.history.insert(result.history.end(), at_optimum.history().begin(),
                        at_optimum.history().end());
  result.evaluations = static_cast<int>(result.history.size()) + 1;
  if (journal) result.replayable = static_cast<int>(journal->replayable());
  return result;
}

std::string OverrideToml(const CalibSpec& spec, const CalibResult& result) {
  std::ostringstream out;
  out << "# Calibrated by genu calibrate from " << spec.source << " (solver "
      << CalibSolverName(spec.solver) << ", cost " << result.cost << ").\n";
  out << "# Merge over the base configuration"
      << (spec.base.empty() ? " (the embedded defaults)" : " " + spec.base) << ".\n";
  if (!spec.sets.empty()) {
    out << "# The fixed overrides of the calibration:\n";
    for (const std::string& s : spec.sets) {
      const size_t eq = s.find('=');
      out << s.substr(0, eq) << " = " << s.substr(eq + 1) << "\n";
    }
  }
  out << "# The calibrated parameters (standard error in the comment):\n";
  const bool any_factor = std::any_of(spec.parameters.begin(), spec.parameters.end(),
                                      [](const CalibParameter& p) { return !p.factor_of.empty(); });
  const Config base = any_factor ? spec.BaseConfig() : Config();
  for (size_t j = 0; j < spec.parameters.size(); ++j) {
    const CalibParameter& p = spec.parameters[j];
    if (!p.factor_of.empty()) {
      // A factor: its value and error as a comment, then every key it scales.
      out << "# " << p.path << " = " << CalibNumberText(result.values[j]);
      if (j < result.standard_error.size()) out << " +- " << result.standard_error[j];
      out << " (factor on the base values of";
      for (const std::string& pattern : p.factor_of) out << " " << pattern;
      out << ")\n";
      for (const auto& [key, base_value] : FactorMembers(base, p)) {
        out << key << " = " << CalibNumberText(base_value * result.values[j]) << "\n";
      }
      continue;
    }
    if (!p.trials.empty()) {
      // A nuisance parameter of some trials: not for every run file that includes this one.
      out << "# for";
      for (const std::string& trial : p.trials) out << " " << trial;
      out << " only: " << p.path << " = " << CalibNumberText(result.values[j]);
      if (j < result.standard_error.size()) out << "  (+- " << result.standard_error[j] << ")";
      out << "\n";
      continue;
    }
    out << p.path << " = " << CalibNumberText(result.values[j]);
    if (j < result.standard_error.size()) out << "  # +- " << result.standard_error[j];
    out << "\n";
  }
  return out.str();
}

void WriteTextFile(const std::string& path, const std::string& text) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + partial);
  }
  SyncAndRename(partial, path);
}

void WriteCalibFile(const std::string& path, const CalibSpec& spec, const CalibResult& result) {
  const std::string partial = path + ".partial";
  WriteCalibContents(partial, spec, result);
  SyncAndRename(partial, path);
}

namespace {

void WriteCalibContents(const std::string& path, const CalibSpec& spec, const CalibResult& result) {
  Handle file = h5::OpenFile(path, h5::Mode::kCreate);
  Handle root = h5::OpenGroup(file.id(), "calibration", true);
  h5::WriteStringAttribute(root.id(), "source", spec.source);
  h5::WriteStringAttribute(root.id(), "specification", spec.text);
  h5::WriteStringAttribute(root.id(), "base", spec.base);
  h5::WriteStringAttribute(root.id(), "solver", CalibSolverName(spec.solver));
  std::string messages;
  for (const std::string& m : result.messages) messages += (messages.empty() ? "" : "\n") + m;
  h5::WriteStringAttribute(root.id(), "solver_messages", messages);
  h5::WriteStringAttribute(root.id(), "status",
                           result.status_code == kVariantCompleted ? "completed" : "failed");
  h5::WriteStringAttribute(root.id(), "override_toml", OverrideToml(spec, result));
  WriteStrings(root.id(), "warnings", result.warnings,
               "parameters the data do not determine (large standard error, |correlation| > "
               "0.95, singular J^T J)");
  WriteNumbers(root.id(), "cost", {result.cost}, "1",
               "0.5 sum of squared weighted residuals at the optimum, the priors' included");
  WriteNumbers(root.id(), "prior_cost", {result.prior_cost}, "1",
               "the priors' share of cost: 0.5 sum of ((value - prior_mean) / prior_sd)^2");
  WriteNumbers(root.id(), "start_cost", result.start_cost, "1", "best cost reached per start");

  const size_t p = spec.parameters.size();
  Handle params = h5::OpenGroup(root.id(), "parameters", true);
  std::vector<std::string> paths;
  std::vector<double> lower, upper, start, scale, prior_mean, prior_sd;
  for (const CalibParameter& param : spec.parameters) {
    paths.push_back(param.path);
    prior_mean.push_back(param.HasPrior() ? param.prior_mean : kNaN);
    prior_sd.push_back(param.HasPrior() ? param.prior_sd : kNaN);
    lower.push_back(param.lower);
    upper.push_back(param.upper);
    start.push_back(param.start);
    scale.push_back(param.scale);
  }
  WriteStrings(params.id(), "path", paths,
               "configuration key of each parameter (units in the name)");
  WriteNumbers(params.id(), "value", result.values, "parameter units", "calibrated value");
  WriteNumbers(params.id(), "standard_error", result.standard_error, "parameter units",
               "standard error from s^2 (J^T J)^-1 at the optimum (inf: not determined)");
  WriteNumbers(params.id(), "lower", lower, "parameter units", "lower bound");
  WriteNumbers(params.id(), "upper", upper, "parameter units", "upper bound");
  WriteNumbers(params.id(), "start", start, "parameter units", "start value (first start)");
  WriteNumbers(params.id(), "scale", scale, "parameter units", "the solvers see value / scale");
  WriteNumbers(params.id(), "prior_mean", prior_mean, "parameter units",
               "mean of the Gaussian prior (NaN: none)");
  WriteNumbers(params.id(), "prior_sd", prior_sd, "parameter units",
               "standard deviation of the Gaussian prior (NaN: none)");
  WriteMatrix(params.id(), "correlation", result.correlation, p, p, "1",
              "parameter correlations from (J^T J)^-1 at the optimum (NaN: not determined)");

  Handle history = h5::OpenGroup(root.id(), "history", true);
  const size_t n = result.history.size();
  std::vector<double> x, cost, start_index, status, jac;
  for (const Evaluation& e : result.history) {
    x.insert(x.end(), e.values.begin(), e.values.end());
    cost.push_back(e.cost);
    start_index.push_back(e.start);
    status.push_back(e.status_code);
    jac.push_back(e.jacobian ? 1.0 : 0.0);
  }
  WriteMatrix(history.id(), "parameters", x, n, p, "parameter units",
              "parameter vector of each evaluation, in evaluation order");
  WriteNumbers(history.id(), "cost", cost, "1", "0.5 |weighted residuals|^2 of each evaluation");
  WriteNumbers(history.id(), "start", start_index, "1", "the start each evaluation belongs to");
  WriteNumbers(
      history.id(), "status_code", status, "1",
      "0 completed, 1 ended abnormally, 2 refused (failed candidates get large residuals)");
  WriteNumbers(history.id(), "jacobian", jac, "1",
               "1 for a perturbed point of a finite-difference Jacobian, 0 for a trial point");

  Handle targets = h5::OpenGroup(root.id(), "targets", true);
  for (const TargetFit& t : result.targets) {
    Handle g = h5::OpenGroup(targets.id(), t.name, true);
    h5::WriteStringAttribute(g.id(), "channel", t.channel);
    h5::WriteStringAttribute(g.id(), "units", t.units);
    WriteNumbers(g.id(), "activity_pct", t.activity_pct, "%", "activity % of the measured points");
    WriteNumbers(g.id(), "measured", t.measured, t.units, "measured values");
    WriteNumbers(g.id(), "simulated", t.simulated, t.units,
                 "simulated " + t.channel + " at the optimum, interpolated onto activity_pct");
    WriteNumbers(g.id(), "rms_error", {t.rms_error}, t.units, "RMS of simulated - measured");
    WriteNumbers(g.id(), "peak_error", {t.peak_error}, t.units, "largest |simulated - measured|");
  }
}

}  // namespace

}  // namespace genu
