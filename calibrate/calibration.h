// A calibration run (docs/calibration.md): the fit from every start with the chosen solver,
// the best one's per-target errors, parameter standard errors and correlations from J^T J at
// the optimum, and the files it leaves: CALIB.h5 (history, parameters, statistics, targets)
// and the override TOML of the calibrated `path = value` lines.
#pragma once

#include <string>
#include <vector>

#include "calibrate/objective.h"
#include "calibrate/spec.h"

namespace genu {

struct TargetFit {
  std::string name, channel, units;
  std::vector<double> activity_pct, measured, simulated;
  double rms_error = 0.0, peak_error = 0.0;  // of simulated - measured, in the channel's units
};

struct CalibResult {
  std::vector<double> values;  // the calibrated parameters (parameter units)
  double cost = 0.0;           // 0.5 |r|^2 at the optimum
  int best_start = 0;
  int evaluations = 0;                // simulations run, all starts and the statistics
  std::vector<std::string> messages;  // the solver's report per start
  std::vector<double> start_cost;     // best cost per start
  int status_code = 0;                // of the run at the optimum
  std::string reason;
  // Parameter standard errors (parameter units; infinity where the data do not determine
  // the parameter) and correlations [i * p + j], from s^2 (J^T J)^-1 with
  // s^2 = 2 cost / (m - p) (the residual variance) and J the Jacobian at the optimum.
  std::vector<double> standard_error, correlation;
  std::vector<std::string> warnings;
  std::vector<TargetFit> targets;
  std::vector<Evaluation> history;
};

// Relative standard error above which a parameter is flagged as poorly determined, and the
// correlation magnitude above which a pair is flagged.
inline constexpr double kLargeRelativeStandardError = 0.25, kHighCorrelation = 0.95;

// Runs the calibration on `threads` workers (0 = all cores). Throws ConfigError for bad input
// (before any simulation); a failing candidate never throws.
CalibResult RunCalibration(const CalibSpec& spec, int threads);

// The statistics of a Jacobian (m x p, scaled units) at the optimum: fills standard_error,
// correlation and warnings of `result` (values and cost must be set).
void ParameterStatistics(const CalibSpec& spec, const std::vector<std::vector<double>>& jacobian,
                         int num_residuals, CalibResult& result);

// Writes CALIB.h5; throws std::runtime_error on I/O failure.
void WriteCalibFile(const std::string& path, const CalibSpec& spec, const CalibResult& result);

// The override TOML: the fixed overrides and the calibrated parameters as `path = value`
// lines, to merge over the base configuration.
std::string OverrideToml(const CalibSpec& spec, const CalibResult& result);

}  // namespace genu
