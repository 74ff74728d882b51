// (sweep file) => the data the browser viewer shows of a sweep (`genu view`, docs/viewer.md):
// every variant's factors, status and outcomes, the main effects of `genu summarize`
// (MainEffects, sweep/analysis.h), and the key channels resampled over activity %.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace genu {

// The channels a sweep's page carries when the file has them: those of the default figures
// (flexion, condylar AP, axial rotation, the tibiofemoral and patellofemoral forces, F_Q) and
// every ligament bundle's force.
bool IsSweepViewChannel(const std::string& channel);

struct SweepViewSummary {
  int variants = 0, channels = 0;
};

// Writes the sweep at `path` as a JSON object to `out`; throws std::runtime_error naming the
// file and the dataset when it cannot be read.
SweepViewSummary WriteSweepView(const std::string& path, const std::string& label,
                                std::ostream& out);

}  // namespace genu
