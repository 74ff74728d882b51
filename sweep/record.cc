#include "sweep/record.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>

#include "model/model_builder.h"
#include "results/run_file.h"

namespace genu {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::uint32_t kRecordMagic = 0x31525647;  // "GVR1"

class Writer {
 public:
  template <typename T>
  void Put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out_.append(b, sizeof(T));
  }
  void Put(const std::string& s) {
    Put<std::uint64_t>(s.size());
    out_ += s;
  }
  void Put(const std::vector<double>& v) {
    Put<std::uint64_t>(v.size());
    out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  }
  std::string& out() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  template <typename T>
  bool Get(T& v) {
    if (in_.size() < sizeof(T)) return false;
    std::memcpy(&v, in_.data(), sizeof(T));
    in_.remove_prefix(sizeof(T));
    return true;
  }
  bool Get(std::string& s) {
    std::uint64_t n;
    if (!Get(n) || in_.size() < n) return false;
    s.assign(in_.data(), n);
    in_.remove_prefix(n);
    return true;
  }
  bool Get(std::vector<double>& v) {
    std::uint64_t n;
    if (!Get(n) || n > in_.size() / sizeof(double)) return false;
    v.resize(n);
    if (n) std::memcpy(v.data(), in_.data(), n * sizeof(double));
    in_.remove_prefix(n * sizeof(double));
    return true;
  }
  bool done() const { return in_.empty(); }

 private:
  std::string_view in_;
};

}  // namespace

std::uint32_t Crc32(std::string_view bytes) {
  // CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), table-driven.
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) c = table[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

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

std::vector<double> ResampleOverActivity(const std::vector<double>& pct,
                                         const std::vector<double>& values, int points) {
  std::vector<double> out(points, kNaN);
  if (pct.empty() || values.size() != pct.size()) return out;
  size_t j = 0;
  for (int i = 0; i < points; ++i) {
    const double x = 100.0 * i / (points - 1);
    if (x < pct.front() - 1e-9 || x > pct.back() + 1e-9) continue;
    while (j + 1 < pct.size() && pct[j + 1] < x) ++j;
    if (j + 1 >= pct.size() || pct[j + 1] == pct[j]) {
      out[i] = values[j];
      continue;
    }
    const double w = std::clamp((x - pct[j]) / (pct[j + 1] - pct[j]), 0.0, 1.0);
    out[i] = values[j] + w * (values[j + 1] - values[j]);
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

std::string SerializeRecord(const VariantRecord& r) {
  Writer w;
  w.Put<std::uint32_t>(kRecordMagic);
  w.Put<std::uint64_t>(r.index);
  w.Put<std::int32_t>(r.status_code);
  w.Put(r.status);
  w.Put(r.reason);
  w.Put(r.config_hash);
  w.Put<double>(r.wall_time_s);
  w.Put(r.outcomes);
  w.Put(r.channels);
  const std::uint32_t crc = Crc32(w.out());
  w.Put<std::uint32_t>(crc);
  return std::move(w.out());
}

std::optional<VariantRecord> DeserializeRecord(std::string_view bytes) {
  if (bytes.size() < 8) return std::nullopt;
  std::uint32_t crc;
  std::memcpy(&crc, bytes.data() + bytes.size() - 4, 4);
  const std::string_view body = bytes.substr(0, bytes.size() - 4);
  if (Crc32(body) != crc) return std::nullopt;
  Reader in(body);
  VariantRecord r;
  std::uint32_t magic;
  std::int32_t code;
  if (!in.Get(magic) || magic != kRecordMagic || !in.Get(r.index) || !in.Get(code) ||
      !in.Get(r.status) || !in.Get(r.reason) || !in.Get(r.config_hash) || !in.Get(r.wall_time_s) ||
      !in.Get(r.outcomes) || !in.Get(r.channels) || !in.done()) {
    return std::nullopt;
  }
  r.status_code = code;
  return r;
}

}  // namespace genu
