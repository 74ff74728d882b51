// Reads the declarations of model/key_schema.h from the embedded data files' lines.
#include "model/key_schema.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "model/config.h"
#include "model/embedded.h"

namespace genu {
namespace {

std::string Trim(std::string_view s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string_view::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return std::string(s.substr(a, b - a + 1));
}

// The position of the line's comment '#' outside a quoted string, or npos.
size_t CommentStart(const std::string& line) {
  bool quoted = false;
  char quote = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '\\' && quote == '"') {
        ++i;
      } else if (ch == quote) {
        quoted = false;
      }
    } else if (ch == '"' || ch == '\'') {
      quoted = true;
      quote = ch;
    } else if (ch == '#') {
      return i;
    }
  }
  return std::string::npos;
}

double ParseBound(const std::string& text, const std::string& where) {
  const std::string t = Trim(text);
  if (t == "inf" || t == "+inf") return HUGE_VAL;
  if (t == "-inf") return -HUGE_VAL;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || *end != '\0' || errno != 0) {
    throw std::logic_error(where + ": the range's bound '" + t + "' is not a number");
  }
  return v;
}

// "[min, max] meaning" or "meaning" into the declaration.
void ParseComment(const std::string& comment, const std::string& where, KeyDeclaration& d) {
  std::string c = Trim(comment);
  if (c.rfind("[fixed]", 0) == 0) {
    d.fixed = true;
    c = Trim(c.substr(7));
  } else if (!c.empty() && c.front() == '[') {
    const size_t close = c.find(']');
    const size_t comma = c.find(',');
    if (close == std::string::npos || comma == std::string::npos || comma > close) {
      throw std::logic_error(where + ": a declared range is written [min, max]");
    }
    d.ranged = true;
    d.min = ParseBound(c.substr(1, comma - 1), where);
    d.max = ParseBound(c.substr(comma + 1, close - comma - 1), where);
    if (!(d.min <= d.max)) throw std::logic_error(where + ": the range's min exceeds its max");
    c = Trim(c.substr(close + 1));
  }
  d.meaning = c;
}

// Per key, one declaration per file that declares it (templates of one section may differ).
using Declarations = std::map<std::string, std::vector<KeyDeclaration>, std::less<>>;

void ReadFile(std::string_view name, std::string_view text, Declarations& out) {
  std::istringstream lines{std::string(text)};
  std::string line, table;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    const std::string t = Trim(line);
    if (t.empty() || t.front() == '#') continue;
    if (t.front() == '[') {
      std::string header = t.substr(1, t.find(']') - 1);
      std::string clean;
      for (char ch : header) {
        if (ch != '"' && ch != ' ') clean += ch;
      }
      table = clean;
      continue;
    }
    const size_t eq = t.find('=');
    if (eq == std::string::npos) continue;  // the continuation of a multi-line value
    const std::string key = Trim(t.substr(0, eq));
    if (key.empty() || key.find_first_of("\"' ") != std::string::npos) continue;
    const std::string path = table.empty() ? key : table + "." + key;
    KeyDeclaration d;
    d.file = std::string(name);
    const size_t hash = CommentStart(t);
    d.default_text =
        Trim(t.substr(eq + 1, hash == std::string::npos ? std::string::npos : hash - eq - 1));
    if (hash != std::string::npos) {
      ParseComment(t.substr(hash + 1), std::string(name) + ":" + std::to_string(number), d);
    }
    // A member key is declared once for its set, by the first member that states a range or
    // a meaning.
    const std::string wildcard = Config::MemberWildcard(path);
    std::vector<KeyDeclaration>& list = out[wildcard.empty() ? path : wildcard];
    if (!list.empty() && list.back().file == d.file) {
      if (wildcard.empty()) {
        throw std::logic_error(std::string(name) + ":" + std::to_string(number) + ": " + path +
                               " is declared twice");
      }
      if (d.ranged || !d.meaning.empty()) {
        if (list.back().ranged || !list.back().meaning.empty()) {
          throw std::logic_error(std::string(name) + ":" + std::to_string(number) + ": " + path +
                                 " declares its set's key again (declare it on the first member)");
        }
        list.back() = d;
      }
      continue;
    }
    list.push_back(d);
  }
}

const Declarations& All() {
  static const Declarations all = [] {
    Declarations d;
    for (const std::string& name : Config::SchemaFiles()) {
      ReadFile(name, EmbeddedFileText(name), d);
    }
    return d;
  }();
  return all;
}

}  // namespace

const KeyDeclaration* DeclarationOf(std::string_view path, std::string_view file) {
  const Declarations& all = All();
  // A member key: one declaration for its set.
  const std::string wildcard = Config::MemberWildcard(path);
  const auto it = all.find(wildcard.empty() ? path : std::string_view(wildcard));
  if (it == all.end()) return nullptr;
  for (const KeyDeclaration& d : it->second) {
    if (d.file == file && (d.ranged || d.fixed)) return &d;
  }
  // The file states no rule for it (a family that only changes a value, or explains it, or no
  // template named): the first declaration that states one, else the file's own.
  for (const KeyDeclaration& d : it->second) {
    if (d.ranged || d.fixed) return &d;
  }
  for (const KeyDeclaration& d : it->second) {
    if (d.file == file) return &d;
  }
  // No template named: the first declaration that states a rule.
  for (const KeyDeclaration& d : it->second) {
    if (d.ranged || d.fixed) return &d;
  }
  return &it->second.front();
}

bool DeclaresKey(std::string_view path, std::string_view file) {
  const KeyDeclaration* d = DeclarationOf(path, file);
  return d && d->file == file && (d->ranged || d->fixed);
}

}  // namespace genu
