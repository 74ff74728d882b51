// Version, commit and build flags of this genu binary, and the versions of the libraries it
// was built against, for `genu --version`, `genu info` and the provenance of result files.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace genu {

const char* Version();     // e.g. "0.1.0"
const char* GitCommit();   // short hash, "-modified" when built from a changed tree
const char* BuildFlags();  // build type and compiler flags

// (library, version) pairs; each component library appends its own dependencies.
using DependencyVersions = std::vector<std::pair<std::string, std::string>>;
DependencyVersions EngineDependencyVersions();

}  // namespace genu
