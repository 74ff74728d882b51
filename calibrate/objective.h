// The calibration objective: one evaluation runs the candidate's simulation of every trial (the
// targets' run configurations, one simulation each) and returns, per
// target and measured point, weight * (simulated - measured), the simulated channel
// interpolated onto the target's activity-% axis, then one residual per parameter with a prior,
// (value - prior_mean) / prior_sd. The solvers see scaled parameters
// x = value / scale. A candidate that is refused (bad parameter, model error) or ends
// abnormally gives large finite residuals, never an exception. Batches of candidates (the 2p
// perturbations of a central-difference Jacobian) run in parallel with oneTBB, each depending
// only on its parameters, so the results do not depend on the thread count. With a journal
// (calibrate/evaluation_journal.h) every finished evaluation is kept durably and a candidate
// already evaluated (the same parameter bits) is answered from it without simulating.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "calibrate/spec.h"
#include "infra/interpolate.h"
#include "model/config.h"

namespace genu {

// The residual a failed candidate gets at every point, in units of the target's weight times
// its largest measured magnitude (at least 1).
inline constexpr double kFailedCandidateResidual = 1e3;

struct Evaluation {
  std::vector<double> values;     // parameter units
  std::vector<double> residuals;  // weighted
  double cost = 0.0;              // 0.5 |r|^2
  int status_code = 0;            // kVariantCompleted / kVariantAbnormal / kVariantRefused
  std::string reason;             // why a candidate failed
  int start = 0;                  // which start of a multi-start fit
  bool jacobian = false;          // a perturbation of a finite-difference Jacobian
};

// The simulated target series of one run.
struct TargetSeries {
  std::vector<std::vector<double>> simulated;  // [target][point], NaN where not reached
  int status_code = 0;
  std::string reason;
};

class EvaluationJournal;

// Thrown by an evaluation once the stop flag is set (SIGINT, SIGTERM): the evaluations that
// finished are in the journal, the rest were not run.
class CalibInterrupted : public std::runtime_error {
 public:
  CalibInterrupted() : std::runtime_error("calibration interrupted") {}
};

// What the progress display shows, over every start.
struct CalibProgress {
  int evaluations = 0;              // answered so far in this run (simulated + replayed)
  int simulated = 0;                // of them, simulated in this run
  int replayed = 0;                 // of them, answered from the journal of an earlier run
  double best_cost = 0.0;           // lowest cost of a completed evaluation (infinity: none)
  std::vector<double> best_values;  // its parameters (parameter units)
  double elapsed_s = 0.0;
};
using CalibProgressFunction = std::function<void(const CalibProgress&)>;

class CalibObjective {
 public:
  // Throws ConfigError for a bad base configuration, a parameter that is not a numeric key or
  // a target channel the model does not record (listing every problem).
  explicit CalibObjective(const CalibSpec& spec);

  const CalibSpec& spec() const { return spec_; }
  int num_parameters() const { return static_cast<int>(spec_.parameters.size()); }
  int num_residuals() const { return num_residuals_; }
  const std::vector<std::string>& target_units() const { return target_units_; }

  std::vector<double> ToScaled(const std::vector<double>& values) const;
  std::vector<double> FromScaled(const std::vector<double>& x) const;

  // Runs the simulation of one candidate (parameter units); never throws.
  TargetSeries Simulate(const std::vector<double>& values) const;
  // Weighted residuals of a simulated series (large finite values for a failed run), then the
  // priors' residuals of its parameters `values` (parameter units).
  std::vector<double> Residuals(const TargetSeries& series,
                                const std::vector<double>& values) const;
  // The number of residuals the priors add (after the targets').
  int num_prior_residuals() const { return num_prior_residuals_; }

  // Evaluates candidates given in scaled units on `threads` workers (0 = all cores) and
  // appends them to the history in order. A candidate the journal holds is replayed from it;
  // one simulated is journaled as soon as it finishes. Throws CalibInterrupted when the stop
  // flag was set before every candidate was answered.
  std::vector<std::vector<double>> EvaluateScaled(const std::vector<std::vector<double>>& xs,
                                                  bool jacobian);
  // The simulated series of one candidate in scaled units, through the journal like
  // EvaluateScaled but not added to the history.
  TargetSeries SeriesScaled(const std::vector<double>& x);

  void set_threads(int threads) { threads_ = threads; }
  void set_start(int start) { start_ = start; }
  // Not owned; nullptr: no journal. Shared by the copies ForStart makes.
  void set_journal(EvaluationJournal* journal) { journal_ = journal; }
  void set_stop(const std::atomic<bool>* stop) { stop_ = stop; }
  void set_progress(CalibProgressFunction progress);
  const std::vector<Evaluation>& history() const { return history_; }

  // A copy for fitting start `start` on its own thread: the same spec, journal, stop flag
  // and progress counters, an empty history.
  CalibObjective ForStart(int start) const;

 private:
  // Answers one candidate: from the journal (*replayed = true), or by simulating (and
  // journaling). nullopt when stopped first.
  std::optional<TargetSeries> Answer(const std::vector<double>& x, bool* replayed) const;
  void Report(const Evaluation& e, bool replayed) const;

  // Progress counters shared by the copies of one calibration.
  struct Counters {
    std::mutex mutex;
    CalibProgress progress;
    CalibProgressFunction report;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  };

  CalibSpec spec_;
  std::vector<std::string> trial_bases_;  // CalibSpec::TrialBases
  std::vector<Config> trials_;            // their configurations
  std::vector<int> target_trial_;         // per target, its index in trials_
  std::vector<std::string> target_units_;
  std::vector<double> failure_residual_;  // per target
  int num_residuals_ = 0;                 // the targets' points and the priors
  int num_prior_residuals_ = 0;
  int threads_ = 0;
  int start_ = 0;
  EvaluationJournal* journal_ = nullptr;
  const std::atomic<bool>* stop_ = nullptr;
  std::shared_ptr<Counters> counters_ = std::make_shared<Counters>();
  std::vector<Evaluation> history_;
};

}  // namespace genu
