// Nothing finished is lost and nothing foreign is folded in: a full disk during a checkpoint,
// a second writer, a journal of another sweep and a journal left without its file. In each case
// the sweep either refuses before it changes anything or resumes to the outcomes of an
// uninterrupted run.
#include <sys/mount.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "infra/durable.h"
#include "infra/journal.h"
#include "model/config.h"
#include "sweep/runner.h"
#include "sweep/sweep_file.h"
#include "tests/error_of.h"
#include "tests/short_bend.h"

namespace genu {
namespace {

namespace fs = std::filesystem;
using test::ErrorOf;

// A list sweep of the short bend over the tibial slopes `values`.
std::string SlopeSweep(const std::string& name, const std::string& values) {
  return "[sweep]\nname = \"" + name +
         "\"\ndesign = \"list\"\noutput = \"channels\"\nchannel_points = 11\n" +
         test::kShortBendSweepSet + "[sweep.factors.\"implant.placement.tibial_slope_deg\"]\n" +
         "values = " + values + "\n";
}
const std::string kSpec = SlopeSweep("durable", "[2.0, 3.0, 4.0, 5.0, 6.0]");
const std::string kOtherSpec = SlopeSweep("other", "[7.0, 7.5, 8.0, 8.5, 9.0]");

std::string Fresh(const fs::path& path) {
  for (const char* suffix : {"", ".journal", ".lock", ".tmp"}) fs::remove(path.string() + suffix);
  return path.string();
}

std::string TempPath(const std::string& name) {
  return Fresh(fs::temp_directory_path() / ("genu_durable_sweep_" + name));
}

SweepSummary RunSpec(const std::string& spec_text, const std::string& out,
                     const std::function<void(const SweepProgress&)>& progress = {},
                     double checkpoint_interval_s = 30.0) {
  SweepOptions o;
  o.output = out;
  o.threads = 1;
  o.progress = progress;
  o.checkpoint_interval_s = checkpoint_interval_s;
  return RunSweep(ParseSweepSpec(spec_text, "durable.toml", ""), o);
}

// The outcomes (wall time aside) and status codes of two sweep files are the same.
void ExpectSameOutcomes(const std::string& a, const std::string& b) {
  const SweepContents x = ReadSweepFile(a), y = ReadSweepFile(b);
  EXPECT_EQ(x.status_code, y.status_code);
  const auto& names = x.header.layout.outcome_names;
  const size_t wall = std::find(names.begin(), names.end(), "wall_time_s") - names.begin();
  ASSERT_EQ(x.outcomes.size(), y.outcomes.size());
  for (size_t i = 0; i < x.outcomes.size(); ++i) {
    std::vector<double> p = x.outcomes[i], q = y.outcomes[i];
    if (wall < p.size()) p[wall] = q[wall] = 0.0;
    EXPECT_EQ(std::memcmp(p.data(), q.data(), p.size() * sizeof(double)), 0) << "variant " << i;
  }
}

const std::string& Reference() {
  static const std::string ref = [] {
    // One per process: ctest runs this file's tests as concurrent processes.
    const std::string path = TempPath("reference_" + std::to_string(::getpid()) + ".h5");
    RunSpec(kSpec, path);
    return path;
  }();
  return ref;
}

TEST(SweepDurability, ASecondWriterOnTheSameOutputIsRefused) {
  const std::string out = TempPath("two_writers.h5");
  {
    const OutputLock first_writer(out);  // as a running `genu sweep` holds it
    const std::string e = ErrorOf([&] { RunSpec(kSpec, out); });
    EXPECT_NE(e.find(out + ": another genu process is writing this output"), std::string::npos)
        << e;
    EXPECT_FALSE(fs::exists(out));  // refused before anything was written
  }
  RunSpec(kSpec, out);
  ExpectSameOutcomes(Reference(), out);
}

// A journal of `records` named as the journal of the sweep in `sweep_file`.
void WriteJournalOf(const std::string& sweep_file, const std::string& journal,
                    const std::vector<VariantRecord>& records) {
  const std::string identity = ReadSweepFile(sweep_file).header.identity + " shard 0/1";
  Journal j(journal, {kSweepJournalKind, identity}, kSweepJournalRefusal);
  for (const VariantRecord& r : records) j.Append(SerializeRecord(r));
}

TEST(SweepDurability, AJournalOfAnotherSweepIsRefusedAndLeftAsItWas) {
  // Another sweep of the same layout, whose journal holds three of its variants.
  const std::string other = TempPath("other_sweep.h5");
  RunSpec(kOtherSpec, other);
  std::vector<VariantRecord> records;
  for (std::uint64_t i = 0; i < 3; ++i) records.push_back(ReadVariantRecord(other, i));
  // This sweep, stopped before any variant ran, then given the other sweep's journal.
  const std::string out = TempPath("foreign_journal.h5");
  std::atomic<bool> stop{true};
  SweepOptions o;
  o.output = out;
  o.threads = 1;
  o.stop = &stop;
  EXPECT_TRUE(RunSweep(ParseSweepSpec(kSpec, "durable.toml", ""), o).interrupted);
  WriteJournalOf(other, out + ".journal", records);
  const std::uintmax_t size = fs::file_size(out + ".journal");
  const std::string e = ErrorOf([&] { RunSpec(kSpec, out); });
  EXPECT_NE(e.find(out + ".journal: the journal of another sweep"), std::string::npos) << e;
  EXPECT_EQ(fs::file_size(out + ".journal"), size);
  const SweepContents c = ReadSweepFile(out);
  EXPECT_EQ(std::count(c.status_code.begin(), c.status_code.end(), kVariantPending), 5);
  // Without it, the sweep runs to the uninterrupted outcomes.
  fs::remove(out + ".journal");
  RunSpec(kSpec, out);
  ExpectSameOutcomes(Reference(), out);
}

TEST(SweepDurability, AJournalLeftWithoutItsFileIsRefused) {
  // A sweep killed with variants in its journal, whose file was then deleted.
  const std::string out = TempPath("stale_journal.h5");
  RunSpec(kOtherSpec, out);
  WriteJournalOf(out, out + ".journal", {ReadVariantRecord(out, 0)});
  fs::remove(out);
  const std::string e = ErrorOf([&] { RunSpec(kSpec, out); });
  EXPECT_NE(e.find(out + ".journal: a journal without its sweep file"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(out));
  fs::remove(out + ".journal");
  RunSpec(kSpec, out);
  ExpectSameOutcomes(Reference(), out);
}

// A 2 MiB tmpfs that is filled up after the first checkpoint: the next checkpoint fails, the
// file stays the last complete one, the journal keeps what finished since, and a rerun after
// space is freed resumes to the outcomes of an uninterrupted run.
TEST(SweepDurability, ADiskFullDuringACheckpointLosesNothing) {
  if (geteuid() != 0) GTEST_SKIP() << "the disk-full test mounts a tmpfs: run it as root";
  const fs::path dir = fs::temp_directory_path() / "genu_disk_full";
  fs::create_directories(dir);
  if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=2m") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs on " << dir << " (" << std::strerror(errno)
                 << "): the disk-full test needs CAP_SYS_ADMIN";
  }
  const std::string out = (dir / "full.h5").string();
  const std::string filler = (dir / "filler").string();
  bool filled = false;
  auto fill_after_first = [&](const SweepProgress& p) {
    if (filled || p.done < 1) return;
    filled = true;
    // Leave room for the journal's records but not for a copy of the file.
    const std::uintmax_t keep = fs::file_size(out) / 2;
    std::ofstream f(filler, std::ios::binary);
    const std::string block(4096, 'x');
    while (fs::space(dir).available > keep + block.size() && f.write(block.data(), block.size())) {
      f.flush();
    }
  };
  const std::string e = ErrorOf([&] { RunSpec(kSpec, out, fill_after_first, 0.0); });
  EXPECT_TRUE(filled);
  EXPECT_EQ(e.rfind("no space left on device", 0), 0u) << e;
  EXPECT_NE(e.find(out), std::string::npos) << e;
  EXPECT_NE(e.find("the journal " + out + ".journal keeps every finished variant"),
            std::string::npos)
      << e;
  EXPECT_FALSE(fs::exists(out + ".tmp"));
  // The file is the last complete one; the journal holds what finished after it.
  const SweepState state = ReadSweepState(out);
  const long in_file = std::count_if(state.status_code.begin(), state.status_code.end(),
                                     [](int c) { return c != kVariantPending; });
  EXPECT_GE(in_file, 1);
  std::uint64_t journaled = 0;
  Journal::Replay(out + ".journal", [&](std::string_view) { return ++journaled > 0; });
  EXPECT_GE(journaled, 2u);  // its name and at least the variant whose checkpoint failed
  fs::remove(filler);
  std::uint64_t ran_again = 0;
  const SweepSummary resumed = RunSpec(kSpec, out, [&](const SweepProgress&) { ++ran_again; });
  EXPECT_FALSE(resumed.interrupted);
  EXPECT_EQ(resumed.progress.resumed + ran_again, 5u);
  EXPECT_EQ(resumed.progress.resumed, static_cast<std::uint64_t>(in_file) + journaled - 1);
  ExpectSameOutcomes(Reference(), out);
  ::umount(dir.c_str());
}

}  // namespace
}  // namespace genu
