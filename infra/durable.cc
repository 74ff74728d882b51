#include "infra/durable.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace genu {
namespace {

namespace fs = std::filesystem;

std::string FolderOf(const std::string& path) {
  const fs::path dir = fs::path(path).parent_path();
  return dir.empty() ? "." : dir.string();
}

// Whether a failed write ran out of space: the error says so, or the file system has no free
// block left (HDF5 and the C++ library do not always pass ENOSPC on).
bool OutOfSpace(const std::string& message, const std::string& folder) {
  if (message.find(std::strerror(ENOSPC)) != std::string::npos) return true;
  struct statvfs st;
  return ::statvfs(folder.c_str(), &st) == 0 && st.f_bavail == 0;
}

}  // namespace

void SyncToDisk(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const int error = errno;
    if (fd >= 0) ::close(fd);
    throw std::runtime_error(path + ": cannot sync to disk (" + std::strerror(error) + ")");
  }
  ::close(fd);
}

void SyncFolderOf(const std::string& path) { SyncToDisk(FolderOf(path)); }

void WriteDurably(const std::string& path, const std::function<void(const std::string&)>& write,
                  const std::function<void(const std::string&)>& verify) {
  const std::string tmp = path + ".tmp";
  try {
    write(tmp);
    SyncToDisk(tmp);
    verify(tmp);
    fs::rename(tmp, path);
  } catch (const std::exception& e) {
    const std::string folder = FolderOf(path);
    const bool full = OutOfSpace(e.what(), folder);
    std::error_code ignored;
    fs::remove(tmp, ignored);
    if (full) {
      throw DiskFullError("no space left on device (the file system of " + folder +
                          "): cannot write " + path + " (" + e.what() + ")");
    }
    throw std::runtime_error("cannot write " + path + ": " + e.what());
  }
  SyncFolderOf(path);
}

OutputLock::OutputLock(const std::string& path) {
  const std::string lock = path + ".lock";
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw std::runtime_error(lock + ": cannot open the output's lock file (" +
                             std::strerror(errno) + ")");
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK) {
      throw std::runtime_error(path + ": another genu process is writing this output (it holds " +
                               lock + "); wait for it to finish, or choose another output");
    }
    throw std::runtime_error(lock + ": cannot lock (" + std::strerror(error) + ")");
  }
}

OutputLock::~OutputLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

}  // namespace genu
