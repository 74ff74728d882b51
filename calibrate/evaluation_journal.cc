#include "calibrate/evaluation_journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <sstream>

#include "model/version.h"
#include "results/run_file.h"
#include "sweep/journal.h"
#include "sweep/record.h"

namespace genu {
namespace {

// The cache key: the bytes of the parameter vector, so only the very same candidate matches.
std::string KeyOf(const std::vector<double>& x) {
  std::string key(x.size() * sizeof(double), '\0');
  if (!x.empty()) std::memcpy(key.data(), x.data(), key.size());
  return key;
}

// An evaluation as a journal record: outcomes = x (scaled), channels = the number of targets,
// each target's number of points, then the points target by target.
VariantRecord ToRecord(std::uint64_t index, const std::vector<double>& x, const TargetSeries& s) {
  VariantRecord r;
  r.index = index;
  r.status_code = s.status_code;
  r.status = "evaluation";
  r.reason = s.reason;
  r.outcomes = x;
  r.channels.push_back(static_cast<double>(s.simulated.size()));
  for (const std::vector<double>& t : s.simulated)
    r.channels.push_back(static_cast<double>(t.size()));
  for (const std::vector<double>& t : s.simulated)
    r.channels.insert(r.channels.end(), t.begin(), t.end());
  return r;
}

std::optional<TargetSeries> FromRecord(const VariantRecord& r) {
  const std::vector<double>& c = r.channels;
  if (c.empty()) return std::nullopt;
  const size_t targets = static_cast<size_t>(c[0]);
  if (c.size() < 1 + targets) return std::nullopt;
  TargetSeries s;
  s.status_code = r.status_code;
  s.reason = r.reason;
  size_t at = 1 + targets;
  for (size_t t = 0; t < targets; ++t) {
    const size_t n = static_cast<size_t>(c[1 + t]);
    if (at + n > c.size()) return std::nullopt;
    s.simulated.emplace_back(c.begin() + at, c.begin() + at + n);
    at += n;
  }
  return s;
}

}  // namespace

std::string CalibIdentity(const CalibSpec& spec, const Config& base) {
  std::ostringstream text;
  text << spec.text << "\n" << base.ToToml() << "\n";
  // The other trials' configurations (a calibration over several trials).
  for (const std::string& trial : spec.TrialBases()) {
    if (trial != spec.base) text << trial << "\n" << spec.BaseConfig(trial).ToToml() << "\n";
  }
  for (const CalibTarget& t : spec.targets) {
    text << t.name << " " << t.channel << " " << CalibNumberText(t.weight) << ":";
    for (size_t i = 0; i < t.values.size(); ++i) {
      text << " " << CalibNumberText(t.activity_pct[i]) << "," << CalibNumberText(t.values[i]);
    }
    text << "\n";
  }
  text << "genu " << Version() << " " << GitCommit() << "\n";
  return Fnv1a64(text.str());
}

EvaluationJournal::EvaluationJournal(const std::string& path, const std::string& identity,
                                     bool restart)
    : path_(path) {
  namespace fs = std::filesystem;
  if (restart) fs::remove(path_);
  // The first intact record names the calibration; the others are evaluations.
  std::string found;
  bool first = true, foreign = false;
  Journal::Replay(path_, [&](VariantRecord&& r) {
    if (first) {
      first = false;
      if (r.status != kCalibJournalSchema) {
        foreign = true;
        return;
      }
      found = r.config_hash;
      return;
    }
    if (foreign || found != identity) return;
    if (std::optional<TargetSeries> s = FromRecord(r)) {
      cache_[KeyOf(r.outcomes)] = std::move(*s);
      next_index_ = std::max(next_index_, r.index + 1);
    }
  });
  if (foreign) {
    throw ConfigError(path_ +
                      ": exists and is not a genu calibration journal (remove it, or "
                      "choose another -o)");
  }
  if (!first && found != identity) {
    throw ConfigError(path_ + ": holds the evaluations of another calibration (identity " + found +
                      "; this one " + identity +
                      ": the specification, its targets, the base configuration or the genu "
                      "build changed); rerun with --restart to discard it, or choose another -o");
  }
  replayable_ = cache_.size();
  journal_ = std::make_unique<Journal>(path_);
  if (first) {
    // A new journal (or one cut off before its first record was complete).
    VariantRecord header;
    header.index = 0;
    header.status = kCalibJournalSchema;
    header.config_hash = identity;
    journal_->Append(SerializeRecord(header));
    // The new file's folder entry too, so that a power loss does not lose the whole journal.
    const fs::path dir = fs::path(path_).parent_path();
    const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
      ::fsync(fd);
      ::close(fd);
    }
  }
}

EvaluationJournal::~EvaluationJournal() = default;

std::optional<TargetSeries> EvaluationJournal::Find(const std::vector<double>& x) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = cache_.find(KeyOf(x));
  if (it == cache_.end()) return std::nullopt;
  return it->second;
}

void EvaluationJournal::Record(const std::vector<double>& x, const TargetSeries& series) {
  std::lock_guard<std::mutex> lock(mutex_);
  journal_->Append(SerializeRecord(ToRecord(next_index_++, x, series)));
  cache_[KeyOf(x)] = series;
}

void EvaluationJournal::Remove() {
  std::lock_guard<std::mutex> lock(mutex_);
  journal_.reset();
  std::filesystem::remove(path_);
}

}  // namespace genu
