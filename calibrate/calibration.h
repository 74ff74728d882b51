// A calibration run (docs/calibration.md): the fit from every start with the chosen solver,
// the best one's per-target errors, parameter standard errors and correlations from J^T J at
// the optimum, and the files it leaves: CALIB.h5 (history, parameters, statistics, targets)
// and the override TOML of the calibrated `path = value` lines.
#pragma once

#include <atomic>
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
  double cost = 0.0;           // 0.5 |r|^2 at the optimum, the priors' residuals included
  double prior_cost = 0.0;     // the priors' share of it (0 without priors)
  int best_start = 0;
  int evaluations = 0;                // simulations run, all starts and the statistics
  std::vector<std::string> messages;  // the solver's report per start
  std::vector<double> start_cost;     // best cost per start
  int status_code = 0;                // of the run at the optimum
  std::string reason;
  // Parameter standard errors (parameter units; infinity where the data do not determine
  // the parameter) and correlations [i * p + j], from s^2 (J^T J)^-1 with
  // s^2 = 2 (cost - prior_cost) / (m - p) (the residual variance) and J the Jacobian of the m
  // targets' residuals at the optimum: what the data determine, the priors left out.
  std::vector<double> standard_error, correlation;
  std::vector<std::string> warnings;
  std::vector<TargetFit> targets;
  std::vector<Evaluation> history;  // every start's evaluations in start order, then the
                                    // Jacobian at the optimum
  int replayable = 0;               // evaluations the journal held at the start
};

// Relative standard error above which a parameter is flagged as poorly determined, and the
// correlation magnitude above which a pair is flagged.
inline constexpr double kLargeRelativeStandardError = 0.25, kHighCorrelation = 0.95;

struct CalibOptions {
  int threads = 0;  // workers for the starts and each Jacobian's simulations (0 = all cores)
  // The write-ahead journal of evaluations ("" = none): a calibration interrupted at any
  // moment and run again with the same journal replays what finished and goes on, ending
  // with the same result as an uninterrupted run (calibrate/evaluation_journal.h).
  std::string journal;
  bool restart = false;  // discard a journal of another calibration instead of refusing it
  // Set (e.g. by a signal handler) to stop: running simulations finish and are journaled,
  // then RunCalibration throws CalibInterrupted.
  const std::atomic<bool>* stop = nullptr;
  CalibProgressFunction progress;  // after every evaluation, from any worker (serialised)
};

// Runs the calibration. Throws ConfigError for bad input (before any simulation) or a
// journal of another calibration, CalibInterrupted when stopped; a failing candidate never
// throws.
CalibResult RunCalibration(const CalibSpec& spec, const CalibOptions& options);
// The same on `threads` workers (0 = all cores) without a journal.
CalibResult RunCalibration(const CalibSpec& spec, int threads);

// The statistics of a Jacobian (scaled units) at the optimum from its first `num_residuals`
// rows (the targets'; the priors' rows follow them): fills standard_error, correlation and
// warnings of `result` (values, cost and prior_cost must be set).
void ParameterStatistics(const CalibSpec& spec, const std::vector<std::vector<double>>& jacobian,
                         int num_residuals, CalibResult& result);

// Writes CALIB.h5 atomically (a complete file or none: written beside, synced, renamed);
// throws std::runtime_error on I/O failure.
void WriteCalibFile(const std::string& path, const CalibSpec& spec, const CalibResult& result);
// Writes a text file the same way.
void WriteTextFile(const std::string& path, const std::string& text);

// The override TOML: the fixed overrides and the calibrated parameters as `path = value`
// lines, to merge over the base configuration.
std::string OverrideToml(const CalibSpec& spec, const CalibResult& result);

}  // namespace genu
