// Binary and ASCII STL: any bytes, read as a file. A bad file is an StlError, never a crash,
// and a mesh's size is bounded by the file's.
#include "fuzz/fuzz_input.h"
#include "model/stl.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = genu::fuzz::InputFile(data, size, ".stl");
  try {
    const genu::TriangleMesh mesh = genu::ReadStl(path, 1e-3);
    if (mesh.corners.size() > 3 * size) __builtin_trap();  // more triangles than bytes
  } catch (const genu::StlError&) {
  }
  return 0;
}
