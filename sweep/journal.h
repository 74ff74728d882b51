// The sweep's write-ahead journal: finished variants are appended here (and synced to disk)
// the moment they arrive, then folded into the HDF5 file at the next checkpoint. A kill at
// any moment loses at most a record that was being written, which is detected by its length
// and checksum and dropped (that variant simply runs again).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "sweep/record.h"

namespace genu {

class Journal {
 public:
  // Opens `path` for appending (creating it), cutting off a torn last record.
  explicit Journal(std::string path);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  void Append(const std::string& record_bytes);  // written and fdatasync'ed before returning
  void Clear();                                  // after a checkpoint holds every record
  std::uint64_t bytes() const { return bytes_; }
  const std::string& path() const { return path_; }

  // Calls fn for every intact record of the journal at `path` (none when it does not exist);
  // returns the length in bytes of the intact prefix.
  static std::uint64_t Replay(const std::string& path,
                              const std::function<void(VariantRecord&&)>& fn);

 private:
  std::string path_;
  int fd_ = -1;
  std::uint64_t bytes_ = 0;
};

}  // namespace genu
