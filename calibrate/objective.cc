#include "calibrate/objective.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include "calibrate/evaluation_journal.h"
#include "engine/simulate.h"
#include "infra/parallel.h"
#include "model/model_builder.h"
#include "results/run_file.h"

namespace genu {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

CalibObjective::CalibObjective(const CalibSpec& spec)
    : spec_(spec), trial_bases_(spec.TrialBases()) {
  std::vector<std::vector<Channel>> channels;
  for (const std::string& b : trial_bases_) {
    trials_.push_back(spec_.BaseConfig(b));
    channels.push_back(DeclareChannels(BuildModel(trials_.back())));
  }
  std::vector<std::string> problems;
  for (const CalibTarget& t : spec_.targets) {
    const int trial = static_cast<int>(std::find(trial_bases_.begin(), trial_bases_.end(), t.base) -
                                       trial_bases_.begin());
    target_trial_.push_back(trial);
    const std::vector<Channel>& declared = channels[trial];
    const auto it = std::find_if(declared.begin(), declared.end(),
                                 [&](const Channel& c) { return c.name == t.channel; });
    if (it == declared.end()) {
      problems.push_back(spec_.source + ": calibrate.targets." + t.name + ".channel = \"" +
                         t.channel +
                         "\": the model records no such channel (genu simulate writes them; "
                         "docs/results_schema.md lists them)");
      target_units_.push_back("");
    } else {
      target_units_.push_back(it->units);
    }
    double largest = 1.0;
    for (double v : t.values) largest = std::max(largest, std::abs(v));
    failure_residual_.push_back(kFailedCandidateResidual * t.weight * largest);
    num_residuals_ += static_cast<int>(t.values.size());
  }
  for (const CalibParameter& p : spec_.parameters) num_prior_residuals_ += p.HasPrior() ? 1 : 0;
  num_residuals_ += num_prior_residuals_;
  if (!problems.empty()) {
    std::string all;
    for (const std::string& p : problems) all += (all.empty() ? "" : "\n") + p;
    throw ConfigError(all);
  }
}

std::vector<double> CalibObjective::ToScaled(const std::vector<double>& values) const {
  std::vector<double> x(values.size());
  for (size_t j = 0; j < values.size(); ++j) x[j] = values[j] / spec_.parameters[j].scale;
  return x;
}

std::vector<double> CalibObjective::FromScaled(const std::vector<double>& x) const {
  std::vector<double> v(x.size());
  for (size_t j = 0; j < x.size(); ++j) v[j] = x[j] * spec_.parameters[j].scale;
  return v;
}

TargetSeries CalibObjective::Simulate(const std::vector<double>& values) const {
  TargetSeries out;
  out.simulated.resize(spec_.targets.size());
  for (size_t t = 0; t < spec_.targets.size(); ++t) {
    out.simulated[t].assign(spec_.targets[t].values.size(), kNaN);
  }
  out.status_code = kVariantCompleted;
  for (size_t k = 0; k < trials_.size(); ++k) {
    // With several trials a failure names the one that failed.
    const std::string label = trials_.size() > 1 ? trial_bases_[k] + ": " : "";
    SimulationResult result;
    try {
      result =
          genu::Simulate(BuildModel(spec_.CandidateConfig(trials_[k], values, trial_bases_[k])));
    } catch (const std::exception& e) {
      out.status_code = kVariantRefused;
      out.reason = label + e.what();
      return out;
    }
    if (result.status != RunStatus::kCompleted && out.status_code == kVariantCompleted) {
      out.status_code = kVariantAbnormal;
      out.reason = label + result.reason;
    }
    const Channel* pct = result.Find("activity_pct");
    for (size_t t = 0; t < spec_.targets.size(); ++t) {
      if (target_trial_[t] != static_cast<int>(k)) continue;
      const Channel* ch = result.Find(spec_.targets[t].channel);
      if (!pct || !ch) continue;
      for (size_t i = 0; i < spec_.targets[t].activity_pct.size(); ++i) {
        out.simulated[t][i] =
            InterpolateAt(pct->values, ch->values, spec_.targets[t].activity_pct[i]);
      }
      // Deviations from the mean over the target's points, as the measured series' are; a
      // series with a point the run did not reach stays as it is (its residuals are failures).
      std::vector<double>& sim = out.simulated[t];
      if (spec_.targets[t].remove_mean && !sim.empty()) {
        double mean = 0.0;
        for (double v : sim) mean += v / sim.size();
        if (std::isfinite(mean)) {
          for (double& v : sim) v -= mean;
        }
      }
    }
  }
  return out;
}

std::vector<double> CalibObjective::Residuals(const TargetSeries& series,
                                              const std::vector<double>& values) const {
  std::vector<double> r;
  r.reserve(num_residuals_);
  const bool failed = series.status_code != kVariantCompleted;
  for (size_t t = 0; t < spec_.targets.size(); ++t) {
    const CalibTarget& target = spec_.targets[t];
    for (size_t i = 0; i < target.values.size(); ++i) {
      const double sim = series.simulated[t][i];
      // A failed run, or a point it did not reach, is a large finite residual: the solvers
      // step back rather than stop.
      r.push_back(failed || !std::isfinite(sim) ? failure_residual_[t]
                                                : target.weight * (sim - target.values[i]));
    }
  }
  for (size_t j = 0; j < spec_.parameters.size(); ++j) {
    const CalibParameter& p = spec_.parameters[j];
    if (p.HasPrior()) r.push_back((values.at(j) - p.prior_mean) / p.prior_sd);
  }
  return r;
}

void CalibObjective::set_progress(CalibProgressFunction progress) {
  std::lock_guard<std::mutex> lock(counters_->mutex);
  counters_->report = std::move(progress);
}

CalibObjective CalibObjective::ForStart(int start) const {
  CalibObjective copy = *this;  // shares the journal, stop flag and counters
  copy.start_ = start;
  copy.history_.clear();
  return copy;
}

std::optional<TargetSeries> CalibObjective::Answer(const std::vector<double>& x,
                                                   bool* replayed) const {
  if (replayed) *replayed = false;
  if (journal_) {
    if (std::optional<TargetSeries> s = journal_->Find(x)) {
      if (replayed) *replayed = true;
      return s;
    }
  }
  if (stop_ && stop_->load()) return std::nullopt;
  TargetSeries s = Simulate(FromScaled(x));
  if (journal_) journal_->Record(x, s);
  return s;
}

void CalibObjective::Report(const Evaluation& e, bool replayed) const {
  std::lock_guard<std::mutex> lock(counters_->mutex);
  CalibProgress& p = counters_->progress;
  if (p.evaluations == 0) p.best_cost = std::numeric_limits<double>::infinity();
  ++p.evaluations;
  ++(replayed ? p.replayed : p.simulated);
  if (e.status_code == kVariantCompleted && e.cost < p.best_cost) {
    p.best_cost = e.cost;
    p.best_values = e.values;
  }
  p.elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - counters_->start).count();
  if (counters_->report) counters_->report(p);
}

