// The sweep journal's codec: any bytes, decoded as one record and replayed as a journal file,
// plain and named. A torn or foreign journal ends its intact prefix or is refused; what is
// allocated is bounded by the input's size.
#include "fuzz/fuzz_input.h"
#include "infra/journal.h"
#include "sweep/record.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  genu::DeserializeRecord(std::string_view(reinterpret_cast<const char*>(data), size));
  const std::string path = genu::fuzz::InputFile(data, size, ".journal");
  std::size_t held = 0;
  const std::uint64_t good = genu::Journal::Replay(
      path, genu::VariantRecords([&](genu::VariantRecord&& r) {
        held += r.status.size() + r.reason.size() + 8 * (r.outcomes.size() + r.channels.size());
      }));
  if (good > size || held > size) __builtin_trap();
  try {
    genu::Journal::ReplayNamed(path, {genu::kSweepJournalKind, "0123456789abcdef shard 0/1"},
                               genu::VariantRecords([](genu::VariantRecord&&) {}),
                               genu::kSweepJournalRefusal);
  } catch (const std::exception&) {
  }
  return 0;
}
