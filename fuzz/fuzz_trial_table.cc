// Trial CSV and OpenSim storage (.sto): any bytes, read as either (the first byte chooses), with
// blank cells an error and as missing samples. A bad file is a ConfigError, never a crash.
#include "fuzz/fuzz_input.h"
#include "model/config.h"
#include "model/trial_table.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool storage = data[0] & 1, missing = data[0] & 2;
  const std::string path = genu::fuzz::InputFile(data + 1, size - 1, storage ? ".sto" : ".csv");
  try {
    const genu::TrialTable t =
        genu::ReadTrialTable(path, missing ? genu::BlankCells::kMissing : genu::BlankCells::kError);
    if (!t.names.empty()) t.TimeColumn(t.names[0], "fuzz");
  } catch (const genu::ConfigError&) {
  }
  return 0;
}
