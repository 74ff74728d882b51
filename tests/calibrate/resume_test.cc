// Resuming a calibration from its journal (calibrate/evaluation_journal.h): a fit stopped at
// several moments and run again ends with the same parameters and the same history, bit for
// bit, as an uninterrupted fit, simulating no candidate twice; a journal of another
// calibration is refused naming both identities (or discarded on request); a torn last
// record is dropped. The starts of a multi-start fit run in parallel with the same result on
// one or two threads.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "calibrate/calibration.h"
#include "calibrate/evaluation_journal.h"
#include "infra/record_codec.h"
#include "tests/calibrate/fixture.h"

namespace genu {
namespace {

using calib_test::SpecText;

std::string TempDir() { return calib_test::ScratchDir("genu_calibration_resume").string(); }

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Bitwise equality of two results: parameters, cost, statistics and every evaluation.
void ExpectSameResult(const CalibResult& a, const CalibResult& b) {
  ASSERT_EQ(a.values.size(), b.values.size());
  for (size_t j = 0; j < a.values.size(); ++j) {
    EXPECT_TRUE(SameBits(a.values[j], b.values[j])) << a.values[j] << " vs " << b.values[j];
    EXPECT_TRUE(SameBits(a.standard_error[j], b.standard_error[j]));
  }
  EXPECT_TRUE(SameBits(a.cost, b.cost));
  EXPECT_EQ(a.best_start, b.best_start);
  EXPECT_EQ(a.messages, b.messages);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (size_t i = 0; i < a.history.size(); ++i) {
    const Evaluation &x = a.history[i], &y = b.history[i];
    ASSERT_EQ(x.values.size(), y.values.size());
    for (size_t j = 0; j < x.values.size(); ++j) {
      EXPECT_TRUE(SameBits(x.values[j], y.values[j])) << "evaluation " << i;
    }
    EXPECT_TRUE(SameBits(x.cost, y.cost)) << "evaluation " << i;
    EXPECT_EQ(x.status_code, y.status_code);
    EXPECT_EQ(x.start, y.start);
    EXPECT_EQ(x.jacobian, y.jacobian);
  }
}

// A Ceres fit of the two MCL bundles to non-trivial targets, from starts off the optimum.
CalibSpec CeresSpec(int max_evaluations) {
  CalibSpec spec = ParseCalibSpec(SpecText("ceres", 35.0, 17.0, max_evaluations), "calib.toml", "");
  for (CalibTarget& t : spec.targets) {
    for (size_t i = 0; i < t.values.size(); ++i) t.values[i] = 20.0 + 0.1 * t.activity_pct[i];
  }
  return spec;
}

TEST(CalibrationResume, StoppedAtSeveralMomentsThenResumedEqualsAnUninterruptedRun) {
  const CalibSpec spec = CeresSpec(14);
  const CalibResult reference = RunCalibration(spec, 1);
  std::set<std::vector<double>> distinct;
  for (const Evaluation& e : reference.history) distinct.insert(e.values);

  const std::string journal = TempDir() + "/stopped.h5.journal";
  std::filesystem::remove(journal);
  int simulated = 0;
  for (int stop_after : {1, 4, 9}) {
    std::atomic<bool> stop{false};
    CalibOptions o;
    o.threads = 1;
    o.journal = journal;
    o.stop = &stop;
    int this_run = 0;
    o.progress = [&](const CalibProgress& p) {
      this_run = p.simulated;
      if (p.evaluations >= stop_after) stop = true;
    };
    EXPECT_THROW(RunCalibration(spec, o), CalibInterrupted) << "stopped after " << stop_after;
    simulated += this_run;
    if (stop_after == 4) {
      // A record torn by a kill mid-write: dropped, that evaluation simply runs again.
      std::ofstream(journal, std::ios::app | std::ios::binary) << std::string("\x40\0\0\0torn", 8);
    }
  }
  CalibOptions o;
  o.threads = 2;  // the result does not depend on the thread count either
  o.journal = journal;
  int last_run = 0;
  o.progress = [&](const CalibProgress& p) { last_run = p.simulated; };
  const CalibResult resumed = RunCalibration(spec, o);
  simulated += last_run;
  EXPECT_GT(resumed.replayable, 0);
  ExpectSameResult(reference, resumed);
  // Every candidate was simulated once over all the runs (the optimum's series and the
  // repeated points come from the journal).
  EXPECT_EQ(simulated, static_cast<int>(distinct.size()));
}

TEST(CalibrationResume, JournalOfAnotherCalibrationIsRefusedOrDiscarded) {
  const std::string journal = TempDir() + "/other.h5.journal";
  std::filesystem::remove(journal);
  CalibSpec a = ParseCalibSpec(SpecText("bobyqa", 30.0, 20.0, 2), "calib.toml", "");
  std::atomic<bool> stop{false};
  CalibOptions o;
  o.threads = 1;
  o.journal = journal;
  o.stop = &stop;
  o.progress = [&](const CalibProgress&) { stop = true; };
  EXPECT_THROW(RunCalibration(a, o), CalibInterrupted);
  ASSERT_TRUE(std::filesystem::exists(journal));

  // Another target series under the same file: refused, naming both identities.
  CalibSpec b = a;
  b.targets[0].values[3] = 1.0;
  const std::string ia = CalibIdentity(a, a.BaseConfig()), ib = CalibIdentity(b, b.BaseConfig());
  ASSERT_NE(ia, ib);
  o.stop = nullptr;
  o.progress = nullptr;
  try {
    RunCalibration(b, o);
    ADD_FAILURE() << "a journal of another calibration was accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(journal), std::string::npos) << what;
    EXPECT_NE(what.find(ia), std::string::npos) << what;
    EXPECT_NE(what.find(ib), std::string::npos) << what;
    EXPECT_NE(what.find("--restart"), std::string::npos) << what;
  }
  // Discarded with restart: a fresh fit, nothing replayed.
  o.restart = true;
  const CalibResult fresh = RunCalibration(b, o);
  EXPECT_EQ(fresh.replayable, 0);
  EXPECT_FALSE(fresh.history.empty());

  // A file that is not a calibration journal is not overwritten.
  const std::string foreign = TempDir() + "/foreign.journal";
  std::ofstream(foreign) << "not a journal";
  {
    // A sealed record of another kind first: intact, but not a journal's name.
    RecordWriter w;
    w.Put<std::uint32_t>(0x31525647);  // a sweep variant's magic
    w.Put(std::string("completed"));
    const std::string bytes = w.Sealed();
    std::ofstream out(foreign, std::ios::binary | std::ios::trunc);
    const std::uint64_t n = bytes.size();
    out.write(reinterpret_cast<const char*>(&n), sizeof n);
    out << bytes;
  }
  const std::uintmax_t size = std::filesystem::file_size(foreign);
  EXPECT_THROW(EvaluationJournal(foreign, ia, false), ConfigError);
  EXPECT_EQ(std::filesystem::file_size(foreign), size);  // left as it was
}

TEST(CalibrationFitShort, ParallelStartsAreTheSameOnOneOrTwoThreads) {
  // CRS2 (random numbers, seeded per start) from two starts.
  CalibSpec spec = ParseCalibSpec(SpecText("crs2", 30.0, 20.0, 4), "calib.toml", "");
  spec.starts = 2;
  spec.seed = 7;
  const CalibResult one = RunCalibration(spec, 1);
  const CalibResult two = RunCalibration(spec, 2);
  ASSERT_EQ(one.start_cost.size(), 2u);
  ExpectSameResult(one, two);
  for (int s = 0; s < 2; ++s) {
    int n = 0;
    for (const Evaluation& e : one.history) n += e.start == s && !e.jacobian ? 1 : 0;
    EXPECT_EQ(n, 4) << "start " << s;  // max_evaluations per start
  }
}

}  // namespace
}  // namespace genu
