#include "model/config.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "model/config_toml.h"
#include "model/embedded.h"
#include "model/key_schema.h"

namespace genu {

namespace {

// Shortest of %.15g / %.17g that reads back to the same double.
std::string NumberText(double d) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g", d);
  if (std::strtod(buf, nullptr) != d) std::snprintf(buf, sizeof buf, "%.17g", d);
  std::string out = buf;
  if (out == "nan" || out == "-nan") return "nan";
  if (out == "inf" || out == "-inf") return out;
  return out;
}

const char* KindName(const ConfigValue& v) {
  switch (v.index()) {
    case 0:
      return "number";
    case 1:
      return "boolean";
    case 2:
      return "string";
    default:
      return "array of numbers";
  }
}

// "a number", "an array of numbers", ...
std::string WithArticle(const ConfigValue& v) {
  return std::string(v.index() == 3 ? "an " : "a ") + KindName(v);
}

std::string ValueText(const ConfigValue& v) {
  std::ostringstream out;
  if (const double* d = std::get_if<double>(&v)) {
    out << NumberText(*d);
  } else if (const bool* b = std::get_if<bool>(&v)) {
    out << (*b ? "true" : "false");
  } else if (const std::string* s = std::get_if<std::string>(&v)) {
    out << toml::value<std::string>(*s);
  } else {
    const auto& a = std::get<std::vector<double>>(v);
    out << "[";
    for (size_t i = 0; i < a.size(); ++i) out << (i ? ", " : "") << NumberText(a[i]);
    out << "]";
  }
  return out.str();
}

// Converts one TOML leaf; throws ConfigError for kinds genu does not use.
ConfigValue FromToml(const toml::node& node, const std::string& path, const std::string& source) {
  if (auto v = node.as_floating_point()) return v->get();
  if (auto v = node.as_integer()) return static_cast<double>(v->get());
  if (auto v = node.as_boolean()) return v->get();
  if (auto v = node.as_string()) return v->get();
  if (auto a = node.as_array()) {
    std::vector<double> out;
    for (const toml::node& e : *a) {
      if (auto f = e.as_floating_point()) {
        out.push_back(f->get());
      } else if (auto i = e.as_integer()) {
        out.push_back(static_cast<double>(i->get()));
      } else {
        throw ConfigError(source + ": " + path + ": arrays must hold numbers only");
      }
    }
    return out;
  }
  throw ConfigError(source + ": " + path +
                    ": unsupported value kind (use numbers, booleans, "
                    "strings or arrays of numbers)");
}

// The leaves of a TOML table as (dotted path, value); a leaf of a kind genu does not use is
// passed to `problem` and left out.
template <typename OnProblem>
void Flatten(const toml::table& table, const std::string& prefix, const std::string& source,
             std::vector<std::pair<std::string, ConfigValue>>& out, OnProblem&& problem) {
  for (const auto& [key, node] : table) {
    const std::string path =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const toml::table* sub = node.as_table()) {
      Flatten(*sub, path, source, out, problem);
    } else {
      try {
        out.emplace_back(path, FromToml(node, path, source));
      } catch (const ConfigError& e) {
        problem(e.what());
      }
    }
  }
}

// Sections whose keys depend on a type: each embedded file under `folder` is the template of
// the type it declares in `<section>.type`; the defaults hold `default_type`'s template. The
// `shared` file (none: "") holds keys that every template of the section has, merged before
// the template, so that a template may give them other defaults.
struct TemplatedSection {
  std::string_view section, folder, default_type, shared;
};
constexpr TemplatedSection kTemplatedSections[] = {
    {"implant", "data/implants/", "pcr", "data/implant_bearing.toml"},
    {"activity", "data/activities/", "deep_knee_bend", ""},
};

// Open member sets of a subject: members are named freely and carry the keys of the embedded
// members. A file that sets subject.name defines a subject and brings its own sets.
constexpr std::string_view kMemberSets[] = {"subject.ligaments", "subject.muscles",
                                            "subject.wrapping"};

struct Template {
  std::string_view section;
  std::string type;
  std::string base;             // the template it extends ("" for none): section.base
  std::string_view name, text;  // the embedded file, which lives for the program
};

