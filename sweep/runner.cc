#include "sweep/runner.h"

#include <fcntl.h>
#include <unistd.h>

#include <oneapi/tbb/concurrent_queue.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <thread>
#include <vector>

#include "infra/durable.h"
#include "infra/journal.h"
#include "infra/parallel.h"
#include "infra/quoting.h"
#include "model/model_builder.h"
#include "results/run_file.h"
#include "sweep/sweep_file.h"

namespace genu {
namespace {

namespace fs = std::filesystem;

// Stores records into a file in batches of 64 (bounded memory, few HDF5 opens).
class BatchedWriter {
 public:
  explicit BatchedWriter(std::string path) : path_(std::move(path)) {}
  void Add(VariantRecord&& r) {
    batch_.push_back(std::move(r));
    if (batch_.size() == 64) {
      WriteRecords(path_, batch_);
      batch_.clear();
    }
  }
  void Flush() {
    WriteRecords(path_, batch_);
    batch_.clear();
  }

 private:
  std::string path_;
  std::vector<VariantRecord> batch_;
};

// Replaces `path` by a copy with the journal's records stored, through WriteDurably: the file on
// disk is always either the previous complete file or the new one, read back and checked.
void Checkpoint(const std::string& path, const std::string& journal_path,
                const std::string& journal_identity) {
  std::vector<std::pair<std::uint64_t, int>> stored;  // (variant, status code)
  WriteDurably(
      path,
      [&](const std::string& tmp) {
        stored.clear();
        fs::copy_file(path, tmp, fs::copy_options::overwrite_existing);
        BatchedWriter out(tmp);
        Journal::ReplayNamed(journal_path, {kSweepJournalKind, journal_identity},
                             VariantRecords([&](VariantRecord&& r) {
                               stored.emplace_back(r.index, r.status_code);
                               out.Add(std::move(r));
                             }),
                             kSweepJournalRefusal);
        out.Flush();
      },
      [&](const std::string& tmp) {
        const SweepState back = ReadSweepState(tmp);
        for (const auto& [index, code] : stored) {
          if (back.status_code.at(index) != code) {
            throw std::runtime_error(
                tmp + ": variant " + std::to_string(index) + " reads back with status code " +
                std::to_string(back.status_code[index]) + ", not " + std::to_string(code));
          }
        }
      });
}

std::string ProvenanceText(const std::string& start) {
  const Provenance p = CurrentProvenance(start, {{"oneTBB", TbbVersion()}});
  return "genu " + p.genu_version + " (" + p.git_commit + ")\nbuild flags: " + p.build_flags +
         "\ndependencies: " + p.dependencies + "\nhost: " + p.host +
         "\nstarted: " + p.start_time_utc + "\n";
}

// Runs the variants `indices` on `threads` TBB workers, handing each finished record to sink.
void RunShare(const SweepSpec& spec, const SweepOptions& o, const Config& base,
              const RecordLayout& layout, const std::vector<std::vector<double>>& rows,
              const std::vector<std::uint64_t>& indices, SharedParts& shared, int threads,
              const std::atomic<bool>& failed, const std::function<void(std::string)>& sink) {
  oneapi::tbb::task_arena arena(threads);
  arena.execute([&] {
    oneapi::tbb::parallel_for(
        oneapi::tbb::blocked_range<size_t>(0, indices.size(), 1),
        [&](const oneapi::tbb::blocked_range<size_t>& range) {
          for (size_t p = range.begin(); p != range.end(); ++p) {
            if ((o.stop && o.stop->load()) || failed) return;
            const std::uint64_t i = indices[p];
            sink(
                SerializeRecord(RunVariant(i, spec.VariantConfig(base, rows[i]), layout, &shared)));
          }
        },
        oneapi::tbb::simple_partitioner());
  });
}

// A rank other than 0: its share of rank 0's pending list, every record sent to rank 0.
SweepSummary RunRemoteShare(const SweepSpec& spec, const SweepOptions& o, const Config& base,
                            const RecordLayout& layout,
                            const std::vector<std::vector<double>>& rows, SharedParts& shared,
                            SweepTransport& net) {
  std::vector<std::uint64_t> pending;
  net.BroadcastPending(pending);
  std::vector<std::uint64_t> local;
  for (size_t p = net.rank(); p < pending.size(); p += net.ranks()) local.push_back(pending[p]);
  const int threads = o.threads > 0 ? o.threads : oneapi::tbb::info::default_concurrency();
  std::atomic<bool> never{false};
  std::atomic<std::uint64_t> sent{0};
  RunShare(spec, o, base, layout, rows, local, shared, threads, never, [&](std::string bytes) {
    net.SendRecord(bytes);
    ++sent;
  });
  net.SendDone();
  SweepSummary s;
  s.progress.done = sent;
  s.progress.total = local.size();
  s.interrupted = s.progress.done < s.progress.total;
  return s;
}

}  // namespace

SweepSummary RunSweep(const SweepSpec& spec, const SweepOptions& o) {
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    throw ConfigError("--shard " + std::to_string(o.shard_index) + "/" +
                      std::to_string(o.shard_count) + ": must be I/N with 0 <= I < N");
  }
  const Config base = spec.BaseConfig();
  SharedParts shared;  // implant geometry built once per distinct geometry
  const Model base_model = BuildModel(base, &shared);
  // A categorical factor's levels may bring channels and outcomes of their own (a family's
  // cam-post): the layout is the union over the base and each level applied to it alone.
  std::vector<Model> level_models;
  for (size_t j = 0; j < spec.factors.size(); ++j) {
    const Factor& f = spec.factors[j];
    for (size_t level = 0; level < f.labels.size(); ++level) {
      Config c = base;
      c.Set(f.path + "=" + TomlString(f.labels[level]), "sweep factor");
      try {
        level_models.push_back(BuildModel(c, &shared));
      } catch (const ConfigError&) {
        // The level's variants record the refusal themselves.
      }
    }
  }
  std::vector<const Model*> layout_models{&base_model};
  for (const Model& m : level_models) layout_models.push_back(&m);
  const RecordLayout layout = MakeRecordLayout(
      layout_models, spec.output == OutputKind::kChannels ? spec.channel_points : 0);
  const std::vector<std::vector<double>> rows = spec.Variants();
  const std::string shard = std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count);
  const std::string identity = Fnv1a64(spec.text + "\n" + base.ToToml());
  const std::string journal_path = o.output + ".journal";

  const std::string journal_identity = identity + " shard " + shard;

  SweepTransport* net = o.transport;
  const int rank = net ? net->rank() : 0, ranks = net ? net->ranks() : 1;
  if (rank > 0) return RunRemoteShare(spec, o, base, layout, rows, shared, *net);

  // One writer per output: a second sweep on the same file is refused here.
  const OutputLock lock(o.output);
  // Resume a file of the same sweep, or start a new one.
  std::vector<bool> done(rows.size(), false);
  SweepProgress progress;
  if (!fs::exists(o.output) && fs::exists(journal_path)) {
    throw ConfigError(journal_path + ": a journal without its sweep file " + o.output +
                      " (left after the file was removed?): its variants cannot be placed; "
                      "remove the journal to start again");
  }
  if (fs::exists(o.output)) {
    if (!IsSweepFile(o.output)) {
      throw ConfigError(o.output + ": exists and is not a genu sweep file (choose another output)");
    }
    SweepState c = ReadSweepState(o.output);
    if (c.identity != identity || c.shard != shard) {
      throw ConfigError(o.output + ": holds another sweep (identity " + c.identity + ", shard " +
                        c.shard + "; this one " + identity + ", shard " + shard +
                        "): choose another output or remove it");
    }
    if (c.status_code.size() != rows.size()) {
      throw ConfigError(o.output + ": holds " + std::to_string(c.status_code.size()) +
                        " variants, but the sweep has " + std::to_string(rows.size()) +
                        ": a damaged file; choose another output or remove it");
    }
    // Variants finished after the last checkpoint of the interrupted run.
    if (fs::exists(journal_path)) {
      // A journal of another sweep is refused before anything is written.
      Journal::ReplayNamed(journal_path, {kSweepJournalKind, journal_identity},
                           VariantRecords([](VariantRecord&&) {}), kSweepJournalRefusal);
      Checkpoint(o.output, journal_path, journal_identity);
      c = ReadSweepState(o.output);
    }
    for (size_t i = 0; i < rows.size(); ++i) {
      if (c.status_code[i] != kVariantPending) {
        done[i] = true;
        ++progress.resumed;
        if (c.status_code[i] != kVariantCompleted) ++progress.failed;
      }
    }
  } else {
    SweepHeader h;
    h.name = spec.name;
    h.description = spec.description;
    h.design = DesignKindName(spec.design);
    h.spec_toml = spec.text;
    h.base_config_toml = base.ToToml();
    h.identity = identity;
    h.shard = shard;
    h.provenance_text = ProvenanceText(UtcNow());
    for (const Factor& f : spec.factors) {
      h.factor_names.push_back(f.path);
      std::string joined;
      for (const std::string& l : f.labels) joined += (joined.empty() ? "" : "\n") + l;
      h.factor_labels.push_back(joined);
    }
    h.factors = rows;
    h.layout = layout;
    WriteDurably(
        o.output, [&](const std::string& tmp) { CreateSweepFile(tmp, h); },
        [&](const std::string& tmp) {
          if (ReadSweepState(tmp).status_code.size() != rows.size()) {
            throw std::runtime_error(tmp + ": reads back with another number of variants");
          }
        });
  }
  std::vector<std::uint64_t> pending;
  for (std::uint64_t i = 0; i < rows.size(); ++i) {
    if (!InShard(i, o.shard_index, o.shard_count)) continue;
    ++progress.total;
    if (!done[i]) pending.push_back(i);
  }
  progress.done = progress.resumed;
  if (net) net->BroadcastPending(pending);
  // This process's share: every ranks-th pending variant, from its rank on.
  std::vector<std::uint64_t> local;
  for (size_t p = rank; p < pending.size(); p += ranks) local.push_back(pending[p]);

  // Workers -> bounded queue -> the writer (journal, checkpoints, progress).
  const int threads = o.threads > 0 ? o.threads : oneapi::tbb::info::default_concurrency();
  oneapi::tbb::concurrent_bounded_queue<std::optional<std::string>> queue;
  queue.set_capacity(2 * threads);
  Journal journal(journal_path, {kSweepJournalKind, journal_identity}, kSweepJournalRefusal);
  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  std::exception_ptr writer_error;
  std::atomic<bool> writer_failed{false};
  std::thread writer([&] {
    double last_checkpoint = 0.0;
    std::uint64_t file_bytes = fs::file_size(o.output);
    std::uint64_t new_done = 0;
    for (;;) {
      std::optional<std::string> item;
      queue.pop(item);
      if (!item) break;
      if (writer_failed) continue;  // drain so workers never block
      try {
        const std::optional<VariantRecord> r = DeserializeRecord(*item);
        journal.Append(*item);
        ++progress.done;
        ++new_done;
        if (r && r->status_code != kVariantCompleted) ++progress.failed;
        progress.elapsed_s = seconds();
        progress.rate_per_s = new_done / std::max(progress.elapsed_s, 1e-9);
        // Checkpoint on time, or when the journal reaches a quarter of the file: copying the
        // file costs O(file), so this keeps the total copying linear in the sweep's size.
        if (progress.elapsed_s - last_checkpoint >= o.checkpoint_interval_s ||
            journal.bytes() >= std::max<std::uint64_t>(1 << 20, file_bytes / 4)) {
          Checkpoint(o.output, journal.path(), journal_identity);
          journal.Clear();  // only once the file holds every record
          file_bytes = fs::file_size(o.output);
          last_checkpoint = progress.elapsed_s;
        }
        if (o.progress) o.progress(progress);
      } catch (...) {
        writer_error = std::current_exception();
        writer_failed = true;
      }
    }
  });

  // Records of the other ranks join the same queue.
  std::thread receiver;
  if (net && ranks > 1) {
    receiver = std::thread([&] {
      std::string bytes;
      while (net->ReceiveRecord(bytes)) queue.push(bytes);
    });
  }
  bool interrupted = false;
  RunShare(spec, o, base, layout, rows, local, shared, threads, writer_failed,
           [&](std::string bytes) { queue.push(std::move(bytes)); });
  if (receiver.joinable()) receiver.join();
  queue.push(std::nullopt);
  writer.join();
  try {
    if (writer_error) std::rethrow_exception(writer_error);
    Checkpoint(o.output, journal.path(), journal_identity);
  } catch (const std::exception& e) {
    // The journal holds every variant finished since the last checkpoint: nothing is lost.
    const std::string keep = std::string(e.what()) + "\nthe journal " + journal.path() +
                             " keeps every finished variant: run the same command again to "
                             "resume" +
                             (dynamic_cast<const DiskFullError*>(&e) ? " once space is freed" : "");
    if (dynamic_cast<const DiskFullError*>(&e)) throw DiskFullError(keep);
    throw std::runtime_error(keep);
  }
  interrupted = progress.done < progress.total;
  journal.Clear();
  fs::remove(journal.path());
  progress.elapsed_s = seconds();
  return {progress, interrupted};
}

