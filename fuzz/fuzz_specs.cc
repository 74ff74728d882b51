// Sweep and calibration specifications: any text, parsed as both, with the variants of a sweep
// that parses laid out. A bad input is a ConfigError, never a crash.
#include "calibrate/spec.h"
#include "fuzz/fuzz_input.h"
#include "sweep/spec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = genu::fuzz::Text(data, size);
  try {
    const genu::SweepSpec spec = genu::ParseSweepSpec(text, "fuzz.toml", "/nonexistent");
    spec.BaseConfig();
    spec.Variants();
  } catch (const std::exception&) {
  }
  try {
    genu::ParseCalibSpec(text, "fuzz.toml", "/nonexistent");
  } catch (const std::exception&) {
  }
  return 0;
}
