// MeshLab picked points (.pp): any bytes, read as a file. A bad file is a std::runtime_error,
// never a crash; every point read is finite and within kMaxPickedCoordinate.
#include <cmath>

#include "fuzz/fuzz_input.h"
#include "import/picked_points.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = genu::fuzz::InputFile(data, size, ".pp");
  try {
    for (const genu::PickedPoint& p : genu::ReadPickedPoints(path)) {
      if (!(p.p.cwiseAbs().maxCoeff() <= genu::kMaxPickedCoordinate)) __builtin_trap();
    }
  } catch (const std::runtime_error&) {
  }
  return 0;
}
