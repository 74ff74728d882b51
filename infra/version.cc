#include "infra/version.h"

#include <toml++/toml.h>
#include <Eigen/Core>

#include <string>

namespace genu {

const char* Version() { return GENU_VERSION; }
const char* BuildFlags() { return GENU_BUILD_FLAGS; }

DependencyVersions EngineDependencyVersions() {
  auto v = [](int a, int b, int c) {
    return std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c);
  };
  return {
      {"Eigen", v(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
      {"toml++", v(TOML_LIB_MAJOR, TOML_LIB_MINOR, TOML_LIB_PATCH)},
      {"compiler", std::string("g++ ") + __VERSION__},
  };
}

}  // namespace genu