// Every embedded template, read once.
const std::vector<Template>& Templates() {
  static const std::vector<Template> templates = [] {
    std::vector<Template> out;
    for (const EmbeddedFile& f : EmbeddedFiles()) {
      for (const TemplatedSection& s : kTemplatedSections) {
        if (f.name.substr(0, s.folder.size()) != s.folder) continue;
        const toml::table t = toml::parse(f.text, std::string(f.name));
        const std::optional<std::string_view> type = t[s.section]["type"].value<std::string_view>();
        if (!type) throw std::logic_error(std::string(f.name) + ": template without a type");
        const std::string base(t[s.section]["base"].value_or(std::string_view{}));
        out.push_back({s.section, std::string(*type), base, f.name, f.text});
      }
    }
    return out;
  }();
  return templates;
}

const Template* FindTemplate(std::string_view section, std::string_view type) {
  for (const Template& t : Templates()) {
    if (t.section == section && t.type == type) return &t;
  }
  return nullptr;
}

// A template and the templates it extends, the base-most first (docs/design_rationale.md,
// "Implant families"): merged in this order, a family's file holds only what it changes.
std::vector<const Template*> TemplateChain(const Template& t) {
  std::vector<const Template*> chain{&t};
  while (!chain.front()->base.empty()) {
    const Template* base = FindTemplate(t.section, chain.front()->base);
    if (!base || chain.size() > 8) {
      throw std::logic_error(std::string(chain.front()->name) + ": " + std::string(t.section) +
                             ".base = \"" + chain.front()->base + "\": no such template");
    }
    chain.insert(chain.begin(), base);
  }
  return chain;
}

// "subject.ligaments.pcl_am.origin_mm" -> {"subject.ligaments", "pcl_am", "origin_mm"}.
struct MemberKey {
  std::string_view set, member, key;
};
std::optional<MemberKey> AsMemberKey(std::string_view path) {
  for (std::string_view set : kMemberSets) {
    if (path.size() <= set.size() + 1 || path.substr(0, set.size()) != set ||
        path[set.size()] != '.') {
      continue;
    }
    const std::string_view rest = path.substr(set.size() + 1);
    const size_t dot = rest.find('.');
    if (dot == std::string_view::npos || rest.find('.', dot + 1) != std::string_view::npos) {
      return std::nullopt;
    }
    return MemberKey{set, rest.substr(0, dot), rest.substr(dot + 1)};
  }
  return std::nullopt;
}

}  // namespace

// The defaults with every template merged in: the source of member templates and of the
// stand-in values used while collecting problems.
const Config& Config::Catalogue() {
  static const Config catalogue = [] {
    Config c = Defaults();
    for (const Template& t : Templates()) {
      c.MergeToml(t.text, std::string(t.name), /*allow_new_keys=*/true);
    }
    return c;
  }();
  return catalogue;
}

// The catalogue entry standing for `path`: the key itself, or for a member of an open set
// the same key of the set's first embedded member.
const ConfigEntry* Config::CatalogueEntry(std::string_view path) {
  const Config& c = Catalogue();
  if (auto it = c.entries_.find(path); it != c.entries_.end()) return &it->second;
  const std::optional<MemberKey> mk = AsMemberKey(path);
  if (!mk) return nullptr;
  const std::vector<std::string> members = c.Children(mk->set);
  if (members.empty()) return nullptr;
  const std::string p = std::string(mk->set) + "." + members.front() + "." + std::string(mk->key);
  auto it = c.entries_.find(p);
  return it == c.entries_.end() ? nullptr : &it->second;
}

// The embedded files that make the defaults besides the default templates; data/ holds more
// (other templates, example sweeps) that are embedded but not merged.
constexpr std::string_view kDefaultFiles[] = {"data/subjects/reference.toml", "data/solver.toml"};

std::vector<std::string> Config::SchemaFiles() {
  std::vector<std::string> out(std::begin(kDefaultFiles), std::end(kDefaultFiles));
  for (const TemplatedSection& s : kTemplatedSections) {
    if (!s.shared.empty()) out.emplace_back(s.shared);
  }
  for (const Template& t : Templates()) out.emplace_back(t.name);
  return out;
}

