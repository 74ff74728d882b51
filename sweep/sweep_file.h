// The sweep result file (schema in docs/sweep.md): one HDF5 file holding every variant's
// factors, status, reason, outcomes and resampled channels in datasets indexed by variant,
// created at full size when the sweep starts (pending rows read as NaN / status -1) and
// filled in at checkpoints. Only one thread may call these (HDF5 is not thread-safe here).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sweep/record.h"

namespace genu {

inline constexpr const char* kSweepSchema = "genu-sweep-2";

struct SweepHeader {
  std::string name, description, design;
  std::string spec_toml, base_config_toml;
  std::string identity;         // hash of the spec and the base configuration: what resume checks
  std::string shard;            // "I/N" (one process: "0/1")
  std::string provenance_text;  // genu version, commit, flags, dependencies, host, start time
  std::vector<std::string> factor_names;
  // Per factor, a categorical factor's levels joined by '\n' ("" for a numeric factor); its
  // column in `factors` holds the level index.
  std::vector<std::string> factor_labels;
  std::vector<std::vector<double>> factors;  // [variant][factor]
  // The value of factor j in variant i as text: its label, or the number.
  std::string FactorText(size_t i, size_t j) const;
  // A categorical factor's levels (empty for a numeric one).
  std::vector<std::string> Labels(size_t j) const;
  RecordLayout layout;
};

// Writes a new file at `path` with every variant pending.
void CreateSweepFile(const std::string& path, const SweepHeader& header);
// Stores records (each in its variant's row) into an existing file.
void WriteRecords(const std::string& path, const std::vector<VariantRecord>& records);
// Whether `path` is a sweep file.
bool IsSweepFile(const std::string& path);

struct SweepContents {
  SweepHeader header;
  std::vector<int> status_code;  // [variant], kVariantPending for rows not run
  std::vector<std::string> status, reason;
  std::vector<double> wall_time_s;
  std::vector<std::vector<double>> outcomes;  // [variant][outcome]
};
// Everything but the channels.
SweepContents ReadSweepFile(const std::string& path);
// What resuming needs, without the outcomes: identity, shard and status codes.
struct SweepState {
  std::string identity, shard;
  std::vector<int> status_code;
};
SweepState ReadSweepState(const std::string& path);
// One channel of every variant: [variant][point].
std::vector<std::vector<double>> ReadSweepChannel(const std::string& path,
                                                  const std::string& channel);
// One finished variant, as a record (for merging).
VariantRecord ReadVariantRecord(const std::string& path, std::uint64_t index);

}  // namespace genu