void MergeSweepFiles(const std::vector<std::string>& inputs, const std::string& output) {
  if (inputs.empty()) throw ConfigError("genu merge: no input files");
  std::vector<SweepContents> shards;
  for (size_t s = 0; s < inputs.size(); ++s) {
    const std::string& in = inputs[s];
    if (!IsSweepFile(in)) throw ConfigError(in + ": not a genu sweep file");
    shards.push_back(ReadSweepFile(in));  // the header, to write the merged file's
    if (shards.back().header.identity != shards.front().header.identity) {
      throw ConfigError(in + ": belongs to another sweep than " + inputs.front() + " (identity " +
                        shards.back().header.identity + " vs " + shards.front().header.identity +
                        ")");
    }
    if (shards.back().status_code.size() != shards.front().status_code.size()) {
      throw ConfigError(in + ": holds " + std::to_string(shards.back().status_code.size()) +
                        " variants, but " + inputs.front() + " holds " +
                        std::to_string(shards.front().status_code.size()));
    }
    for (size_t t = 0; t < s; ++t) {
      std::error_code ec;
      const bool same_file = fs::equivalent(inputs[t], in, ec);
      if (same_file || shards[t].header.shard == shards[s].header.shard) {
        throw ConfigError(in + ": " +
                          (same_file
                               ? "the same file as " + inputs[t]
                               : "shard " + shards[s].header.shard + ", as " + inputs[t] + " is") +
                          ": give each shard once");
      }
    }
  }
  if (fs::exists(output) && !IsSweepFile(output)) {
    throw ConfigError(output + ": exists and is not a genu sweep file (choose another output)");
  }
  SweepHeader h = shards.front().header;
  h.shard = "0/1";
  const OutputLock lock(output);
  std::uint64_t merged = 0;
  WriteDurably(
      output,
      [&](const std::string& tmp) {
        CreateSweepFile(tmp, h);
        std::vector<bool> taken(h.factors.size(), false);
        merged = 0;
        BatchedWriter out(tmp);
        for (size_t s = 0; s < shards.size(); ++s) {
          for (size_t i = 0; i < taken.size(); ++i) {
            if (shards[s].status_code[i] == kVariantPending || taken[i]) continue;
            taken[i] = true;
            ++merged;
            out.Add(ReadVariantRecord(inputs[s], i));
          }
        }
        out.Flush();
      },
      [&](const std::string& tmp) {
        const SweepState back = ReadSweepState(tmp);
        const auto finished = static_cast<std::uint64_t>(
            back.status_code.size() -
            std::count(back.status_code.begin(), back.status_code.end(), kVariantPending));
        if (finished != merged) {
          throw std::runtime_error(tmp + ": reads back with " + std::to_string(finished) +
                                   " finished variants, not " + std::to_string(merged));
        }
      });
}

}  // namespace genu