std::string Config::TemplateFileOf(std::string_view path) const {
  for (const TemplatedSection& s : kTemplatedSections) {
    const std::string prefix = std::string(s.section) + ".";
    if (path.substr(0, prefix.size()) != prefix) continue;
    const auto type = entries_.find(prefix + "type");
    const std::string* name =
        type == entries_.end() ? nullptr : std::get_if<std::string>(&type->second.value);
    return name ? TemplateFileOf(path, *name) : "";
  }
  return "";
}

std::vector<std::string> Config::TemplateTypes(std::string_view section) {
  std::vector<std::string> out;
  for (const Template& t : Templates()) {
    if (t.section == section) out.push_back(t.type);
  }
  return out;
}

bool Config::CheckFixed(std::string_view path, const std::string& file,
                        const std::string& context) const {
  const KeyDeclaration* k = DeclarationOf(path, file);
  if (!k || !k->fixed || k->file != file || Text(path) == k->default_text) return true;
  Problem(path, "fixed at " + k->default_text + " by " + k->file + context +
                    (k->meaning.empty() ? "" : " (" + k->meaning + ")"));
  return false;
}

std::string Config::TemplateFileOf(std::string_view path, std::string_view type) {
  for (const TemplatedSection& s : kTemplatedSections) {
    const std::string prefix = std::string(s.section) + ".";
    if (path.substr(0, prefix.size()) != prefix) continue;
    const Template* t = FindTemplate(s.section, type);
    if (!t) return "";
    // The most derived template that declares the key (a family's file that only changes a
    // value leaves the declaration to the template it extends).
    const std::vector<const Template*> chain = TemplateChain(*t);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      if (DeclaresKey(path, (*it)->name)) return std::string((*it)->name);
    }
    return std::string(t->name);
  }
  return "";
}

std::string Config::MemberWildcard(std::string_view path) {
  const std::optional<MemberKey> mk = AsMemberKey(path);
  if (!mk) return "";
  return std::string(mk->set) + ".*." + std::string(mk->key);
}

Config Config::Defaults() {
  Config config;
  for (std::string_view name : kDefaultFiles) {
    config.MergeToml(EmbeddedFileText(name), std::string(name), /*allow_new_keys=*/true);
  }
  for (const TemplatedSection& s : kTemplatedSections) {
    const Template* t = FindTemplate(s.section, s.default_type);
    if (!t)
      throw std::logic_error("no embedded template for the default " + std::string(s.section));
    config.MergeShared(s.section);
    config.MergeToml(t->text, std::string(t->name), /*allow_new_keys=*/true);
  }
  return config;
}

void Config::Report(const std::string& message) const {
  if (!collecting_) throw ConfigError(message);
  problems_.push_back(message);
}

void Config::ThrowIfProblems() const {
  if (problems_.empty()) return;
  std::string all;
  for (const std::string& p : problems_) all += (all.empty() ? "" : "\n") + p;
  problems_.clear();  // they travel in the exception now
  throw ConfigError(all);
}

void Config::SwitchTemplate(const std::string& section, const std::string& type,
                            const std::string& source) {
  const Template* t = FindTemplate(section, type);
  if (!t) {
    std::string valid;
    for (const Template& c : Templates()) {
      if (c.section == section) valid += (valid.empty() ? "" : ", ") + std::string(c.type);
    }
    Report(source + ": " + section + ".type = \"" + type + "\": unknown type (valid: " + valid +
           ")");
    return;
  }
  const std::string prefix = section + ".";
  for (auto it = entries_.lower_bound(prefix);
       it != entries_.end() && it->first.compare(0, prefix.size(), prefix) == 0;) {
    it = entries_.erase(it);
  }
  MergeShared(section);
  for (const Template* link : TemplateChain(*t)) {
    MergeToml(link->text, std::string(link->name), /*allow_new_keys=*/true);
  }
}

void Config::AddMissingSharedKeys() {
  for (const TemplatedSection& s : kTemplatedSections) {
    if (s.shared.empty()) continue;
    Config shared;
    shared.MergeToml(EmbeddedFileText(s.shared), std::string(s.shared), /*allow_new_keys=*/true);
    for (const auto& [path, entry] : shared.entries_) {
      if (entries_.find(path) == entries_.end()) entries_.emplace(path, entry);
    }
  }
}

