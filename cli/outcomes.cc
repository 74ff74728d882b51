// `genu outcomes FILE.h5 [--json]`: the derived outcomes of every run in a result file.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/run_config.h"
#include "results/run_file.h"

namespace genu::cli {
namespace {

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string JsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

int PrintOutcomes(const std::string& path, bool json) {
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
      "every run in a result file");
  sub->add_option("file", *path, "Result file written by genu simulate")->required();
  sub->add_flag("--json", *json, "Machine-readable output");
  sub->callback([path, json] { SetExitCode(PrintOutcomes(*path, *json)); });
}

}  // namespace genu::cli
