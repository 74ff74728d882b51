// Records as byte strings: fixed-width numbers, length-prefixed strings and vectors of doubles
// in the machine's byte order, sealed by a CRC-32 of everything before it. The journal
// (infra/journal.h) keeps any sealed record; what a record holds is its owner's (a sweep's
// variant, sweep/record.h; a calibration's evaluation, calibrate/evaluation_journal.h), each
// starting with a magic number of its own.
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace genu {

// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320).
std::uint32_t Crc32(std::string_view bytes);

class RecordWriter {
 public:
  template <typename T>
  void Put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out_.append(b, sizeof(T));
  }
  void Put(const std::string& s) {
    Put<std::uint64_t>(s.size());
    out_ += s;
  }
  void Put(const std::vector<double>& v) {
    Put<std::uint64_t>(v.size());
    out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  }
  // The record with its CRC-32 appended; the writer is spent.
  std::string Sealed();

 private:
  std::string out_;
};

class RecordReader {
 public:
  // A reader of a sealed record's body; nullopt when `sealed` is too short or its CRC-32 does
  // not match (a torn or corrupt record).
  static std::optional<RecordReader> Unseal(std::string_view sealed);

  template <typename T>
  bool Get(T& v) {
    if (in_.size() < sizeof(T)) return false;
    std::memcpy(&v, in_.data(), sizeof(T));
    in_.remove_prefix(sizeof(T));
    return true;
  }
  bool Get(std::string& s);
  bool Get(std::vector<double>& v);
  bool done() const { return in_.empty(); }

 private:
  explicit RecordReader(std::string_view body) : in_(body) {}
  std::string_view in_;
};

// A journal's name (its first record): the kind of journal and the identity of what it
// belongs to.
struct JournalName {
  std::string kind, identity;
};
std::string SealJournalName(const JournalName& name);
std::optional<JournalName> UnsealJournalName(std::string_view sealed);

}  // namespace genu