void Config::MergeShared(std::string_view section) {
  for (const TemplatedSection& s : kTemplatedSections) {
    if (s.section != section || s.shared.empty()) continue;
    MergeToml(EmbeddedFileText(s.shared), std::string(s.shared), /*allow_new_keys=*/true);
  }
}

std::optional<ParsedToml> ParseToml(std::string_view text, const std::string& source,
                                    const std::function<void(const std::string&)>& problem) {
  try {
    return ParsedToml{toml::parse(text, source)};
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << source << ":" << e.source().begin.line << ":" << e.source().begin.column
        << ": malformed TOML: " << e.description();
    problem(msg.str());
    return std::nullopt;
  }
}

void Config::MergeToml(std::string_view text, const std::string& source, bool allow_new_keys) {
  const std::optional<ParsedToml> parsed =
      ParseToml(text, source, [this](const std::string& m) { Report(m); });
  if (parsed) MergeParsed(*parsed, source, allow_new_keys);
}

void Config::MergeParsed(const ParsedToml& parsed, const std::string& source, bool allow_new_keys) {
  std::vector<std::pair<std::string, ConfigValue>> leaves;
  Flatten(parsed.table, "", source, leaves, [this](const std::string& m) { Report(m); });
  if (!allow_new_keys) {
    for (auto& [path, value] : leaves) {
      const std::string renamed = RenamedKey(path);
      if (renamed.empty()) continue;
      notices_.push_back(source + ": " + path + " is now " + renamed +
                         " (unit suffixes follow SI case); read as " + renamed);
      path = renamed;
    }
  }
  const auto leaf = [&leaves](std::string_view path) -> const ConfigValue* {
    for (const auto& [p, v] : leaves) {
      if (p == path) return &v;
    }
    return nullptr;
  };
  if (!allow_new_keys) {
    // A type key selects its section's template before the layer's other keys apply.
    for (const TemplatedSection& s : kTemplatedSections) {
      const std::string key = std::string(s.section) + ".type";
      const ConfigValue* v = leaf(key);
      const std::string* type = v ? std::get_if<std::string>(v) : nullptr;
      if (type && Has(key) && String(key) != *type)
        SwitchTemplate(std::string(s.section), *type, source);
    }
    // A file that names a subject brings its own member sets.
    if (!setting_ && leaf("subject.name")) {
      for (std::string_view set : kMemberSets) {
        const std::string prefix = std::string(set) + ".";
        for (auto it = entries_.lower_bound(prefix);
             it != entries_.end() && it->first.compare(0, prefix.size(), prefix) == 0;) {
          it = entries_.erase(it);
        }
      }
    }
  }
  std::map<std::string, std::string> new_members;  // "set.member" -> its set
  for (auto& [path, value] : leaves) {
    auto it = entries_.find(path);
    if (it == entries_.end()) {
      if (allow_new_keys) {
        entries_.emplace(path, ConfigEntry{std::move(value), source});
        continue;
      }
      // A new member of an open set: its keys are those of the embedded members.
      const std::optional<MemberKey> mk = AsMemberKey(path);
      const ConfigEntry* like = mk ? CatalogueEntry(path) : nullptr;
      if (like) {
        if (like->value.index() != value.index()) {
          Report(source + ": " + path + " = " + ValueText(value) + ": expected " +
                 WithArticle(like->value) + ", got " + WithArticle(value));
          continue;
        }
        const std::string member = std::string(mk->set) + "." + std::string(mk->member);
        if (!Has(member + "." + std::string(mk->key))) new_members.emplace(member, mk->set);
        entries_.emplace(path, ConfigEntry{std::move(value), source});
        continue;
      }
      // List the keys of the nearest table that exists.
      std::string parent = path;
      std::vector<std::string> children;
      while (children.empty() && !parent.empty()) {
        const size_t dot = parent.rfind('.');
        parent = dot == std::string::npos ? "" : parent.substr(0, dot);
        children = Children(parent);
      }
      if (children.empty() && mk) {
        // A new member with a misspelt key: list the keys every member has.
        const Config& c = Catalogue();
        const std::vector<std::string> members = c.Children(mk->set);
        if (!members.empty()) children = c.Children(std::string(mk->set) + "." + members.front());
      }
      std::string valid;
      for (const std::string& c : children) valid += (valid.empty() ? "" : ", ") + c;
      std::string scope = parent.empty() ? "the top level" : parent;
      for (const TemplatedSection& s : kTemplatedSections) {
        const std::string type_key = std::string(s.section) + ".type";
        if (parent.compare(0, s.section.size(), s.section) == 0 && Has(type_key)) {
          scope += " for " + type_key + " = " + ValueText(entries_.at(type_key).value);
        }
      }
      Report(source + ": unknown key " + path + " (valid keys in " + scope + ": " + valid + ")");
      continue;
    }
    if (it->second.value.index() != value.index()) {
      Report(source + ": " + path + " = " + ValueText(value) + ": expected " +
             WithArticle(it->second.value) + ", got " + WithArticle(value));
      continue;
    }
    it->second = ConfigEntry{std::move(value), source};
  }
  // Every new member must be complete.
  for (const auto& [member, set] : new_members) {
    const Config& c = Catalogue();
    const std::vector<std::string> members = c.Children(set);
    std::string missing;
    for (const std::string& key : c.Children(set + "." + members.front())) {
      if (!Has(member + "." + key)) missing += (missing.empty() ? "" : ", ") + key;
    }
    if (!missing.empty()) {
      Report(source + ": " + member + ": a new member of " + set +
             " needs every key (missing: " + missing + ")");
    }
  }
}

