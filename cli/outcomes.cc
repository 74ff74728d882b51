// `genu outcomes FILE.h5 [--json]`: the derived outcomes of every run in a result file.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/run_config.h"
#include "infra/quoting.h"
#include "results/run_file.h"
#include "sweep/sweep_file.h"

namespace genu::cli {
namespace {

// A sweep file: every variant's factors, status, reason and outcomes.
int PrintSweepOutcomes(const std::string& path, bool json) {
  SweepContents c;
  try {
    c = ReadSweepFile(path);
  } catch (const std::exception& e) {
    PrintBadInput("outcomes", e);
    return kExitBadInput;
  }
  const SweepHeader& h = c.header;
  const std::vector<std::string>& names = h.layout.outcome_names;
  if (json) {
    std::cout << "{\"file\": " << JsonString(path) << ", \"sweep\": " << JsonString(h.name)
              << ", \"design\": " << JsonString(h.design) << ", \"units\": {";
    for (size_t j = 0; j < names.size(); ++j) {
      std::cout << (j ? ", " : "") << JsonString(names[j]) << ": "
                << JsonString(h.layout.outcome_units[j]);
    }
    std::cout << "}, \"variants\": [";
    for (size_t i = 0; i < c.status_code.size(); ++i) {
      std::cout << (i ? ", " : "") << "{\"variant\": " << i << ", \"status\": "
                << JsonString(c.status_code[i] == kVariantPending ? "pending" : c.status[i])
                << ", \"reason\": " << JsonString(c.reason[i]) << ", \"factors\": {";
      for (size_t j = 0; j < h.factor_names.size(); ++j) {
        std::cout << (j ? ", " : "") << JsonString(h.factor_names[j]) << ": "
                  << (h.Labels(j).empty() ? JsonNumber(h.factors[i][j])
                                          : JsonString(h.FactorText(i, j)));
      }
      std::cout << "}, \"outcomes\": {";
      for (size_t j = 0; j < names.size(); ++j) {
        std::cout << (j ? ", " : "") << JsonString(names[j]) << ": "
                  << JsonNumber(c.outcomes[i][j]);
      }
      std::cout << "}}";
    }
    std::cout << "]}\n";
    return kExitOk;
  }
  std::cout << "sweep " << h.name << " (" << h.design << ", " << c.status_code.size()
            << " variants)\n";
  for (size_t i = 0; i < c.status_code.size(); ++i) {
    std::cout << "variant " << i << ": "
              << (c.status_code[i] == kVariantPending ? "pending" : c.status[i])
              << (c.reason[i].empty() ? "" : " (" + c.reason[i] + ")") << "\n";
    for (size_t j = 0; j < h.factor_names.size(); ++j) {
      if (h.Labels(j).empty()) {
        std::printf("  %-44s %12.6g (factor)\n", h.factor_names[j].c_str(), h.factors[i][j]);
      } else {
        std::printf("  %-44s %12s (factor)\n", h.factor_names[j].c_str(),
                    h.FactorText(i, j).c_str());
      }
    }
    for (size_t j = 0; j < names.size(); ++j) {
      std::printf("  %-44s %12.4g %s\n", names[j].c_str(), c.outcomes[i][j],
                  h.layout.outcome_units[j].c_str());
    }
  }
  return kExitOk;
}

int PrintOutcomes(const std::string& path, bool json) {
  if (IsSweepFile(path)) return PrintSweepOutcomes(path, json);
  std::vector<RunRecord> runs;
  try {
    for (const std::string& name : ListRuns(path)) runs.push_back(ReadRun(path, name));
  } catch (const std::exception& e) {
    PrintBadInput("outcomes", e);
    return kExitBadInput;
  }
  if (json) {
    std::cout << "{\"file\": " << JsonString(path) << ", \"runs\": [";
    for (size_t r = 0; r < runs.size(); ++r) {
      const RunRecord& run = runs[r];
      std::cout << (r ? ", " : "") << "{\"run\": " << JsonString(run.name)
                << ", \"status\": " << JsonString(run.status)
                << ", \"reason\": " << JsonString(run.reason) << ", \"outcomes\": {";
      for (size_t i = 0; i < run.outcomes.size(); ++i) {
        std::cout << (i ? ", " : "") << JsonString(run.outcomes[i].name) << ": "
                  << JsonNumber(run.outcomes[i].value);
      }
      std::cout << "}, \"units\": {";
      for (size_t i = 0; i < run.outcomes.size(); ++i) {
        std::cout << (i ? ", " : "") << JsonString(run.outcomes[i].name) << ": "
                  << JsonString(run.outcomes[i].units);
      }
      std::cout << "}}";
    }
    std::cout << "]}\n";
    return kExitOk;
  }
  for (const RunRecord& run : runs) {
    std::cout << "run " << run.name << ": " << run.status
              << (run.reason.empty() ? "" : " (" + run.reason + ")") << "\n";
    for (const Outcome& o : run.outcomes) {
      std::printf("  %-44s %12.4g %s\n", o.name.c_str(), o.value, o.units.c_str());
    }
  }
  return kExitOk;
}

}  // namespace

void RegisterOutcomes(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* sub = app.add_subcommand(
      "outcomes",
      "Print the derived outcomes (status, peaks, excursions, wall time, ...) of "
      "every run in a result file, or of every variant (with its factors) in a sweep file");
  sub->add_option("file", *path, "Result file written by genu simulate or genu sweep")->required();
  sub->add_flag("--json", *json, "Machine-readable output");
  sub->callback([path, json] { SetExitCode(PrintOutcomes(*path, *json)); });
}

}  // namespace genu::cli
