#include "sweep/record.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>

#include "infra/interpolate.h"
#include "infra/record_codec.h"
#include "model/model_builder.h"
#include "results/run_file.h"

namespace genu {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::uint32_t kRecordMagic = 0x31525647;  // "GVR1"

}  // namespace

RecordLayout MakeRecordLayout(const Model& base_model, int channel_points) {
  RecordLayout layout;
  layout.channel_points = channel_points;
  // The outcome names come from deriving outcomes of a one-sample run of the base model.
  SimulationResult probe;
  probe.channels = DeclareChannels(base_model);
  for (Channel& c : probe.channels) c.values.assign(1, 0.0);
  for (const Outcome& o : DeriveOutcomes(base_model, probe)) {
    layout.outcome_names.push_back(o.name);
    layout.outcome_units.push_back(o.units);
    layout.outcome_descriptions.push_back(o.description);
  }
  if (channel_points > 0) {
    for (const Channel& c : DeclareChannels(base_model)) {
      layout.channel_names.push_back(c.name);
      layout.channel_units.push_back(c.units);
      layout.channel_descriptions.push_back(c.description);
    }
  }
  return layout;
}

RecordLayout MakeRecordLayout(const std::vector<const Model*>& models, int channel_points) {
  RecordLayout out;
  out.channel_points = channel_points;
  auto add = [](const std::vector<std::string>& names, const std::vector<std::string>& units,
                const std::vector<std::string>& descriptions, std::vector<std::string>& to_names,
                std::vector<std::string>& to_units, std::vector<std::string>& to_descriptions) {
    for (size_t i = 0; i < names.size(); ++i) {
      if (std::find(to_names.begin(), to_names.end(), names[i]) != to_names.end()) continue;
      to_names.push_back(names[i]);
      to_units.push_back(units[i]);
      to_descriptions.push_back(descriptions[i]);
    }
  };
  for (const Model* m : models) {
    const RecordLayout l = MakeRecordLayout(*m, channel_points);
    add(l.outcome_names, l.outcome_units, l.outcome_descriptions, out.outcome_names,
        out.outcome_units, out.outcome_descriptions);
    add(l.channel_names, l.channel_units, l.channel_descriptions, out.channel_names,
        out.channel_units, out.channel_descriptions);
  }
  return out;
}

VariantRecord RunVariant(std::uint64_t index, const Config& config, const RecordLayout& layout,
                         SharedParts* shared) {
  VariantRecord r;
  r.index = index;
  r.outcomes.assign(layout.outcome_names.size(), kNaN);
  if (layout.channel_points > 0) {
    r.channels.assign(layout.channel_names.size() * layout.channel_points, kNaN);
  }
  r.config_hash = Fnv1a64(config.ToToml());
  Model model;
  try {
    model = BuildModel(config, shared);
  } catch (const std::exception& e) {
    r.status_code = kVariantRefused;
    r.status = "refused";
    r.reason = e.what();
    return r;
  }
  SimulationResult result;
  try {
    result = Simulate(model);
  } catch (const std::exception& e) {
    r.status_code = kVariantRefused;
    r.status = "error";
    r.reason = e.what();
    return r;
  }
  r.status_code = result.status == RunStatus::kCompleted ? kVariantCompleted : kVariantAbnormal;
  r.status = RunStatusName(result.status);
  r.reason = result.reason;
  r.wall_time_s = result.wall_time_s;
  for (size_t j = 0; j < layout.outcome_names.size(); ++j) {
    r.outcomes[j] = result.OutcomeValue(layout.outcome_names[j]);
  }
  if (layout.channel_points > 0) {
    const Channel* pct = result.Find("activity_pct");
    for (size_t c = 0; c < layout.channel_names.size(); ++c) {
      const Channel* ch = result.Find(layout.channel_names[c]);
      if (!pct || !ch) continue;
      const std::vector<double> v =
          ResampleOverActivity(pct->values, ch->values, layout.channel_points);
      std::copy(v.begin(), v.end(), r.channels.begin() + c * layout.channel_points);
    }
  }
  return r;
}

JournalRecordFn VariantRecords(const std::function<void(VariantRecord&&)>& fn) {
  return [fn](std::string_view bytes) {
    std::optional<VariantRecord> r = DeserializeRecord(bytes);
    if (!r) return false;
    fn(std::move(*r));
    return true;
  };
}

std::string SerializeRecord(const VariantRecord& r) {
  RecordWriter w;
  w.Put<std::uint32_t>(kRecordMagic);
  w.Put<std::uint64_t>(r.index);
  w.Put<std::int32_t>(r.status_code);
  w.Put(r.status);
  w.Put(r.reason);
  w.Put(r.config_hash);
  w.Put<double>(r.wall_time_s);
  w.Put(r.outcomes);
  w.Put(r.channels);
  return w.Sealed();
}

std::optional<VariantRecord> DeserializeRecord(std::string_view bytes) {
  std::optional<RecordReader> in = RecordReader::Unseal(bytes);
  if (!in) return std::nullopt;
  VariantRecord r;
  std::uint32_t magic;
  std::int32_t code;
  if (!in->Get(magic) || magic != kRecordMagic || !in->Get(r.index) || !in->Get(code) ||
      !in->Get(r.status) || !in->Get(r.reason) || !in->Get(r.config_hash) ||
      !in->Get(r.wall_time_s) || !in->Get(r.outcomes) || !in->Get(r.channels) || !in->done()) {
    return std::nullopt;
  }
  r.status_code = code;
  return r;
}

}  // namespace genu