void Config::Set(std::string_view assignment, const std::string& source) {
  const size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    Report(source + " " + std::string(assignment) + ": expected PATH=VALUE");
    return;
  }
  std::string path(assignment.substr(0, eq));
  std::string value(assignment.substr(eq + 1));
  while (!path.empty() && path.back() == ' ') path.pop_back();
  // A bare word that is not a TOML value is taken as a string.
  const auto it = entries_.find(path);
  if (it != entries_.end() && std::holds_alternative<std::string>(it->second.value) &&
      (value.empty() || value.front() != '"')) {
    std::ostringstream quoted;
    quoted << toml::value<std::string>(value);
    value = quoted.str();
  }
  const std::string given(assignment.substr(eq + 1));
  const std::optional<ParsedToml> parsed =
      ParseToml(path + " = " + value, source, [&](const std::string& toml_problem) {
        const size_t at = toml_problem.find("malformed TOML: ");
        const std::string said =
            at == std::string::npos ? toml_problem : toml_problem.substr(at + 16);
        Report(source + " " + std::string(assignment) + ": " +
               (given.empty() ? "no value after '=' for " + path
                              : "\"" + given + "\" is not a value for " + path) +
               " (expected a number, true/false, a \"quoted string\" or an [array]; TOML: " + said +
               ")");
      });
  if (!parsed) return;
  setting_ = true;
  MergeParsed(*parsed, source, /*allow_new_keys=*/false);
  setting_ = false;
}

std::string Config::Text(std::string_view path) const { return ValueText(Get(path).value); }

bool Config::Has(std::string_view path) const { return entries_.find(path) != entries_.end(); }

const ConfigEntry& Config::Get(std::string_view path) const {
  auto it = entries_.find(path);
  if (it != entries_.end()) return it->second;
  Report("missing configuration key " + std::string(path));
  static const ConfigEntry none{0.0, ""};
  const ConfigEntry* like = CatalogueEntry(path);
  return like ? *like : none;
}

void Config::Problem(std::string_view path, const std::string& rule) const {
  auto it = entries_.find(path);
  if (it == entries_.end()) {
    Report(std::string(path) + ": " + rule);
  } else {
    Report(it->second.source + ": " + std::string(path) + " = " + ValueText(it->second.value) +
           ": " + rule);
  }
}

