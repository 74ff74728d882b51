#include "infra/journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <vector>

#include "infra/config_error.h"
#include "infra/durable.h"

namespace genu {
namespace {

[[noreturn]] void Fail(const std::string& what, const std::string& path) {
  const int error = errno;
  if (error == ENOSPC) {
    throw DiskFullError("no space left on device: " + what + " " + path + " (" +
                        std::strerror(error) + ")");
  }
  throw std::runtime_error(what + " " + path + ": " + std::strerror(error));
}

// The length of the first frame (length field and record) of a journal.
std::uint64_t FrameBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  return sizeof n + n;
}

}  // namespace

std::uint64_t Journal::Replay(const std::string& path, const JournalRecordFn& fn) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return 0;
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) return 0;
  std::uint64_t good = 0;
  std::string bytes;
  for (;;) {
    std::uint64_t n = 0;
    if (!in.read(reinterpret_cast<char*>(&n), sizeof n)) break;
    if (n > size - good - sizeof n) break;  // a torn or corrupt length
    bytes.resize(n);
    if (!in.read(bytes.data(), static_cast<std::streamsize>(n))) break;
    if (!RecordReader::Unseal(bytes) || !fn(bytes)) break;
    good += sizeof n + n;
  }
  return good;
}

std::uint64_t Journal::ReplayNamed(const std::string& path, const JournalName& name,
                                   const JournalRecordFn& fn, const JournalRefusal& refusal) {
  bool first = true;
  std::optional<JournalName> found;
  const std::uint64_t good = Replay(path, [&](std::string_view bytes) {
    if (!first)
      return found->kind == name.kind && found->identity == name.identity ? fn(bytes) : true;
    first = false;
    found = UnsealJournalName(bytes);
    return true;
  });
  if (first) return good;  // new, or cut off before its name record was complete
  if (!found) {
    throw ConfigError(path + ": not a " + name.kind +
                      " (its first record is not a journal's name: a journal of an older genu, "
                      "or another file); remove it or choose another output");
  }
  if (found->kind != name.kind) {
    throw ConfigError(path + ": not a " + name.kind + " (its first record names \"" + found->kind +
                      "\"); remove it or choose another output");
  }
  if (found->identity != name.identity) {
    throw ConfigError(path + ": the journal of another " + refusal.owner + " (identity " +
                      found->identity + "; this one " + name.identity +
                      "): its records do not belong here; " + refusal.advice);
  }
  return good;
}

Journal::Journal(std::string path) : path_(std::move(path)) {
  Open(Replay(path_, [](std::string_view) { return true; }));
}

Journal::Journal(std::string path, const JournalName& name, const JournalRefusal& refusal)
    : path_(std::move(path)) {
  // Checked before anything changes the file: a foreign journal is left as it is.
  Open(ReplayNamed(
      path_, name, [](std::string_view) { return true; }, refusal));
  if (bytes_ == 0) {
    Append(SealJournalName(name));
    SyncFolderOf(path_);  // the new file's name too
  }
  name_bytes_ = bytes_ == 0 ? 0 : FrameBytes(path_);
}

void Journal::Open(std::uint64_t good) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) Fail("cannot open the journal", path_);
  if (::ftruncate(fd_, static_cast<off_t>(good)) != 0) Fail("cannot truncate the journal", path_);
  if (::lseek(fd_, static_cast<off_t>(good), SEEK_SET) < 0) Fail("cannot seek the journal", path_);
  bytes_ = good;
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::Append(const std::string& sealed_record) {
  std::string frame(sizeof(std::uint64_t), '\0');
  const std::uint64_t n = sealed_record.size();
  std::memcpy(frame.data(), &n, sizeof n);
  frame += sealed_record;
  size_t done = 0;
  while (done < frame.size()) {
    const ssize_t w = ::write(fd_, frame.data() + done, frame.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      Fail("cannot write the journal", path_);
    }
    done += static_cast<size_t>(w);
  }
  if (::fdatasync(fd_) != 0) Fail("cannot sync the journal", path_);
  bytes_ += frame.size();
}

void Journal::Clear() {
  // A named journal keeps its name record.
  if (::ftruncate(fd_, static_cast<off_t>(name_bytes_)) != 0 ||
      ::lseek(fd_, static_cast<off_t>(name_bytes_), SEEK_SET) < 0 || ::fsync(fd_) != 0) {
    Fail("cannot clear the journal", path_);
  }
  bytes_ = name_bytes_;
}

}  // namespace genu
