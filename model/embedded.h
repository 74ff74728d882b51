// The project's data files (data/**/*.toml) compiled into the binary, so that `genu simulate`
// runs the reference subject, implant and activity with no files on disk.
#pragma once

#include <string_view>
#include <vector>

namespace genu {

struct EmbeddedFile {
  std::string_view
      name;  // path relative to the repository root, e.g. "data/subjects/reference.toml"
  std::string_view text;
};

const std::vector<EmbeddedFile>& EmbeddedFiles();

// The text of the embedded file `name`; throws std::out_of_range listing the valid names.
std::string_view EmbeddedFileText(std::string_view name);

}  // namespace genu
