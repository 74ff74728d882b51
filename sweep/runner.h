// Runs a sweep: every variant of the spec (or one shard's share) in parallel with oneTBB,
// records streamed through a bounded queue to one writer thread that appends them to the
// journal and checkpoints them into the HDF5 file (docs/sweep.md). Resumes a file left by an
// interrupted or killed run of the same sweep. Deterministic: each variant depends only on its
// index, so the file's contents are the same whatever the thread count or interruptions.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sweep/spec.h"

namespace genu {

struct SweepProgress {
  std::uint64_t total = 0;    // variants of this shard
  std::uint64_t done = 0;     // finished (this run and earlier ones)
  std::uint64_t failed = 0;   // finished but not completed (abnormal or refused)
  std::uint64_t resumed = 0;  // found finished in the file at the start
  double elapsed_s = 0.0;
  double rate_per_s = 0.0;  // variants finished per second in this run
};

// How the processes of a distributed sweep exchange work (sweep/mpi_transport.h implements
// it with MPI). Rank 0 owns the file: it finds what is pending, hands every rank the list,
// runs its share and writes everyone's records; the other ranks run their share and send.
class SweepTransport {
 public:
  virtual ~SweepTransport() = default;
  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  // Rank 0's list of pending variants, received by every rank.
  virtual void BroadcastPending(std::vector<std::uint64_t>& pending) = 0;
  virtual void SendRecord(const std::string& bytes) = 0;  // ranks > 0; thread-safe
  virtual void SendDone() = 0;                            // ranks > 0, after the last record
  // Rank 0: the next record from any other rank; false once every rank is done.
  virtual bool ReceiveRecord(std::string& bytes) = 0;
};

struct SweepOptions {
  std::string output;
  int threads = 0;  // 0 = all cores
  int shard_index = 0, shard_count = 1;
  double checkpoint_interval_s = 30.0;  // at least this often while variants finish
  // Called by the writer thread after each finished variant.
  std::function<void(const SweepProgress&)> progress;
  // Set (e.g. by a signal handler) to stop: running variants finish and are kept.
  const std::atomic<bool>* stop = nullptr;
  // Several processes (MPI): nullptr for one process.
  SweepTransport* transport = nullptr;
};

struct SweepSummary {
  SweepProgress progress;
  bool interrupted = false;
};

// Throws ConfigError for a bad spec or base configuration, or when the output holds another
// sweep; std::runtime_error for I/O failures.
SweepSummary RunSweep(const SweepSpec& spec, const SweepOptions& options);

// The variants of a shard: index % count == shard.
inline bool InShard(std::uint64_t index, int shard, int count) {
  return index % static_cast<std::uint64_t>(count) == static_cast<std::uint64_t>(shard);
}

// Joins shard files of one sweep into `output` (every shard's finished variants); throws
// ConfigError when the inputs belong to different sweeps.
void MergeSweepFiles(const std::vector<std::string>& inputs, const std::string& output);

}  // namespace genu
