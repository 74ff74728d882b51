// A sweep specification (docs/sweep.md): a base run configuration, fixed overrides, factors
// (configuration paths with values or ranges) and a design, read from TOML. Turns a variant
// index into the factor values and the variant's resolved configuration.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "infra/designs.h"
#include "model/config.h"

namespace genu {

enum class DesignKind { kFullFactorial, kList, kLatinHypercube, kSobol, kSaltelli };
const char* DesignKindName(DesignKind kind);

// A factor varies one configuration key. A numeric factor's levels are numbers; a categorical
// one's are strings (an implant family: implant.type = ["pcr", "ps"]), and its `values` are the
// level indices 0, 1, ... that the design, the result file and the analysis carry.
struct Factor {
  std::string path;                 // a configuration key: numeric, or a string for labels
  std::vector<double> values;       // explicit levels (full factorial, list), or label indices
  std::vector<std::string> labels;  // a categorical factor's levels (empty: numeric)
  double low = 0.0, high = 0.0;     // range (sampled designs; or levels evenly spaced)
  bool has_range = false;
};

enum class OutputKind { kOutcomes, kChannels };

struct SweepSpec {
  std::string name, description;
  std::string source;             // the file (or embedded name) it was read from
  std::string text;               // its TOML text, stored in the result file
  std::string base;               // base run configuration file ("" = the embedded defaults)
  std::vector<std::string> sets;  // "path=value" applied to every variant, in order
  std::vector<Factor> factors;    // in path order
  DesignKind design = DesignKind::kFullFactorial;
  int samples = 0;  // latin_hypercube, sobol: variants; saltelli: base samples
  std::uint64_t seed = 1;
  OutputKind output = OutputKind::kChannels;
  int channel_points = 101;  // channels resampled to this many points over activity %

  // The design's factor values: one row per variant, one column per factor.
  std::vector<std::vector<double>> Variants() const;
  // The base configuration with the fixed overrides (validated: throws ConfigError with
  // every problem).
  Config BaseConfig() const;
  // The configuration of one variant: the base plus its factor values.
  Config VariantConfig(const Config& base, const std::vector<double>& values) const;
};

// Reads a sweep specification from a file, or from an embedded one ("data/sweeps/....toml")
// when no such file exists. Throws ConfigError naming the file, the key, the value and the
// rule, listing every problem.
SweepSpec LoadSweepSpec(const std::string& path);
SweepSpec ParseSweepSpec(const std::string& text, const std::string& source,
                         const std::string& directory);

}  // namespace genu
