// One finished variant as the sweep stores it: status, reason, outcomes in the sweep's outcome
// order, channels resampled over activity %, wall time and configuration hash. Records travel
// as checksummed byte strings: through the journal (infra/journal.h) and between MPI ranks.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/model.h"
#include "engine/simulate.h"
#include "infra/interpolate.h"
#include "infra/journal.h"
#include "model/config.h"
#include "model/shared_parts.h"
#include "results/run_file.h"

namespace genu {

struct VariantRecord {
  std::uint64_t index = 0;
  int status_code = kVariantPending;
  std::string status, reason, config_hash;
  double wall_time_s = 0.0;
  std::vector<double> outcomes;  // [outcome], NaN where the run did not reach it
  std::vector<double> channels;  // [channel][point], row-major; empty for outcomes-only
};

// The names, units and descriptions of what each record holds, fixed per sweep from the base
// model (every variant shares the subject, so the same ligaments, muscles and outcomes) and,
// for a categorical factor, from one model per level: an implant family with a cam-post adds
// its channels and outcomes, NaN in the variants without one.
struct RecordLayout {
  std::vector<std::string> outcome_names, outcome_units, outcome_descriptions;
  std::vector<std::string> channel_names, channel_units, channel_descriptions;
  int channel_points = 0;  // 0 = outcomes only
};
RecordLayout MakeRecordLayout(const Model& base_model, int channel_points);
// The union of the models' layouts: the first model's names in its order, then each other's
// new names in theirs.
RecordLayout MakeRecordLayout(const std::vector<const Model*>& models, int channel_points);

// Builds and runs one variant; never throws (a failure is a record with its reason). With
// `shared`, the implant geometry is shared with other variants (model/shared_parts.h).
VariantRecord RunVariant(std::uint64_t index, const Config& config, const RecordLayout& layout,
                         SharedParts* shared = nullptr);

// The sweep's journal (infra/journal.h): its kind, named with the sweep's identity and shard
// (-2: the name record of infra/record_codec.h; a -1 journal is refused as another file), how a
// journal of another sweep is refused, and its records: each handed to fn, or false (ending the
// intact prefix) for a record that is not a variant.
inline constexpr const char* kSweepJournalKind = "genu-sweep-journal-2";
inline const JournalRefusal kSweepJournalRefusal{"sweep"};
JournalRecordFn VariantRecords(const std::function<void(VariantRecord&&)>& fn);

// The record sealed by infra/record_codec.h (magic "GVR1").
std::string SerializeRecord(const VariantRecord& record);
// nullopt for a truncated or corrupt byte string, or another kind of record.
std::optional<VariantRecord> DeserializeRecord(std::string_view bytes);

}  // namespace genu
