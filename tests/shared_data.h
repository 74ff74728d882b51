// The shared measurement data that the validation tests read (../shared/data next to the
// repository; its README): $GENU_SHARED_DATA when set, else the folder next to the checkout.
// The committed run files of data/validation/ name the data by relative paths from the
// checkout, so the tests that load them need the data in that place.
#pragma once

#include <cstdlib>
#include <string>

namespace genu::test {

inline std::string SharedData() {
  if (const char* env = std::getenv("GENU_SHARED_DATA")) return env;
  return std::string(GENU_SOURCE_DIR) + "/../shared/data";
}

}  // namespace genu::test
