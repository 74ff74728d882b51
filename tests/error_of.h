// The message of the exception a call throws ("" when it throws none), for tests that check
// what an error names.
#pragma once

#include <exception>
#include <functional>
#include <string>

namespace genu::test {

inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace genu::test
