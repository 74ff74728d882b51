// Bad input: the one error type for a problem in what the user gave (a configuration key, a
// file, a specification). Its message names the source (file), the key or field, the value and
// the rule broken; the command line turns it into exit code 2.
#pragma once

#include <stdexcept>

namespace genu {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace genu