template <typename T>
T Config::Fail(std::string_view path, const std::string& rule) const {
  Problem(path, rule);
  // Collecting: continue with the embedded value of this key (or of its kind's zero).
  const ConfigEntry* like = CatalogueEntry(path);
  if (like) {
    if (const T* v = std::get_if<T>(&like->value)) return *v;
  }
  return T{};
}

namespace {

std::string RangeRule(double min, double max) {
  std::ostringstream rule;
  rule << "must lie in [" << min << ", " << max << "]";
  return rule.str();
}

}  // namespace

double Config::Number(std::string_view path) const {
  const ConfigEntry& e = Get(path);
  const double* d = std::get_if<double>(&e.value);
  if (!d) return Fail<double>(path, "expected a number, got " + WithArticle(e.value));
  if (!std::isfinite(*d)) return Fail<double>(path, "must be finite");
  const KeyDeclaration* k = DeclarationOf(path, TemplateFileOf(path));
  if (k && k->ranged && (*d < k->min || *d > k->max)) {
    Problem(path, RangeRule(k->min, k->max));
    return std::clamp(*d, k->min, k->max);
  }
  return *d;
}

double Config::Number(std::string_view path, double min, double max) const {
  const double v = Number(path);
  if (v < min || v > max) {
    Problem(path, RangeRule(min, max));
    return std::clamp(v, min, max);
  }
  return v;
}

bool Config::Bool(std::string_view path) const {
  const ConfigEntry& e = Get(path);
  const bool* b = std::get_if<bool>(&e.value);
  if (!b) return Fail<bool>(path, "expected a boolean, got " + WithArticle(e.value));
  // A value the template fixes (a family's resected ligament): another one is refused.
  if (!CheckFixed(path, TemplateFileOf(path))) return !*b;
  return *b;
}

std::string Config::String(std::string_view path) const {
  const ConfigEntry& e = Get(path);
  const std::string* s = std::get_if<std::string>(&e.value);
  if (!s) {
    return Fail<std::string>(path, "expected a string, got " + WithArticle(e.value));
  }
  return *s;
}

std::vector<double> Config::Numbers(std::string_view path) const {
  const ConfigEntry& e = Get(path);
  const auto* a = std::get_if<std::vector<double>>(&e.value);
  if (!a) {
    return Fail<std::vector<double>>(path,
                                     "expected an array of numbers, got " + WithArticle(e.value));
  }
  for (double v : *a) {
    if (!std::isfinite(v)) return Fail<std::vector<double>>(path, "every element must be finite");
  }
  return *a;
}

Eigen::Vector3d Config::Vector3(std::string_view path) const {
  std::vector<double> a = Numbers(path);
  if (a.size() != 3) {
    a = Fail<std::vector<double>>(path, "expected 3 numbers [x, y, z]");
    if (a.size() != 3) a.assign(3, 0.0);
  }
  return {a[0], a[1], a[2]};
}

std::vector<std::string> Config::Children(std::string_view prefix) const {
  std::vector<std::string> out;
  const std::string p = prefix.empty() ? "" : std::string(prefix) + ".";
  for (auto it = entries_.lower_bound(p); it != entries_.end(); ++it) {
    if (it->first.compare(0, p.size(), p) != 0) break;
    const std::string rest = it->first.substr(p.size());
    const std::string child = rest.substr(0, rest.find('.'));
    if (out.empty() || out.back() != child) out.push_back(child);
  }
  return out;
}

std::string Config::ToToml() const {
  // Each table once (TOML forbids reopening one), its own keys in key order.
  std::map<std::string, std::vector<std::pair<std::string, const ConfigEntry*>>> tables;
  for (const auto& [path, entry] : entries_) {
    const size_t dot = path.rfind('.');
    const std::string parent = dot == std::string::npos ? "" : path.substr(0, dot);
    tables[parent].emplace_back(path.substr(dot == std::string::npos ? 0 : dot + 1), &entry);
  }
  std::ostringstream out;
  bool first = true;
  for (const auto& [table, keys] : tables) {
    if (!table.empty()) out << (first ? "" : "\n") << "[" << table << "]\n";
    first = false;
    for (const auto& [key, entry] : keys) out << key << " = " << ValueText(entry->value) << "\n";
  }
  return out.str();
}

}  // namespace genu
