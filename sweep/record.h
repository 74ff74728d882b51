// One finished variant as the sweep stores it: status, reason, outcomes in the sweep's outcome
// order, channels resampled over activity %, wall time and configuration hash. Records travel
// as checksummed byte strings: through the journal (sweep/journal.h) and between MPI ranks.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/model.h"
#include "engine/simulate.h"
#include "model/config.h"
#include "model/shared_parts.h"

namespace genu {

// Status codes stored per variant: -1 not yet run, 0 completed, 1 ended abnormally (status and
// reason from the run), 2 refused (bad parameter or an error building the model).
inline constexpr int kVariantPending = -1, kVariantCompleted = 0, kVariantAbnormal = 1,
                     kVariantRefused = 2;

struct VariantRecord {
  std::uint64_t index = 0;
  int status_code = kVariantPending;
  std::string status, reason, config_hash;
  double wall_time_s = 0.0;
  std::vector<double> outcomes;  // [outcome], NaN where the run did not reach it
  std::vector<double> channels;  // [channel][point], row-major; empty for outcomes-only
};

// The names, units and descriptions of what each record holds, fixed per sweep from the base
// model (every variant shares the subject, so the same ligaments, muscles and outcomes).
struct RecordLayout {
  std::vector<std::string> outcome_names, outcome_units, outcome_descriptions;
  std::vector<std::string> channel_names, channel_units, channel_descriptions;
  int channel_points = 0;  // 0 = outcomes only
};
RecordLayout MakeRecordLayout(const Model& base_model, int channel_points);

// Builds and runs one variant; never throws (a failure is a record with its reason). With
// `shared`, the implant geometry is shared with other variants (model/shared_parts.h).
VariantRecord RunVariant(std::uint64_t index, const Config& config, const RecordLayout& layout,
                         SharedParts* shared = nullptr);

// The channel resampled onto `points` evenly spaced values of activity % (0..100) by linear
// interpolation; NaN beyond the last sample (a run that ended early).
std::vector<double> ResampleOverActivity(const std::vector<double>& activity_pct,
                                         const std::vector<double>& values, int points);

std::string SerializeRecord(const VariantRecord& record);
// nullopt for a truncated or corrupt byte string.
std::optional<VariantRecord> DeserializeRecord(std::string_view bytes);

std::uint32_t Crc32(std::string_view bytes);

}  // namespace genu
