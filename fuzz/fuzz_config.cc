// The TOML configuration and --set: any text, layered over the defaults as a file would be, and
// each of its lines as a --set assignment. A bad input is a ConfigError, never a crash.
#include <sstream>

#include "fuzz/fuzz_input.h"
#include "model/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = genu::fuzz::Text(data, size);
  try {
    genu::Config c = genu::Config::Defaults();
    c.CollectProblems();
    c.MergeToml(text, "fuzz.toml", false);
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line)) c.Set(line);
    c.ThrowIfProblems();
    c.ToToml();
  } catch (const std::exception&) {
  }
  return 0;
}
