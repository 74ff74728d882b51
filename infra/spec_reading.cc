#include "infra/spec_reading.h"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace genu {

std::optional<std::string> ReadSpecFile(const std::string& path, const std::string& what) {
  if (std::filesystem::is_directory(path)) {
    throw ConfigError(path + ": is a directory, not a " + what);
  }
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void SpecProblems::ThrowIfAny() const {
  if (lines.empty()) return;
  std::string all;
  for (const std::string& l : lines) all += (all.empty() ? "" : "\n") + l;
  throw ConfigError(all);
}

toml::table ParseSpecToml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << source << ":" << e.source().begin.line << ":" << e.source().begin.column
        << ": malformed TOML: " << e.description();
    throw ConfigError(msg.str());
  }
}

void CheckSpecKeys(const toml::table& t, const std::string& where,
                   std::initializer_list<const char*> keys, SpecProblems& problems) {
  for (const auto& [key, node] : t) {
    bool known = false;
    for (const char* k : keys) known = known || key.str() == k;
    if (!known) {
      std::string valid;
      for (const char* k : keys) valid += (valid.empty() ? "" : ", ") + std::string(k);
      problems.Add(where + "." + std::string(key.str()),
                   "unknown key (valid keys in " + where + ": " + valid + ")");
    }
  }
}

std::string ResolveSpecPath(const std::string& file, const std::string& directory) {
  const std::filesystem::path p(file);
  return p.is_absolute() || directory.empty() ? file
                                              : (std::filesystem::path(directory) / p).string();
}

std::string ExactNumberText(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

}  // namespace genu
