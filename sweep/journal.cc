#include "sweep/journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace genu {
namespace {

[[noreturn]] void Fail(const std::string& what, const std::string& path) {
  throw std::runtime_error(what + " " + path + ": " + std::strerror(errno));
}

}  // namespace

std::uint64_t Journal::Replay(const std::string& path,
                              const std::function<void(VariantRecord&&)>& fn) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return 0;
  std::uint64_t good = 0;
  std::string bytes;
  for (;;) {
    std::uint64_t n = 0;
    if (!in.read(reinterpret_cast<char*>(&n), sizeof n)) break;
    if (n > (1ull << 34)) break;  // a torn length
    bytes.resize(n);
    if (!in.read(bytes.data(), static_cast<std::streamsize>(n))) break;
    std::optional<VariantRecord> r = DeserializeRecord(bytes);
    if (!r) break;
    fn(std::move(*r));
    good += sizeof n + n;
  }
  return good;
}

Journal::Journal(std::string path) : path_(std::move(path)) {
  const std::uint64_t good = Replay(path_, [](VariantRecord&&) {});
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
  if (::ftruncate(fd_, 0) != 0 || ::lseek(fd_, 0, SEEK_SET) < 0 || ::fsync(fd_) != 0) {
    Fail("cannot clear the journal", path_);
  }
  bytes_ = 0;
}

}  // namespace genu
