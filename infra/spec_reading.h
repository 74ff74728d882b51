// What reading a sweep or calibration specification (TOML) shares: collecting every problem
// as "<file>: <key>: <rule>", parsing with line and column in the message, checking a table's
// keys against the valid ones, resolving a path against the specification's folder, and
// writing a number so that it reads back exactly.
#pragma once

#include <toml++/toml.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "infra/config_error.h"

namespace genu {

struct SpecProblems {
  std::string source;
  std::vector<std::string> lines;
  void Add(const std::string& key, const std::string& rule) {
    lines.push_back(source + ": " + key + ": " + rule);
  }
  // One ConfigError listing every problem, one per line.
  void ThrowIfAny() const;
};

// Throws ConfigError "<source>:<line>:<column>: malformed TOML: ..." when it does not parse.
toml::table ParseSpecToml(const std::string& text, const std::string& source);

// A problem for each key of `t` not in `keys`, listing the valid ones.
void CheckSpecKeys(const toml::table& t, const std::string& where,
                   std::initializer_list<const char*> keys, SpecProblems& problems);

// The text of a specification file, or nullopt when it cannot be read; throws ConfigError
// "PATH: is a directory, not a WHAT" for a folder.
std::optional<std::string> ReadSpecFile(const std::string& path, const std::string& what);

// `file` as given when absolute (or no folder is known), else relative to `directory`.
std::string ResolveSpecPath(const std::string& file, const std::string& directory);

// The shortest text of %.17g precision that reads back to the same double.
std::string ExactNumberText(double v);

}  // namespace genu
