// A small sweep file's header, written without running anything: three variants of two factors,
// two outcomes and one channel of `channel_points` points. For the sweep file's tests and the
// fuzz target of the result readers.
#pragma once

#include "sweep/sweep_file.h"

namespace genu::test {

inline SweepHeader SmallSweepHeader(int channel_points) {
  SweepHeader h;
  h.name = "small";
  h.design = "list";
  h.identity = "0123456789abcdef";
  h.shard = "0/1";
  h.factor_names = {"a", "b"};
  h.factors = {{1, 2}, {3, 4}, {5, 6}};
  h.layout.outcome_names = {"x_N", "y_deg"};
  h.layout.outcome_units = {"N", "deg"};
  h.layout.outcome_descriptions = {"x", "y"};
  h.layout.channel_names = {"flexion_deg"};
  h.layout.channel_units = {"deg"};
  h.layout.channel_descriptions = {"flexion"};
  h.layout.channel_points = channel_points;
  return h;
}

}  // namespace genu::test
