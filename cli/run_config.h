// What every subcommand that takes a configuration shares: the optional CONFIG.toml files, the
// --set PATH=VALUE overrides, and turning them into a resolved Config (exit code 2 on bad
// input, with a message naming the file, the key, the value and the rule).
#pragma once

#include <CLI/CLI.hpp>

#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "model/config.h"

namespace genu::cli {

struct ConfigOptions {
  std::vector<std::string> files;  // optional user configurations, layered in order
  std::vector<std::string> sets;   // PATH=VALUE overrides, in order
  void Add(CLI::App* app, bool file_required);
  // The resolved configuration, collecting problems (Config::CollectProblems): the caller
  // ends with BuildModel, which throws every problem at once, or with ThrowIfProblems.
  Config Resolve() const;
};

// "genu COMMAND: bad input: PROBLEM" on stderr, one line per problem.
void PrintBadInput(std::string_view command, const std::exception& e);

inline constexpr int kExitOk = 0, kExitAbnormal = 1, kExitBadInput = 2, kExitInterrupted = 130;

}  // namespace genu::cli
