// The resolved configuration of a run: a flat, ordered map from dotted paths
// ("implant.femur.distal_radius_mm") to values, built by merging TOML texts in order (the
// embedded defaults in data/, then user files, then --set overrides). The defaults define the
// schema: a later layer may only set keys that exist, with the same type, so a misspelt key is
// an error that lists the valid ones. Units live in the key names. The composition rules are in
// docs/design_rationale.md ("Configuration format"): section templates selected by
// `implant.type` and `activity.type`, and the open member sets (ligaments, muscles, wrapping)
// that a subject file replaces.
#pragma once

#include <Eigen/Core>

#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "infra/config_error.h"

namespace genu {

struct ParsedToml;  // a parsed TOML document (model/config.cc)

using ConfigValue = std::variant<double, bool, std::string, std::vector<double>>;

struct ConfigEntry {
  ConfigValue value;
  std::string source;  // the file (or "--set") that set it last
};

class Config {
 public:
  // The embedded defaults: reference subject, PCR implant, deep knee bend, solver settings.
  static Config Defaults();

  // Merges a TOML document. With allow_new_keys false, every key must already exist with a
  // value of the same kind (integers are numbers).
  void MergeToml(std::string_view text, const std::string& source, bool allow_new_keys);
  // A user file, new keys not allowed. Its top-level `include = ["a.toml", ...]` names files
  // merged first, in order, each with its own includes (paths relative to the including file's
  // folder); the file's own keys follow. A missing file or a cycle is a problem naming the file,
  // the key, the value and the rule (docs/design_rationale.md).
  void MergeFile(const std::string& path);
  // Whether `source` names an embedded data file (data/..., model/embedded.h) rather than a
  // file on disk: relative file paths set by an embedded file resolve against the working
  // directory, those set by a file on disk against that file's folder.
  static bool IsEmbeddedSource(std::string_view source);
  // "--set path=value": value is parsed as a TOML value (number, bool, "string", [array]).
  // `source` names the layer in messages (a sweep factor, say).
  void Set(std::string_view assignment, const std::string& source = "--set");

  bool Has(std::string_view path) const;
  // A number, checked for finiteness and against the range its declaration states
  // (model/key_schema.h); the error names the rule.
  double Number(std::string_view path) const;
  // Also checked against [min, max]: a rule that relates the key to another one (a blend no
  // longer than half the activity), which no declaration can state.
  double Number(std::string_view path, double min, double max) const;
  bool Bool(std::string_view path) const;
  std::string String(std::string_view path) const;
  std::vector<double> Numbers(std::string_view path) const;
  Eigen::Vector3d Vector3(std::string_view path) const;

  // The value of a key written as TOML.
  std::string Text(std::string_view path) const;

  // Problem collection (validation reports every problem at once). While collecting, a
  // problem found while merging (unknown key, wrong kind) or reading (range, finiteness,
  // kind) is recorded as one message and a valid stand-in (the embedded default of that key)
  // is used, so the rest of the configuration is still checked; ThrowIfProblems() throws one
  // ConfigError listing them all, one per line. Without collecting, the first problem throws.
  void CollectProblems(bool on = true) { collecting_ = on; }
  bool collecting() const { return collecting_; }
  // Records (or throws) "<source>: <path> = <value>: <rule>" for a key that exists, or
  // "<path>: <rule>" for one that does not.
  void Problem(std::string_view path, const std::string& rule) const;
  void Report(const std::string& message) const;  // a problem given as a whole message
  void ThrowIfProblems() const;                   // and clears them: they travel in the exception
  const std::vector<std::string>& problems() const { return problems_; }

  // Names of the direct children of a table, e.g. Children("subject.ligaments").
  std::vector<std::string> Children(std::string_view prefix) const;
  const std::map<std::string, ConfigEntry, std::less<>>& entries() const { return entries_; }

  // The whole configuration as TOML (one dotted key per line, grouped by table).
  std::string ToToml() const;

  // For a configuration stored in a result file written before the shared keys of a templated
  // section existed (data/implant_bearing.toml): those keys at their defaults, which is what
  // such a run had. Keys the configuration has are left as they are.
  void AddMissingSharedKeys();

  // Unit suffixes follow SI case (N, N_m, Hz, MPa, V; docs/design_rationale.md). A key written
  // with its old lower-case suffix (stiffness_n_per_mm) is read as its new name for now, and a
  // notice says so; RenamedKey gives the new path of such a key ("" for any other path).
  static std::string RenamedKey(std::string_view path);
  // "; it is now NEW" for such a key ("" otherwise), for a message about a key not found.
  static std::string RenamedKeyHint(std::string_view path);

  // The embedded data files whose lines declare the keys (model/key_schema.h): the defaults and
  // every template.
  static std::vector<std::string> SchemaFiles();
  // For a key of an open member set, the key for every member: "subject.ligaments.*.e1_strain"
  // ("" for any other path).
  static std::string MemberWildcard(std::string_view path);
  // The embedded template that declares `path` in this configuration: that of its section's
  // type (implant.type, activity.type) for a templated section, "" otherwise.
  std::string TemplateFileOf(std::string_view path) const;
  // The same for a given type of the path's section (the chain of templates it extends).
  static std::string TemplateFileOf(std::string_view path, std::string_view type);
  // The types of a templated section's embedded templates ("pcr", "ps", ..., "mesh").
  static std::vector<std::string> TemplateTypes(std::string_view section);
  // Whether `path` holds the value `file` fixes ([fixed], model/key_schema.h), or `file` fixes
  // none; a Problem naming the file (and `context`) otherwise.
  bool CheckFixed(std::string_view path, const std::string& file,
                  const std::string& context = "") const;
  const std::vector<std::string>& notices() const { return notices_; }

 private:
  // The defaults with every template merged in, and the entry standing for a path there.
  static const Config& Catalogue();
  static const ConfigEntry* CatalogueEntry(std::string_view path);
  const ConfigEntry& Get(std::string_view path) const;
  // Problem(path, rule) and the stand-in value of the key's kind to continue with.
  template <typename T>
  T Fail(std::string_view path, const std::string& rule) const;
  void SwitchTemplate(const std::string& section, const std::string& type,
                      const std::string& source);
  // The keys every template of a templated section shares (model/config.cc), at their defaults.
  void MergeShared(std::string_view section);

  void MergeParsed(const ParsedToml& parsed, const std::string& source, bool allow_new_keys);
  // MergeFile with the chain of files including this one (their canonical paths), outermost
  // first, for the cycle check.
  void MergeFileIncluded(const std::string& path, std::vector<std::string>& chain);
  std::map<std::string, ConfigEntry, std::less<>> entries_;
  bool collecting_ = false;
  bool setting_ = false;  // merging a Set() assignment, not a file
  mutable std::vector<std::string> problems_;
  std::vector<std::string> notices_;  // old key names read as their new ones
};

}  // namespace genu
