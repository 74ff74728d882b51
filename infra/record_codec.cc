#include "infra/record_codec.h"

#include <array>

namespace genu {
namespace {

constexpr std::uint32_t kJournalNameMagic = 0x314e4a47;  // "GJN1"

}  // namespace

std::uint32_t Crc32(std::string_view bytes) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) c = table[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::string RecordWriter::Sealed() {
  const std::uint32_t crc = Crc32(out_);
  Put<std::uint32_t>(crc);
  return std::move(out_);
}

std::optional<RecordReader> RecordReader::Unseal(std::string_view sealed) {
  if (sealed.size() < 8) return std::nullopt;
  std::uint32_t crc;
  std::memcpy(&crc, sealed.data() + sealed.size() - 4, 4);
  const std::string_view body = sealed.substr(0, sealed.size() - 4);
  if (Crc32(body) != crc) return std::nullopt;
  return RecordReader(body);
}

bool RecordReader::Get(std::string& s) {
  std::uint64_t n;
  if (!Get(n) || in_.size() < n) return false;
  s.assign(in_.data(), n);
  in_.remove_prefix(n);
  return true;
}

bool RecordReader::Get(std::vector<double>& v) {
  std::uint64_t n;
  if (!Get(n) || n > in_.size() / sizeof(double)) return false;
  v.resize(n);
  if (n) std::memcpy(v.data(), in_.data(), n * sizeof(double));
  in_.remove_prefix(n * sizeof(double));
  return true;
}

std::string SealJournalName(const JournalName& name) {
  RecordWriter w;
  w.Put<std::uint32_t>(kJournalNameMagic);
  w.Put(name.kind);
  w.Put(name.identity);
  return w.Sealed();
}

std::optional<JournalName> UnsealJournalName(std::string_view sealed) {
  std::optional<RecordReader> in = RecordReader::Unseal(sealed);
  JournalName name;
  std::uint32_t magic;
  if (!in || !in->Get(magic) || magic != kJournalNameMagic || !in->Get(name.kind) ||
      !in->Get(name.identity) || !in->done()) {
    return std::nullopt;
  }
  return name;
}

}  // namespace genu