TargetSeries CalibObjective::SeriesScaled(const std::vector<double>& x) {
  std::optional<TargetSeries> s = Answer(x, nullptr);
  if (!s) throw CalibInterrupted();
  return std::move(*s);
}

std::vector<std::vector<double>> CalibObjective::EvaluateScaled(
    const std::vector<std::vector<double>>& xs, bool jacobian) {
  struct Answered {
    Evaluation e;
    bool answered = false;
  };
  const auto answer = [&](std::size_t i) {
    Answered a;
    bool replayed = false;
    const std::optional<TargetSeries> s = Answer(xs[i], &replayed);
    if (!s) return a;
    a.answered = true;
    Evaluation& e = a.e;
    e.values = FromScaled(xs[i]);
    e.residuals = Residuals(*s, e.values);
    e.status_code = s->status_code;
    e.reason = s->reason;
    double sum = 0.0;
    for (double v : e.residuals) sum += v * v;
    e.cost = 0.5 * sum;
    e.start = start_;
    e.jacobian = jacobian;
    Report(e, replayed);
    return a;
  };
  // One candidate (NLopt's calls) runs on the calling thread: it never waits for other tasks,
  // so it cannot pick up another start's work in between.
  std::vector<Answered> batch;
  if (xs.size() == 1) {
    batch.push_back(answer(0));
  } else {
    batch = ParallelMap(xs.size(), threads_, answer);
  }
  for (const Answered& a : batch) {
    if (!a.answered) throw CalibInterrupted();
  }
  std::vector<std::vector<double>> out;
  out.reserve(batch.size());
  for (Answered& a : batch) {
    out.push_back(a.e.residuals);
    history_.push_back(std::move(a.e));
  }
  return out;
}

}  // namespace genu
