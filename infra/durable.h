// Writing outputs so that nothing finished is lost: a file is replaced whole or not at all, a
// full disk is named as such, and one process at a time writes each output (docs/reliability.md).
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace genu {

// The file system holding an output is full; the message names the folder and the file.
class DiskFullError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Replaces `path` through a temporary file beside it (PATH.tmp): `write` fills the temporary
// file and throws on any error, the file is synced to disk, `verify` reads it back and throws
// when it does not hold what was written, then it is renamed over `path` and the folder synced.
// On failure the temporary file is removed, `path` is left as it was and the error is thrown
// again, as DiskFullError ("no space left on device ...") when the file system is full.
void WriteDurably(const std::string& path, const std::function<void(const std::string&)>& write,
                  const std::function<void(const std::string&)>& verify);

// Syncs a file (or folder) to disk; throws naming it and the system's reason.
void SyncToDisk(const std::string& path);
// Syncs the folder holding `path`, so that a new name or a rename in it is on disk.
void SyncFolderOf(const std::string& path);

// An advisory lock (flock) on PATH.lock, held while the object lives: one writer per output.
// Throws std::runtime_error naming the output when another process holds it.
class OutputLock {
 public:
  explicit OutputLock(const std::string& path);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace genu
