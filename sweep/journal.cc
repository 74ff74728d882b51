#include "sweep/journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "model/config.h"
#include "results/durable.h"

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

std::uint64_t Journal::Replay(const std::string& path,
                              const std::function<void(VariantRecord&&)>& fn) {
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
    std::optional<VariantRecord> r = DeserializeRecord(bytes);
    if (!r) break;
    fn(std::move(*r));
    good += sizeof n + n;
  }
  return good;
}

VariantRecord JournalNameRecord(const std::string& kind, const std::string& identity) {
  VariantRecord name;
  name.status = kind;
  name.config_hash = identity;
  return name;
}

std::uint64_t Journal::ReplayNamed(const std::string& path, const std::string& kind,
                                   const std::string& identity,
                                   const std::function<void(VariantRecord&&)>& fn) {
  bool first = true;
  std::string found_kind, found_identity;
  const std::uint64_t good = Replay(path, [&](VariantRecord&& r) {
    if (first) {
      first = false;
      found_kind = r.status;
      found_identity = r.config_hash;
    } else if (found_kind == kind && found_identity == identity) {
      fn(std::move(r));
    }
  });
  if (first) return good;  // new, or cut off before its name record was complete
  if (found_kind != kind) {
    throw ConfigError(path + ": not a " + kind + " (its first record names \"" + found_kind +
                      "\"); remove it or choose another output");
  }
  if (found_identity != identity) {
    throw ConfigError(path + ": the journal of another sweep (identity " + found_identity +
                      "; this one " + identity +
                      "): its variants do not belong here; remove it or choose another output");
  }
  return good;
}

Journal::Journal(std::string path) : path_(std::move(path)) {
  Open(Replay(path_, [](VariantRecord&&) {}));
}

Journal::Journal(std::string path, const std::string& kind, const std::string& identity)
    : path_(std::move(path)) {
  // Checked before anything changes the file: a foreign journal is left as it is.
  Open(ReplayNamed(path_, kind, identity, [](VariantRecord&&) {}));
  if (bytes_ == 0) {
    Append(SerializeRecord(JournalNameRecord(kind, identity)));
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

void Journal::Append(const std::string& record_bytes) {
  std::string frame(sizeof(std::uint64_t), '\0');
  const std::uint64_t n = record_bytes.size();
  std::memcpy(frame.data(), &n, sizeof n);
  frame += record_bytes;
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
