#include "calibrate/evaluation_journal.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "infra/journal.h"
#include "infra/record_codec.h"
#include "infra/version.h"
#include "results/run_file.h"

namespace genu {
namespace {

// The cache key: the bytes of the parameter vector, so only the very same candidate matches.
std::string KeyOf(const std::vector<double>& x) {
  std::string key(x.size() * sizeof(double), '\0');
  if (!x.empty()) std::memcpy(key.data(), x.data(), key.size());
  return key;
}

constexpr std::uint32_t kEvaluationMagic = 0x31454347;  // "GCE1"

// An evaluation as a journal record: its index, status code and reason, the scaled parameter
// vector, then the simulated series target by target.
std::string SealEvaluation(std::uint64_t index, const std::vector<double>& x,
                           const TargetSeries& s) {
  RecordWriter w;
  w.Put<std::uint32_t>(kEvaluationMagic);
  w.Put<std::uint64_t>(index);
  w.Put<std::int32_t>(s.status_code);
  w.Put(s.reason);
  w.Put(x);
  w.Put<std::uint64_t>(s.simulated.size());
  for (const std::vector<double>& t : s.simulated) w.Put(t);
  return w.Sealed();
}

struct JournaledEvaluation {
  std::uint64_t index = 0;
  std::vector<double> x;
  TargetSeries series;
};

std::optional<JournaledEvaluation> UnsealEvaluation(std::string_view bytes) {
  std::optional<RecordReader> in = RecordReader::Unseal(bytes);
  JournaledEvaluation e;
  std::uint32_t magic;
  std::int32_t code;
  std::uint64_t targets;
  if (!in || !in->Get(magic) || magic != kEvaluationMagic || !in->Get(e.index) || !in->Get(code) ||
      !in->Get(e.series.reason) || !in->Get(e.x) || !in->Get(targets) || targets > bytes.size()) {
    return std::nullopt;
  }
  e.series.status_code = code;
  e.series.simulated.resize(targets);
  for (std::vector<double>& t : e.series.simulated) {
    if (!in->Get(t)) return std::nullopt;
  }
  if (!in->done()) return std::nullopt;
  return e;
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
  if (restart) std::filesystem::remove(path_);
  // The name record names the calibration; the others are evaluations. A journal of another
  // kind or calibration is refused before anything changes it.
  const JournalName name{kCalibJournalSchema, identity};
  const JournalRefusal refusal{
      "calibration",
      "the specification, its targets, the base configuration or the genu build changed; rerun "
      "with --restart to discard it, or choose another -o"};
  Journal::ReplayNamed(
      path_, name,
      [&](std::string_view bytes) {
        std::optional<JournaledEvaluation> e = UnsealEvaluation(bytes);
        if (!e) return false;
        next_index_ = std::max(next_index_, e->index + 1);
        cache_[KeyOf(e->x)] = std::move(e->series);
        return true;
      },
      refusal);
  replayable_ = cache_.size();
  journal_ = std::make_unique<Journal>(path_, name, refusal);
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
  journal_->Append(SealEvaluation(next_index_++, x, series));
  cache_[KeyOf(x)] = series;
}

void EvaluationJournal::Remove() {
  std::lock_guard<std::mutex> lock(mutex_);
  journal_.reset();
  std::filesystem::remove(path_);
}

}  // namespace genu
