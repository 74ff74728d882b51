// The sweep file's readers check the schema and every dataset's shape against the variant count
// before they read, and name the file and the dataset when one is wrong; the journal's codec
// bounds what it allocates by the file's size and refuses a journal of another sweep.
#include "sweep/sweep_file.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "infra/h5.h"
#include "infra/journal.h"
#include "model/config.h"
#include "tests/error_of.h"
#include "tests/small_sweep_header.h"

namespace genu {
namespace {

namespace fs = std::filesystem;
using test::ErrorOf;

std::string TempPath(const std::string& name) {
  const std::string p = (fs::temp_directory_path() / ("genu_sweep_file_" + name)).string();
  fs::remove(p);
  return p;
}

SweepHeader SmallHeader() { return test::SmallSweepHeader(5); }

VariantRecord Record(std::uint64_t index) {
  VariantRecord r;
  r.index = index;
  r.status_code = kVariantCompleted;
  r.status = "completed";
  r.outcomes = {10.0 + index, 20.0 + index};
  r.channels = {0, 1, 2, 3, 4};
  return r;
}

// Replaces /sweep/NAME by an int dataset of `n` zeros (dims {n} or {n, cols}).
void ReplaceWithZeros(const std::string& path, const std::string& name, hsize_t n,
                      hsize_t cols = 0) {
  h5::Handle file = h5::OpenFile(path, h5::Mode::kReadWrite);
  h5::Handle g = h5::OpenGroup(file.id(), "sweep", false);
  ASSERT_GE(H5Ldelete(g.id(), name.c_str(), H5P_DEFAULT), 0);
  const hsize_t dims[2] = {n, cols};
  h5::Handle space(H5Screate_simple(cols ? 2 : 1, dims, nullptr));
  h5::Handle set(H5Dcreate2(g.id(), name.c_str(), H5T_NATIVE_INT, space.id(), H5P_DEFAULT,
                            H5P_DEFAULT, H5P_DEFAULT));
  ASSERT_TRUE(set.valid());
}

TEST(SweepFile, RecordsReadBackInTheirRows) {
  const std::string path = TempPath("roundtrip.h5");
  CreateSweepFile(path, SmallHeader());
  WriteRecords(path, {Record(1)});
  const SweepContents c = ReadSweepFile(path);
  EXPECT_EQ(c.status_code, (std::vector<int>{kVariantPending, kVariantCompleted, kVariantPending}));
  EXPECT_EQ(c.outcomes[1], (std::vector<double>{11.0, 21.0}));
  EXPECT_EQ(ReadVariantRecord(path, 1).channels, (std::vector<double>{0, 1, 2, 3, 4}));
  fs::remove(path);
}

TEST(SweepFile, AStatusCodeLongerThanTheFactorsIsRefusedByEveryReader) {
  const std::string path = TempPath("long_status.h5");
  CreateSweepFile(path, SmallHeader());
  ReplaceWithZeros(path, "status_code", 7);
  for (const std::string& e :
       {ErrorOf([&] { ReadSweepFile(path); }), ErrorOf([&] { ReadSweepState(path); }),
        ErrorOf([&] { ReadVariantRecord(path, 0); }),
        ErrorOf([&] { ReadSweepChannel(path, "flexion_deg"); }),
        ErrorOf([&] { WriteRecords(path, {Record(0)}); })}) {
    EXPECT_NE(e.find(path + ": /sweep/status_code: shape [7], expected [3]"), std::string::npos)
        << e;
  }
  fs::remove(path);
}

TEST(SweepFile, AShortStatusCodeIsRefused) {
  const std::string path = TempPath("short_status.h5");
  CreateSweepFile(path, SmallHeader());
  ReplaceWithZeros(path, "status_code", 1);
  const std::string e = ErrorOf([&] { ReadSweepState(path); });
  EXPECT_NE(e.find("/sweep/status_code: shape [1], expected [3]"), std::string::npos) << e;
  fs::remove(path);
}

TEST(SweepFile, OutcomesOfAnotherWidthAreRefused) {
  const std::string path = TempPath("outcomes.h5");
  CreateSweepFile(path, SmallHeader());
  ReplaceWithZeros(path, "outcomes", 3, 5);
  const std::string e = ErrorOf([&] { ReadSweepFile(path); });
  EXPECT_NE(e.find("/sweep/outcomes: shape [3, 5], expected [3, 2]"), std::string::npos) << e;
  fs::remove(path);
}

TEST(SweepFile, AnUnknownStatusCodeIsRefused) {
  const std::string path = TempPath("code.h5");
  CreateSweepFile(path, SmallHeader());
  VariantRecord r = Record(2);
  r.status_code = 77;
  WriteRecords(path, {r});
  const std::string e = ErrorOf([&] { ReadSweepFile(path); });
  EXPECT_NE(e.find("variant 2 has status code 77"), std::string::npos) << e;
  fs::remove(path);
}

TEST(SweepFile, AVariantOutOfRangeIsRefused) {
  const std::string path = TempPath("range.h5");
  CreateSweepFile(path, SmallHeader());
  EXPECT_NE(ErrorOf([&] { ReadVariantRecord(path, 3); }).find("variant 3 is out of range"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { WriteRecords(path, {Record(9)}); }).find("variant 9 is out of range"),
            std::string::npos);
  fs::remove(path);
}

TEST(SweepFile, AnotherSchemaIsRefused) {
  const std::string path = TempPath("schema.h5");
  CreateSweepFile(path, SmallHeader());
  {
    h5::Handle file = h5::OpenFile(path, h5::Mode::kReadWrite);
    h5::Handle g = h5::OpenGroup(file.id(), "sweep", false);
    h5::WriteStringAttribute(g.id(), "schema", "genu-sweep-99");
  }
  const std::string e = ErrorOf([&] { ReadSweepFile(path); });
  EXPECT_NE(e.find("schema = \"genu-sweep-99\""), std::string::npos) << e;
  fs::remove(path);
}

TEST(SweepFile, AnUnknownChannelListsTheFilesChannels) {
  const std::string path = TempPath("channel.h5");
  CreateSweepFile(path, SmallHeader());
  const std::string e = ErrorOf([&] { ReadSweepChannel(path, "nope"); });
  EXPECT_NE(e.find("no sweep channel nope (the file holds: flexion_deg)"), std::string::npos) << e;
  fs::remove(path);
}

void AppendFrame(const std::string& path, std::uint64_t length, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::app);
  out.write(reinterpret_cast<const char*>(&length), sizeof length);
  out << bytes;
}

// Found by fuzz_journal under UBSan: decoding an empty vector passed a null pointer to memcpy.
TEST(Journal, ARecordWithoutOutcomesOrChannelsRoundTrips) {
  VariantRecord r = Record(1);
  r.outcomes.clear();
  r.channels.clear();
  const std::optional<VariantRecord> back = DeserializeRecord(SerializeRecord(r));
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->index, 1u);
  EXPECT_TRUE(back->outcomes.empty());
  EXPECT_TRUE(back->channels.empty());
}

