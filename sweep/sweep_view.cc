#include "sweep/sweep_view.h"

#include <cmath>

#include "infra/quoting.h"
#include "model/config.h"
#include "model/model_builder.h"
#include "results/view_export.h"
#include "sweep/analysis.h"
#include "sweep/sweep_file.h"

namespace genu {
namespace {

std::string JsonStrings(const std::vector<std::string>& v) {
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) out += ',';
    out += JsonString(v[i]);
  }
  return out + "]";
}

}  // namespace

bool IsSweepViewChannel(const std::string& c) {
  static const char* kDefault[] = {
      "flexion_deg",        "activity_pct",          "lateral_ap_mm",     "medial_ap_mm",
      "axial_rotation_deg", "tf_lateral_force_N",    "tf_medial_force_N", "tf_total_force_N",
      "quadriceps_force_N", "patellofemoral_force_N"};
  for (const char* d : kDefault) {
    if (c == d) return true;
  }
  return c.starts_with("ligament_") && c.ends_with("_force_N");
}

SweepViewSummary WriteSweepView(const std::string& path, const std::string& label,
                                std::ostream& out) {
  const SweepContents s = ReadSweepFile(path);
  const SweepHeader& h = s.header;
  const size_t n = s.status_code.size();
  SweepViewSummary summary;
  summary.variants = static_cast<int>(n);

  // Body weight of the base configuration, for the page's forces in BW.
  double body_weight_N = NAN;
  try {
    Config config;
    config.MergeToml(h.base_config_toml, path + ": base_config_toml", true);
    config.AddMissingSharedKeys();  // a file from before the turning parts' keys
    body_weight_N = BuildModel(config).body_weight_N;
  } catch (const std::exception&) {
    // A base configuration this build cannot build: the page offers forces in N only.
  }

  out << "{\"label\":" << JsonString(label) << ",\"name\":" << JsonString(h.name)
      << ",\"description\":" << JsonString(h.description) << ",\"design\":" << JsonString(h.design)
      << ",\"body_weight_N\":" << JsonNumber(body_weight_N, 6)
      << ",\"factor_names\":" << JsonStrings(h.factor_names) << ",\"factor_labels\":[";
  // A categorical factor's level names (its values are their indices); [] for a numeric one.
  for (size_t j = 0; j < h.factor_names.size(); ++j) {
    out << (j ? "," : "") << JsonStrings(h.Labels(j));
  }
  out << "],\"variants\":[";
  for (size_t i = 0; i < n; ++i) {
    out << (i ? "," : "") << "{\"index\":" << i << ",\"status\":"
        << JsonString(s.status_code[i] == kVariantPending ? "pending" : s.status[i])
        << ",\"reason\":" << JsonString(s.reason[i])
        << ",\"factors\":" << JsonNumbers(h.factors[i], 8)
        << ",\"outcomes\":" << JsonNumbers(s.outcomes[i], 6) << "}";
  }
  out << "],\"outcome_names\":" << JsonStrings(h.layout.outcome_names)
      << ",\"outcome_units\":" << JsonStrings(h.layout.outcome_units);

  // Main effects, as genu summarize computes them.
  out << ",\"main_effects\":[";
  bool first = true;
  for (const MainEffect& e : MainEffects(s)) {
    out << (first ? "" : ",") << "{\"factor\":" << JsonString(e.factor)
        << ",\"outcome\":" << JsonString(e.outcome) << ",\"level\":" << JsonNumbers(e.level, 8)
        << ",\"mean\":" << JsonNumbers(e.mean, 6) << ",\"range\":" << JsonNumber(e.range(), 6)
        << "}";
    first = false;
  }

  // The key channels over activity %, [variant][point].
  out << "],\"channel_points\":" << h.layout.channel_points << ",\"channels\":{";
  first = true;
  for (size_t c = 0; h.layout.channel_points > 0 && c < h.layout.channel_names.size(); ++c) {
    const std::string& name = h.layout.channel_names[c];
    if (!IsSweepViewChannel(name)) continue;
    const std::vector<std::vector<double>> values = ReadSweepChannel(path, name);
    out << (first ? "" : ",") << JsonString(name)
        << ":{\"units\":" << JsonString(h.layout.channel_units[c]) << ",\"values\":[";
    for (size_t i = 0; i < values.size(); ++i) out << (i ? "," : "") << JsonNumbers(values[i], 6);
    out << "]}";
    first = false;
    ++summary.channels;
  }
  out << "}}";
  return summary;
}

}  // namespace genu
