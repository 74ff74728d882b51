// OpenSim models (.osim XML): any bytes, imported as a model (on the default implant when it has
// no contact meshes, so that the import goes on past them). A bad model is an exception, never
// a crash.
#include "fuzz/fuzz_input.h"
#include "import/osim.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = genu::fuzz::InputFile(data, size, ".osim");
  genu::OsimImportOptions options;
  options.parametric_implant = true;
  try {
    genu::ImportOsim(path, options);
  } catch (const std::exception&) {
  }
  return 0;
}
