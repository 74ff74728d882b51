// The configuration's key schema: every key is declared once, on its line in the embedded data
// file that holds its default (data/subjects/reference.toml, data/solver.toml, the implant and
// activity templates):
//
//   name_unit = default        # [min, max] meaning, sign convention
//
// - the unit is the name's suffix (docs/design_rationale.md, "Unit suffixes");
// - the range, when the comment starts with one, is what Config::Number checks wherever the
//   key is read (inclusive; "inf" allowed);
// - `[fixed]` in the range's place: the template fixes the value, and a configuration that
//   sets another one is refused (an implant family's resected ligaments);
// - the rest of the comment is the key's meaning and sign convention (`genu config --explain`).
// A key of an open member set (subject.ligaments.*, .muscles.*, .wrapping.*) is declared once,
// on the first member that comments it, and every member, a subject file's own included,
// follows it.
// Rules that
// relate two keys (a blend no longer than half the activity) stay with the builder that reads
// them.
#pragma once

#include <string>
#include <string_view>

namespace genu {

struct KeyDeclaration {
  bool ranged = false;
  double min = 0.0, max = 0.0;  // inclusive, when ranged
  bool fixed = false;           // the declared default is the only valid value
  std::string default_text;     // the value as the line writes it
  std::string meaning;          // the comment after the range ("" when there is none)
  std::string file;             // the embedded data file that declares it
};

// The declaration of the key at `path` (a member key through its set's declaration),
// or nullptr for a key no data file declares. A key that several templates of a section
// declare (implant.femur.arc_end_deg in the PCR and the mesh implant) is taken from `file`, the
// template in use (Config::TemplateFileOf), when it declares it.
const KeyDeclaration* DeclarationOf(std::string_view path, std::string_view file = {});
// Whether `file` itself declares `path` with a range or [fixed] (a family's file that only
// changes a value, or explains its choice, leaves the rule to the template it extends).
bool DeclaresKey(std::string_view path, std::string_view file);

}  // namespace genu
