#include "sweep/analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace genu {
namespace {

// Outcomes shown in the summary's plots (MODEL.md §10's headline results).
const char* const kKeyOutcomes[] = {"max_flexion_deg",
                                    "lateral_ap_excursion_mm",
                                    "medial_ap_excursion_mm",
                                    "axial_rotation_range_deg",
                                    "peak_quadriceps_force_BW",
                                    "peak_tibiofemoral_force_BW",
                                    "peak_patellofemoral_force_BW"};

std::string Quoted(const std::string& s) { return "'" + s + "'"; }

}  // namespace

double MainEffect::range() const {
  double lo = INFINITY, hi = -INFINITY;
  for (double m : mean) {
    if (std::isfinite(m)) {
      lo = std::min(lo, m);
      hi = std::max(hi, m);
    }
  }
  return hi >= lo ? hi - lo : NAN;
}

std::vector<MainEffect> MainEffects(const SweepContents& s) {
  std::vector<MainEffect> out;
  const SweepHeader& h = s.header;
  const size_t n = s.status_code.size();
  for (size_t j = 0; j < h.factor_names.size(); ++j) {
    std::vector<double> values;
    for (size_t i = 0; i < n; ++i) values.push_back(h.factors[i][j]);
    std::vector<double> distinct = values;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    // Group of each variant: its distinct value, or its quartile bin.
    std::vector<int> group(n);
    int groups;
    if (distinct.size() <= 10) {
      groups = static_cast<int>(distinct.size());
      for (size_t i = 0; i < n; ++i) {
        group[i] = static_cast<int>(std::lower_bound(distinct.begin(), distinct.end(), values[i]) -
                                    distinct.begin());
      }
    } else {
      groups = 4;
      std::vector<size_t> order(n);
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(),
                       [&](size_t a, size_t b) { return values[a] < values[b]; });
      for (size_t r = 0; r < n; ++r) group[order[r]] = static_cast<int>(4 * r / n);
    }
    for (size_t k = 0; k < h.layout.outcome_names.size(); ++k) {
      MainEffect e;
      e.factor = h.factor_names[j];
      e.outcome = h.layout.outcome_names[k];
      e.level.assign(groups, 0.0);
      e.mean.assign(groups, 0.0);
      e.count.assign(groups, 0);
      std::vector<double> level_sum(groups, 0.0);
      std::vector<int> level_count(groups, 0);
      for (size_t i = 0; i < n; ++i) {
        level_sum[group[i]] += values[i];
        ++level_count[group[i]];
        const double y = s.outcomes[i][k];
        if (s.status_code[i] != kVariantCompleted || !std::isfinite(y)) continue;
        e.mean[group[i]] += y;
        ++e.count[group[i]];
      }
      for (int g = 0; g < groups; ++g) {
        e.level[g] = level_count[g] ? level_sum[g] / level_count[g] : NAN;
        e.mean[g] = e.count[g] ? e.mean[g] / e.count[g] : NAN;
      }
      const std::vector<std::string> labels = h.Labels(j);
      if (!labels.empty()) {
        for (double level : e.level) {
          const bool named = level >= 0 && level < static_cast<double>(labels.size());
          e.label.push_back(named ? labels[static_cast<size_t>(level)] : "?");
        }
      }
      out.push_back(std::move(e));
    }
  }
  return out;
}

std::vector<SobolIndex> SobolIndices(const SweepContents& s) {
  std::vector<SobolIndex> out;
  if (s.header.design != "saltelli") return out;
  const size_t k = s.header.factor_names.size();
  const size_t rows = k + 2;
  const size_t base = s.status_code.size() / rows;
  for (size_t o = 0; o < s.header.layout.outcome_names.size(); ++o) {
    // Base samples whose k + 2 runs all completed.
    std::vector<size_t> use;
    for (size_t i = 0; i < base; ++i) {
      bool ok = true;
      for (size_t r = 0; r < rows; ++r) {
        const size_t v = i * rows + r;
        ok = ok && s.status_code[v] == kVariantCompleted && std::isfinite(s.outcomes[v][o]);
      }
      if (ok) use.push_back(i);
    }
    if (use.size() < 2) continue;
    auto f = [&](size_t i, size_t r) { return s.outcomes[i * rows + r][o]; };
    double mean = 0.0;
    for (size_t i : use) mean += f(i, 0) + f(i, 1);
    mean /= 2.0 * use.size();
    double var = 0.0;
    for (size_t i : use)
      var += (f(i, 0) - mean) * (f(i, 0) - mean) + (f(i, 1) - mean) * (f(i, 1) - mean);
    var /= 2.0 * use.size() - 1.0;
    for (size_t j = 0; j < k; ++j) {
      SobolIndex idx;
      idx.factor = s.header.factor_names[j];
      idx.outcome = s.header.layout.outcome_names[o];
      idx.samples = static_cast<int>(use.size());
      double first = 0.0, total = 0.0;
      for (size_t i : use) {
        const double fa = f(i, 0), fb = f(i, 1), fab = f(i, 2 + j);
        first += fb * (fab - fa);
        total += (fa - fab) * (fa - fab);
      }
      idx.first_order = var > 0 ? first / use.size() / var : NAN;
      idx.total = var > 0 ? total / (2.0 * use.size()) / var : NAN;
      out.push_back(idx);
    }
  }
  return out;
}

