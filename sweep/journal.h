// The sweep's write-ahead journal: finished variants are appended here (and synced to disk)
// the moment they arrive, then folded into the HDF5 file at the next checkpoint. A kill at
// any moment loses at most a record that was being written, which is detected by its length
// and checksum and dropped (that variant simply runs again). A journal's first record can name
// what it belongs to (a kind and an identity); replaying a named journal checks the name, so
// that a journal of another sweep is never folded in.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "sweep/record.h"

namespace genu {

// The record that names a journal: its status is the kind (e.g. "genu-sweep-journal-1"), its
// config_hash the identity of what the journal belongs to.
VariantRecord JournalNameRecord(const std::string& kind, const std::string& identity);

class Journal {
 public:
  // Opens `path` for appending (creating it), cutting off a torn last record.
  explicit Journal(std::string path);
  // The same for a named journal: a new (or empty) one starts with its name record; an existing
  // one must carry this name (ReplayNamed's check).
  Journal(std::string path, const std::string& kind, const std::string& identity);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  void Append(const std::string& record_bytes);  // written and fdatasync'ed before returning
  void Clear();  // after a checkpoint holds every record (a named journal keeps its name)
  std::uint64_t bytes() const { return bytes_; }
  const std::string& path() const { return path_; }

  // Calls fn for every intact record of the journal at `path` (none when it does not exist);
  // returns the length in bytes of the intact prefix. A length field larger than the rest of
  // the file ends the intact prefix (a torn or corrupt frame) before anything is allocated.
  static std::uint64_t Replay(const std::string& path,
                              const std::function<void(VariantRecord&&)>& fn);
  // Replay for a named journal: fn gets every record after the name record. Throws ConfigError
  // naming the journal when its first record names another kind or identity (a journal of
  // another sweep, or not a journal).
  static std::uint64_t ReplayNamed(const std::string& path, const std::string& kind,
                                   const std::string& identity,
                                   const std::function<void(VariantRecord&&)>& fn);

 private:
  void Open(std::uint64_t good);  // for appending after the intact prefix of `good` bytes
  std::string path_;
  int fd_ = -1;
  std::uint64_t bytes_ = 0;
  std::uint64_t name_bytes_ = 0;  // the name record's frame, kept by Clear
};

}  // namespace genu
