// Values as text in the formats genu writes: TOML (configuration files the importers write) and
// JSON (`genu outcomes --json`, the viewer's data). One definition of each escape.
#pragma once

#include <string>
#include <vector>

namespace genu {

// A TOML basic string: "..." with '"' and '\' escaped.
std::string TomlString(const std::string& s);
// Whether `s` can stand as a bare TOML key (letters, digits, '_' and '-').
bool IsBareTomlKey(const std::string& s);

// A JSON string: '"' and '\' escaped, control characters as \u00XX, and '<' as \u003c (so that
// "</script>" never ends a page's inline data).
std::string JsonString(const std::string& s);
// A JSON number with `digits` significant digits (17: the double exactly); null when not
// finite.
std::string JsonNumber(double v, int digits = 17);
std::string JsonNumbers(const std::vector<double>& v, int digits = 17);

}  // namespace genu