std::string WriteSweepSummary(const std::string& path, const std::string& folder) {
  namespace fs = std::filesystem;
  const SweepContents s = ReadSweepFile(path);
  const SweepHeader& h = s.header;
  fs::create_directories(folder);
  std::ostringstream txt;
  const size_t n = s.status_code.size();
  const long done = n - std::count(s.status_code.begin(), s.status_code.end(), kVariantPending);
  const long completed = std::count(s.status_code.begin(), s.status_code.end(), kVariantCompleted);
  txt << "sweep " << h.name << ": " << h.description << "\n"
      << "design " << h.design << ", " << n << " variants: " << done << " finished, " << completed
      << " completed, " << done - completed << " failed\n\n";
  // The outcome table (CSV), and its key columns in the text.
  {
    std::ofstream csv(fs::path(folder) / "outcomes.csv");
    csv << "variant,status";
    for (const std::string& f : h.factor_names) csv << "," << f;
    for (size_t k = 0; k < h.layout.outcome_names.size(); ++k) {
      csv << "," << h.layout.outcome_names[k] << " [" << h.layout.outcome_units[k] << "]";
    }
    csv << ",reason\n";
    csv.precision(10);
    for (size_t i = 0; i < n; ++i) {
      csv << i << "," << (s.status_code[i] == kVariantPending ? "pending" : s.status[i]);
      for (size_t j = 0; j < h.factor_names.size(); ++j) csv << "," << h.FactorText(i, j);
      for (double v : s.outcomes[i]) csv << "," << v;
      std::string why = s.reason[i];
      std::replace(why.begin(), why.end(), '"', '\'');
      csv << ",\"" << why << "\"\n";
    }
  }
  std::vector<size_t> key;
  for (const char* name : kKeyOutcomes) {
    for (size_t k = 0; k < h.layout.outcome_names.size(); ++k) {
      if (h.layout.outcome_names[k] == name) key.push_back(k);
    }
  }
  txt << "Main effects: mean of each outcome at each factor level (completed variants)\n";
  for (const MainEffect& e : MainEffects(s)) {
    if (std::find(std::begin(kKeyOutcomes), std::end(kKeyOutcomes), e.outcome) ==
        std::end(kKeyOutcomes)) {
      continue;
    }
    char line[160];
    std::snprintf(line, sizeof line, "  %-40s %-30s range %9.4g:", e.factor.c_str(),
                  e.outcome.c_str(), e.range());
    txt << line;
    for (size_t g = 0; g < e.mean.size(); ++g) {
      if (e.label.empty()) {
        std::snprintf(line, sizeof line, "  %.4g -> %.4g", e.level[g], e.mean[g]);
      } else {
        std::snprintf(line, sizeof line, "  %s -> %.4g", e.label[g].c_str(), e.mean[g]);
      }
      txt << line;
    }
    txt << "\n";
  }
  const std::vector<SobolIndex> sobol = SobolIndices(s);
  if (!sobol.empty()) {
    txt << "\nSobol indices (Saltelli 2010 first order, Jansen total)\n";
    for (const SobolIndex& i : sobol) {
      if (std::find(std::begin(kKeyOutcomes), std::end(kKeyOutcomes), i.outcome) ==
          std::end(kKeyOutcomes)) {
        continue;
      }
      char line[200];
      std::snprintf(line, sizeof line, "  %-40s %-30s S1 %7.3f  ST %7.3f  (%d samples)\n",
                    i.factor.c_str(), i.outcome.c_str(), i.first_order, i.total, i.samples);
      txt << line;
    }
  } else {
    txt << "\n(Sobol indices need design = \"saltelli\")\n";
  }
  // Scatter plots: every key outcome against every factor, completed variants.
  {
    std::ofstream data(fs::path(folder) / "completed.dat");
    data.precision(10);
    for (size_t i = 0; i < n; ++i) {
      if (s.status_code[i] != kVariantCompleted) continue;
      for (double v : h.factors[i]) data << v << " ";
      for (double v : s.outcomes[i]) data << v << " ";
      data << "\n";
    }
    std::ofstream gp(fs::path(folder) / "plots.gp");
    gp << "# Generated by genu summarize; rerun with: gnuplot plots.gp\n";
    const size_t k = h.factor_names.size();
    for (const char* term : {"pngcairo size 640,480", "svg size 640,480"}) {
      const std::string ext = std::string(term).rfind("png", 0) == 0 ? "png" : "svg";
      for (size_t j = 0; j < k; ++j) {
        for (size_t o : key) {
          std::string base = h.layout.outcome_names[o] + "_vs_" + h.factor_names[j];
          std::replace(base.begin(), base.end(), '.', '_');
          gp << "set terminal " << term << "\nset output " << Quoted(base + "." + ext)
             << "\nset grid\nset key off\nset xlabel " << Quoted(h.factor_names[j])
             << " noenhanced\nset ylabel "
             << Quoted(h.layout.outcome_names[o] + " [" + h.layout.outcome_units[o] + "]")
             << " noenhanced\nplot 'completed.dat' using " << j + 1 << ":" << k + o + 1
             << " with points pt 7 ps 0.8\n";
        }
      }
    }
  }
  const std::string command = "cd '" + folder + "' && gnuplot plots.gp 2>gnuplot.log";
  if (std::system(command.c_str()) != 0) {
    throw std::runtime_error("gnuplot failed (is Debian's gnuplot-nox installed? see " + folder +
                             "/gnuplot.log)");
  }
  std::ofstream(fs::path(folder) / "summary.txt") << txt.str();
  return txt.str();
}

}  // namespace genu
