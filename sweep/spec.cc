#include "sweep/spec.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "infra/quoting.h"
#include "infra/spec_reading.h"
#include "model/embedded.h"

namespace genu {
namespace {

using Problems = SpecProblems;
std::string NumberText(double v) { return ExactNumberText(v); }

std::vector<double> Numbers(const toml::array& a, const std::string& key, Problems& problems) {
  std::vector<double> out;
  for (const toml::node& e : a) {
    const std::optional<double> v = e.value<double>();
    if (!v || !std::isfinite(*v)) {
      problems.Add(key, "must be an array of finite numbers");
      return {};
    }
    out.push_back(*v);
  }
  return out;
}

}  // namespace

const char* DesignKindName(DesignKind kind) {
  switch (kind) {
    case DesignKind::kFullFactorial:
      return "full_factorial";
    case DesignKind::kList:
      return "list";
    case DesignKind::kLatinHypercube:
      return "latin_hypercube";
    case DesignKind::kSobol:
      return "sobol";
    case DesignKind::kSaltelli:
      return "saltelli";
  }
  return "?";
}

SweepSpec ParseSweepSpec(const std::string& text, const std::string& source,
                         const std::string& directory) {
  SweepSpec spec;
  spec.source = source;
  spec.text = text;
  Problems problems{source, {}};
  const toml::table root = ParseSpecToml(text, source);
  const toml::table* sweep = root["sweep"].as_table();
  if (!sweep) throw ConfigError(source + ": no [sweep] table");
  CheckSpecKeys(*sweep, "sweep",
                {"name", "description", "base", "design", "samples", "seed", "output",
                 "channel_points", "set", "factors"},
                problems);
  spec.name = sweep->get("name") ? (*sweep)["name"].value_or(std::string()) : "";
  if (spec.name.empty()) problems.Add("sweep.name", "a name is required");
  spec.description = (*sweep)["description"].value_or(std::string());
  const std::string base = (*sweep)["base"].value_or(std::string());
  if (!base.empty()) spec.base = ResolveSpecPath(base, directory);
  const std::string design = (*sweep)["design"].value_or(std::string("full_factorial"));
  bool design_known = false;
  for (DesignKind d : {DesignKind::kFullFactorial, DesignKind::kList, DesignKind::kLatinHypercube,
                       DesignKind::kSobol, DesignKind::kSaltelli}) {
    if (design == DesignKindName(d)) {
      spec.design = d;
      design_known = true;
    }
  }
  if (!design_known) {
    problems.Add("sweep.design", "\"" + design +
                                     "\": valid designs are full_factorial, list, "
                                     "latin_hypercube, sobol, saltelli");
  }
  const double samples = (*sweep)["samples"].value_or(0.0);
  if (samples < 0 || samples != std::floor(samples) || samples > 1e7) {
    problems.Add("sweep.samples", NumberText(samples) + ": must be a whole number in [0, 1e7]");
  }
  spec.samples = static_cast<int>(samples);
  const bool sampled = spec.design == DesignKind::kLatinHypercube ||
                       spec.design == DesignKind::kSobol || spec.design == DesignKind::kSaltelli;
  if (sampled && spec.samples < 1) {
    problems.Add("sweep.samples", "design " + design + " needs samples >= 1");
  }
  const double seed = (*sweep)["seed"].value_or(1.0);
  if (seed < 0 || seed != std::floor(seed) || seed > 9.007199254740992e15) {
    problems.Add("sweep.seed", NumberText(seed) + ": must be a whole number >= 0");
  }
  spec.seed = static_cast<std::uint64_t>(seed);
  const std::string output = (*sweep)["output"].value_or(std::string("channels"));
  if (output == "outcomes") {
    spec.output = OutputKind::kOutcomes;
  } else if (output == "channels") {
    spec.output = OutputKind::kChannels;
  } else {
    problems.Add("sweep.output", "\"" + output + "\": valid outputs are outcomes, channels");
  }
  const double points = (*sweep)["channel_points"].value_or(101.0);
  if (points < 2 || points > 100000 || points != std::floor(points)) {
    problems.Add("sweep.channel_points",
                 NumberText(points) + ": must be a whole number in [2, 100000]");
  }
  spec.channel_points = static_cast<int>(points);

  if (const toml::table* set = (*sweep)["set"].as_table()) {
    for (const auto& [path, node] : *set) {
      std::ostringstream value;
      if (const auto* s = node.as_string()) {
        value << toml::value<std::string>(s->get());
      } else if (node.is_table()) {
        problems.Add("sweep.set." + std::string(path.str()),
                     "write the full dotted path as one quoted key, e.g. "
                     "\"implant.placement.tibial_slope_deg\" = 4.0");
        continue;
      } else {
        node.visit([&](const auto& n) { value << n; });
      }
      spec.sets.push_back(std::string(path.str()) + "=" + value.str());
    }
  }
  const toml::table* factors = (*sweep)["factors"].as_table();
  if (!factors || factors->empty())
    problems.Add("sweep.factors", "at least one factor is required");
  if (factors) {
    for (const auto& [path, node] : *factors) {
      const std::string key = "sweep.factors.\"" + std::string(path.str()) + "\"";
      const toml::table* f = node.as_table();
      if (!f) {
        problems.Add(key, "must be a table with values = [...] or range = [low, high]");
        continue;
      }
      Factor factor;
      factor.path = std::string(path.str());
      for (const auto& [k, v] : *f) {
        if (k.str() != "values" && k.str() != "range" && k.str() != "levels") {
          problems.Add(key + "." + std::string(k.str()),
                       "unknown key (valid: values, range, levels)");
        }
      }
      if (const toml::array* v = (*f)["values"].as_array()) {
        if (!v->empty() && v->front().is_string()) {
          // A categorical factor: every level a string, distinct, each its index.
          for (size_t i = 0; i < v->size(); ++i) {
            const std::optional<std::string> label = (*v)[i].value<std::string>();
            if (!label || label->empty() || label->find('\n') != std::string::npos) {
              problems.Add(key + ".values",
                           "a categorical factor's levels are all non-empty one-line strings");
              break;
            }
            if (std::find(factor.labels.begin(), factor.labels.end(), *label) !=
                factor.labels.end()) {
              problems.Add(key + ".values", "\"" + *label + "\" is listed twice");
            }
            factor.labels.push_back(*label);
            factor.values.push_back(static_cast<double>(i));
          }
          if (sampled) {
            problems.Add(key, "a categorical factor needs design full_factorial or list (design " +
                                  design + " samples a range)");
          }
        } else {
          factor.values = Numbers(*v, key + ".values", problems);
        }
        if (factor.values.empty()) problems.Add(key + ".values", "needs at least one value");
      }
      if (const toml::array* r = (*f)["range"].as_array()) {
        const std::vector<double> range = Numbers(*r, key + ".range", problems);
        if (range.size() != 2 || !(range[0] < range[1])) {
          problems.Add(key + ".range", "must be [low, high] with low < high");
        } else {
          factor.low = range[0];
          factor.high = range[1];
          factor.has_range = true;
        }
      }
      const double levels = (*f)["levels"].value_or(0.0);
      if (factor.has_range && !sampled) {
        if (levels < 2 || levels != std::floor(levels) || levels > 1e6) {
          problems.Add(key + ".levels",
                       "a range in a " + design + " design needs levels >= 2 (whole)");
        } else {
          for (int i = 0; i < levels; ++i) {
            factor.values.push_back(factor.low + (factor.high - factor.low) * i / (levels - 1));
          }
        }
      }
      if (sampled && !factor.has_range && factor.labels.empty()) {
        problems.Add(key, "design " + design + " needs range = [low, high]");
      }
      if (!sampled && factor.values.empty() && !factor.has_range) {
        problems.Add(key, "needs values = [...] or range = [low, high] with levels");
      }
      spec.factors.push_back(factor);
    }
  }
  const int k = static_cast<int>(spec.factors.size());
  if (spec.design == DesignKind::kList && k > 0) {
    for (const Factor& f : spec.factors) {
      if (f.values.size() != spec.factors.front().values.size()) {
        problems.Add("sweep.factors",
                     "a list design needs the same number of values for every factor");
        break;
      }
    }
  }
  if (spec.design == DesignKind::kSobol && k > kMaxSobolDimensions) {
    problems.Add("sweep.factors", "a sobol design takes at most " +
                                      std::to_string(kMaxSobolDimensions) + " factors");
  }
  if (spec.design == DesignKind::kSaltelli && 2 * k > kMaxSobolDimensions) {
    problems.Add("sweep.factors", "a saltelli design takes at most " +
                                      std::to_string(kMaxSobolDimensions / 2) + " factors");
  }
  problems.ThrowIfAny();
  if (spec.design == DesignKind::kFullFactorial) {
    double n = 1;
    for (const Factor& f : spec.factors) n *= f.values.size();
    if (n > 1e7)
      throw ConfigError(source + ": sweep.factors: the full factorial has " + NumberText(n) +
                        " variants (at most 1e7)");
  }
  return spec;
}

SweepSpec LoadSweepSpec(const std::string& path) {
  if (const std::optional<std::string> text = ReadSpecFile(path, "sweep specification")) {
    return ParseSweepSpec(*text, path, std::filesystem::path(path).parent_path().string());
  }
  for (const EmbeddedFile& f : EmbeddedFiles()) {
    if (f.name == path) return ParseSweepSpec(std::string(f.text), path, "");
  }
  throw ConfigError(path + ": cannot read the sweep specification");
}

std::vector<std::vector<double>> SweepSpec::Variants() const {
  const int k = static_cast<int>(factors.size());
  std::vector<std::vector<double>> rows;
  switch (design) {
    case DesignKind::kFullFactorial: {
      std::vector<int> levels;
      for (const Factor& f : factors) levels.push_back(static_cast<int>(f.values.size()));
      rows = FullFactorialLevels(levels);
      for (auto& row : rows) {
        for (int j = 0; j < k; ++j) row[j] = factors[j].values[static_cast<size_t>(row[j])];
      }
      return rows;
    }
    case DesignKind::kList: {
      const size_t n = factors.front().values.size();
      rows.assign(n, std::vector<double>(k));
      for (size_t i = 0; i < n; ++i) {
        for (int j = 0; j < k; ++j) rows[i][j] = factors[j].values[i];
      }
      return rows;
    }
    case DesignKind::kLatinHypercube:
      rows = LatinHypercube(samples, k, seed);
      break;
    case DesignKind::kSobol:
      rows = Sobol(samples, k, seed);
      break;
    case DesignKind::kSaltelli:
      rows = Saltelli(samples, k, seed);
      break;
  }
  for (auto& row : rows) {
    for (int j = 0; j < k; ++j)
      row[j] = factors[j].low + (factors[j].high - factors[j].low) * row[j];
  }
  return rows;
}

Config SweepSpec::BaseConfig() const {
  Config config = Config::Defaults();
  config.CollectProblems();
  if (!base.empty()) config.MergeFile(base);
  for (const std::string& s : sets) config.Set(s, source + " [sweep.set]");
  for (const Factor& f : factors) {
    if (!config.Has(f.path)) {
      config.Report(source + ": sweep.factors.\"" + f.path +
                    "\": no such configuration key (genu config lists them)" +
                    Config::RenamedKeyHint(f.path));
    } else if (f.labels.empty() &&
               !std::holds_alternative<double>(config.entries().at(f.path).value)) {
      config.Report(source + ": sweep.factors.\"" + f.path +
                    "\": not a number; a numeric factor varies a numeric key (a string key "
                    "takes string values)");
    } else if (!f.labels.empty() &&
               !std::holds_alternative<std::string>(config.entries().at(f.path).value)) {
      config.Report(source + ": sweep.factors.\"" + f.path +
                    "\": not a string key; a categorical factor's levels are strings");
    }
  }
  config.ThrowIfProblems();
  config.CollectProblems(false);
  return config;
}

Config SweepSpec::VariantConfig(const Config& base_config,
                                const std::vector<double>& values) const {
  Config config = base_config;
  // Categorical factors first: a string key may select a section's template (implant.type),
  // which resets that section, so the numeric factors inside it apply after the switch.
  std::vector<size_t> order;
  for (size_t j = 0; j < factors.size(); ++j) {
    if (!factors[j].labels.empty()) order.push_back(j);
  }
  for (size_t j = 0; j < factors.size(); ++j) {
    if (factors[j].labels.empty()) order.push_back(j);
  }
  for (size_t j : order) {
    const Factor& f = factors[j];
    const std::string value = f.labels.empty()
                                  ? NumberText(values[j])
                                  : TomlString(f.labels.at(static_cast<size_t>(values[j])));
    config.Set(f.path + "=" + value, "sweep factor");
  }
  return config;
}

}  // namespace genu
