// A write-ahead journal of sealed records (infra/record_codec.h): each is appended and synced to
// disk before Append returns. A kill at any moment loses at most a record that was being
// written, which is detected by its length and checksum and dropped. A journal's first record
// can name what it belongs to (a kind and an identity); replaying a named journal checks the
// name, so that a journal of something else is never folded in. The sweep journals its
// finished variants (sweep/runner.cc) and the calibration its evaluations
// (calibrate/evaluation_journal.h), each in a record type of its own.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <string_view>

#include "infra/record_codec.h"

namespace genu {

// What Replay hands over: a sealed record (its checksum holds). Returns false when the record
// is not one the caller knows, which ends the intact prefix there.
using JournalRecordFn = std::function<bool(std::string_view)>;

// How a named journal that belongs to something else is refused: what owns journals of this
// kind ("sweep") and what the user can do about it.
struct JournalRefusal {
  std::string owner;
  std::string advice = "remove it or choose another output";
};

class Journal {
 public:
  // Opens `path` for appending (creating it), cutting off a torn last record.
  explicit Journal(std::string path);
  // The same for a named journal: a new (or empty) one starts with its name record; an existing
  // one must carry this name (ReplayNamed's check).
  Journal(std::string path, const JournalName& name, const JournalRefusal& refusal);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  void Append(const std::string& sealed_record);  // written and fdatasync'ed before returning
  void Clear();  // after a checkpoint holds every record (a named journal keeps its name)
  std::uint64_t bytes() const { return bytes_; }
  const std::string& path() const { return path_; }

  // Calls fn for every intact record of the journal at `path` (none when it does not exist);
  // returns the length in bytes of the intact prefix. A length field larger than the rest of
  // the file ends the intact prefix (a torn or corrupt frame) before anything is allocated.
  static std::uint64_t Replay(const std::string& path, const JournalRecordFn& fn);
  // Replay for a named journal: fn gets every record after the name record. Throws ConfigError
  // naming the journal when its first record is not a name or names another kind, or another
  // identity: "the journal of another <refusal.owner> (...); <refusal.advice>".
  static std::uint64_t ReplayNamed(const std::string& path, const JournalName& name,
                                   const JournalRecordFn& fn, const JournalRefusal& refusal);

 private:
  void Open(std::uint64_t good);  // for appending after the intact prefix of `good` bytes
  std::string path_;
  int fd_ = -1;
  std::uint64_t bytes_ = 0;
  std::uint64_t name_bytes_ = 0;  // the name record's frame, kept by Clear
};

}  // namespace genu