TEST(Journal, AHugeLengthEndsTheIntactPrefixWithoutAllocating) {
  const std::string path = TempPath("huge.journal");
  const std::string first = SerializeRecord(Record(0));
  AppendFrame(path, first.size(), first);
  AppendFrame(path, 1ull << 40, "short");  // 1 TiB claimed, 5 bytes present
  int seen = 0;
  const std::uint64_t good =
      Journal::Replay(path, VariantRecords([&](VariantRecord&&) { ++seen; }));
  EXPECT_EQ(seen, 1);
  EXPECT_EQ(good, sizeof(std::uint64_t) + first.size());
  fs::remove(path);
}

TEST(Journal, ANamedJournalKeepsItsNameAcrossClearAndRefusesAnotherSweep) {
  const std::string path = TempPath("named.journal");
  {
    Journal j(path, {kSweepJournalKind, "aaaa shard 0/1"}, kSweepJournalRefusal);
    j.Append(SerializeRecord(Record(1)));
    j.Clear();
    j.Append(SerializeRecord(Record(2)));
  }
  std::vector<std::uint64_t> seen;
  Journal::ReplayNamed(path, {kSweepJournalKind, "aaaa shard 0/1"},
                       VariantRecords([&](VariantRecord&& r) { seen.push_back(r.index); }),
                       kSweepJournalRefusal);
  EXPECT_EQ(seen, std::vector<std::uint64_t>{2});
  const std::uintmax_t size = fs::file_size(path);
  const std::string e = ErrorOf([&] {
    Journal j(path, {kSweepJournalKind, "bbbb shard 0/1"}, kSweepJournalRefusal);
  });
  EXPECT_NE(e.find(path + ": the journal of another sweep (identity aaaa shard 0/1"),
            std::string::npos)
      << e;
  EXPECT_EQ(fs::file_size(path), size);  // left as it was
  fs::remove(path);
}

TEST(Journal, AnUnnamedJournalIsNotTakenForASweepsJournal) {
  const std::string path = TempPath("unnamed.journal");
  const std::string record = SerializeRecord(Record(0));
  AppendFrame(path, record.size(), record);
  const std::string e = ErrorOf([&] {
    Journal::ReplayNamed(path, {kSweepJournalKind, "x"}, VariantRecords([](VariantRecord&&) {}),
                         kSweepJournalRefusal);
  });
  EXPECT_NE(e.find(std::string("not a ") + kSweepJournalKind), std::string::npos) << e;
  fs::remove(path);
}

}  // namespace
}  // namespace genu
