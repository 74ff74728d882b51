// `genu sweep SPEC.toml -o OUT.h5 [--threads N] [--shard I/N]` and
// `genu merge SHARD.h5 ... -o OUT.h5`: design-space sweeps (docs/sweep.md).
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/run_config.h"
#include "sweep/runner.h"
#ifdef GENU_WITH_MPI
#include "sweep/mpi_transport.h"
#endif

namespace genu::cli {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void OnStopSignal(int) {
  g_stop = true;
  // A second signal ends the process at once; the file and journal are still consistent.
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

struct SweepOptionsCli {
  std::string spec, output = "genu_sweep.h5", shard = "0/1";
  int threads = 0;
  bool quiet = false;
};

void PrintProgress(const SweepProgress& p, bool tty, double& last_line_s) {
  const double eta = p.rate_per_s > 0 ? static_cast<double>(p.total - p.done) / p.rate_per_s : 0.0;
  if (tty) {
    const int width = 30;
    const int filled = p.total ? static_cast<int>(width * p.done / p.total) : width;
    std::fprintf(stderr, "\r  [%-*s] %llu/%llu  %.2f variants/s  ETA %.0f s  failures %llu ", width,
                 std::string(filled, '#').c_str(), (unsigned long long)p.done,
                 (unsigned long long)p.total, p.rate_per_s, eta, (unsigned long long)p.failed);
    std::fflush(stderr);
  } else if (p.elapsed_s - last_line_s >= 10.0 || p.done == p.total) {
    last_line_s = p.elapsed_s;
    std::fprintf(stderr, "genu sweep: %llu/%llu done, %.2f variants/s, ETA %.0f s, %llu failed\n",
                 (unsigned long long)p.done, (unsigned long long)p.total, p.rate_per_s, eta,
                 (unsigned long long)p.failed);
  }
}

int RunSweepCommand(const SweepOptionsCli& c) {
  SweepOptions o;
  o.output = c.output;
  o.threads = c.threads;
  if (std::sscanf(c.shard.c_str(), "%d/%d", &o.shard_index, &o.shard_count) != 2) {
    std::cerr << "genu sweep: bad input: --shard " << c.shard << ": expected I/N, e.g. 0/4\n";
    return kExitBadInput;
  }
#ifdef GENU_WITH_MPI
  // Under mpirun: rank 0 writes the file, every rank runs its share (docs/sweep.md).
  std::unique_ptr<MpiSession> mpi;
  if (LaunchedByMpi()) {
    mpi = std::make_unique<MpiSession>(nullptr, nullptr);
    o.transport = &mpi->transport();
  }
#endif
  const bool root = !o.transport || o.transport->rank() == 0;
  const bool quiet = c.quiet || !root;
  const bool tty = isatty(fileno(stderr)) && !quiet;
  double last_line = -1e9;
  if (!quiet) o.progress = [&](const SweepProgress& p) { PrintProgress(p, tty, last_line); };
  o.stop = &g_stop;
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
  SweepSummary s;
  try {
    s = RunSweep(LoadSweepSpec(c.spec), o);
  } catch (const ConfigError& e) {
    PrintBadInput("sweep", e);
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "genu sweep: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (tty) std::fprintf(stderr, "\n");
  if (!root) return s.interrupted ? kExitInterrupted : kExitOk;
  const SweepProgress& p = s.progress;
  std::cout << "genu sweep: " << p.done << "/" << p.total << " variants in " << c.output << " ("
            << p.resumed << " from an earlier run, " << p.failed << " failed; " << p.elapsed_s
            << " s)\n";
  if (s.interrupted) {
    std::cout << "genu sweep: interrupted; run the same command again to resume\n";
    return kExitInterrupted;
  }
  return kExitOk;
}

}  // namespace

void RegisterSweep(CLI::App& app) {
  auto o = std::make_shared<SweepOptionsCli>();
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "Run every variant of a sweep specification in parallel into one HDF5 file; a failing "
      "variant is recorded with its reason and the sweep goes on; running the same command "
      "again resumes an interrupted or killed sweep (docs/sweep.md)");
  sweep
      ->add_option("spec", o->spec,
                   "Sweep specification (TOML), or the name of an embedded one, e.g. "
                   "data/sweeps/pcr_placement.toml")
      ->required();
  sweep->add_option("-o,--output", o->output, "Result file (default genu_sweep.h5)");
  sweep->add_option("--threads", o->threads, "Worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  sweep->add_option("--shard", o->shard,
                    "Run only the I-th of N interleaved slices (variants with index % N == I), "
                    "e.g. for a job array; join the shard files with genu merge");
  sweep->add_flag("-q,--quiet", o->quiet, "No progress display");
  sweep->footer(
      "Examples:\n"
      "  genu sweep data/sweeps/pcr_placement.toml -o placement.h5\n"
      "  genu sweep my_sweep.toml --shard 0/4 -o part0.h5   (then genu merge part*.h5 -o all.h5)\n"
      "  mpirun -n 4 genu sweep my_sweep.toml -o all.h5     (ranks share the variants)\n"
      "Exit codes: 0 every variant finished (failures are recorded), 2 bad input, 130 "
      "interrupted (resumable).");
  sweep->callback([o] { SetExitCode(RunSweepCommand(*o)); });

  auto inputs = std::make_shared<std::vector<std::string>>();
  auto output = std::make_shared<std::string>();
  CLI::App* merge = app.add_subcommand(
      "merge", "Join the shard files of one sweep (genu sweep --shard I/N) into one file");
  merge->add_option("inputs", *inputs, "Shard files")->required();
  merge->add_option("-o,--output", *output, "Merged result file")->required();
  merge->callback([inputs, output] {
    try {
      MergeSweepFiles(*inputs, *output);
    } catch (const std::exception& e) {
      PrintBadInput("merge", e);
      SetExitCode(kExitBadInput);
      return;
    }
    std::cout << "genu merge: " << inputs->size() << " files into " << *output << "\n";
    SetExitCode(kExitOk);
  });
}

}  // namespace genu::cli
