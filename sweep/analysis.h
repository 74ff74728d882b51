// Analysis of a finished sweep: main effects of each factor on each outcome, and Sobol
// first-order and total sensitivity indices when the design is Saltelli's.
#pragma once

#include <string>
#include <vector>

#include "sweep/sweep_file.h"

namespace genu {

// Mean of an outcome over the completed variants at each level of one factor. A factor with
// at most 10 distinct values is grouped by value; otherwise by quartile of its values.
struct MainEffect {
  std::string factor, outcome;
  std::vector<double> level;       // the value (or the bin's mean factor value; a label's index)
  std::vector<std::string> label;  // a categorical factor's level names (empty: numeric)
  std::vector<double> mean;        // the outcome's mean there
  std::vector<int> count;
  double range() const;  // max - min of the means: the effect's size
};
std::vector<MainEffect> MainEffects(const SweepContents& sweep);

// Saltelli et al. 2010 (Comput Phys Commun 181:259), their Table 2: first order
// S_j = mean(f(B) (f(A_B^j) - f(A))) / V, total ST_j = mean((f(A) - f(A_B^j))^2) / (2 V)
// (Jansen's estimator), V the variance of f over the A and B rows; base samples with a failed
// run are left out. Only for a design = "saltelli" sweep.
struct SobolIndex {
  std::string factor, outcome;
  double first_order = 0.0, total = 0.0;
  int samples = 0;  // base samples used
};
std::vector<SobolIndex> SobolIndices(const SweepContents& sweep);

// Writes a summary folder: summary.txt (the outcome table, main effects, Sobol indices),
// outcomes.csv, and PNG + SVG scatter plots of the key outcomes against each factor
// (gnuplot); returns the summary text.
std::string WriteSweepSummary(const std::string& sweep_file, const std::string& folder);

}  // namespace genu
