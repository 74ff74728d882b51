// The calibration's write-ahead journal: every finished objective evaluation (the scaled
// parameter vector, the run's status and reason, the simulated target series) is appended
// and synced to disk as it completes, as a record of its own (magic "GCE1", sealed by
// infra/record_codec.h) in a named journal (infra/journal.h, which also cuts off a torn last
// record). A rerun of the same calibration
// replays the journal as a cache keyed by the exact bits of the parameter vector: the
// solvers are deterministic, so they retrace their path without simulating and then go on.
// The journal's name holds the calibration's identity; a journal of another identity is
// refused (or discarded on request).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "calibrate/objective.h"
#include "calibrate/spec.h"
#include "model/config.h"

namespace genu {

class Journal;

inline constexpr const char* kCalibJournalSchema = "genu-calibration-journal-2";

// What a resume checks: a hash of the specification text, its targets' numbers (a CSV may
// change under the same text), the resolved base configuration and the genu build (an
// evaluation of another build is not the one this build would make).
std::string CalibIdentity(const CalibSpec& spec, const Config& base);

class EvaluationJournal {
 public:
  // Opens the journal at `path` (creating it) for the calibration `identity` and reads the
  // evaluations it holds. A journal of another identity throws ConfigError naming both,
  // unless `restart`, which discards it. Throws std::runtime_error on I/O failure.
  EvaluationJournal(const std::string& path, const std::string& identity, bool restart);
  ~EvaluationJournal();
  EvaluationJournal(const EvaluationJournal&) = delete;
  EvaluationJournal& operator=(const EvaluationJournal&) = delete;

  // The journaled series of the scaled candidate x (same bits), if any. Thread-safe.
  std::optional<TargetSeries> Find(const std::vector<double>& x) const;
  // Journals (synced before returning) and caches an evaluation. Thread-safe.
  void Record(const std::vector<double>& x, const TargetSeries& series);

  std::size_t replayable() const { return replayable_; }  // evaluations found at opening
  const std::string& path() const { return path_; }
  // Deletes the journal file (once the result files are in place).
  void Remove();

 private:
  std::string path_;
  std::unique_ptr<Journal> journal_;
  mutable std::mutex mutex_;
  std::map<std::string, TargetSeries> cache_;  // key: the bytes of x
  std::uint64_t next_index_ = 1;
  std::size_t replayable_ = 0;
};

}  // namespace genu
