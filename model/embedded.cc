#include "model/embedded.h"

#include <stdexcept>
#include <string>

namespace genu {

std::string_view EmbeddedFileText(std::string_view name) {
  std::string valid;
  for (const EmbeddedFile& f : EmbeddedFiles()) {
    if (f.name == name) return f.text;
    valid += valid.empty() ? "" : ", ";
    valid += f.name;
  }
  throw std::out_of_range("no embedded file \"" + std::string(name) + "\"; valid names: " + valid);
}

}  // namespace genu
