#include "sweep/mpi_transport.h"

#include <mpi.h>

#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>

namespace genu {
namespace {

constexpr int kTagRecord = 1, kTagDone = 2;

class MpiTransport : public SweepTransport {
 public:
  MpiTransport() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks_);
  }
  int rank() const override { return rank_; }
  int ranks() const override { return ranks_; }

  void BroadcastPending(std::vector<std::uint64_t>& pending) override {
    unsigned long long n = pending.size();
    MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
    pending.resize(n);
    if (n) MPI_Bcast(pending.data(), static_cast<int>(n), MPI_UINT64_T, 0, MPI_COMM_WORLD);
  }

  void SendRecord(const std::string& bytes) override {
    std::lock_guard<std::mutex> lock(mutex_);
    MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, kTagRecord, MPI_COMM_WORLD);
  }

  void SendDone() override {
    std::lock_guard<std::mutex> lock(mutex_);
    MPI_Send(nullptr, 0, MPI_BYTE, 0, kTagDone, MPI_COMM_WORLD);
  }

  bool ReceiveRecord(std::string& bytes) override {
    while (done_ < ranks_ - 1) {
      MPI_Status status;
      MPI_Probe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
      int count = 0;
      MPI_Get_count(&status, MPI_BYTE, &count);
      bytes.resize(count);
      MPI_Recv(bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      if (status.MPI_TAG == kTagDone) {
        ++done_;
        continue;
      }
      return true;
    }
    return false;
  }

 private:
  int rank_ = 0, ranks_ = 1, done_ = 0;
  std::mutex mutex_;
};

}  // namespace

bool LaunchedByMpi() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* v = std::getenv(var)) return std::atoi(v) > 1;
  }
  return false;
}

MpiSession::MpiSession(int* argc, char*** argv) {
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_MULTIPLE, &provided);
  if (provided < MPI_THREAD_MULTIPLE) {
    MPI_Finalize();
    throw std::runtime_error("MPI: the library does not provide MPI_THREAD_MULTIPLE");
  }
  transport_ = std::make_unique<MpiTransport>();
}

MpiSession::~MpiSession() {
  transport_.reset();
  MPI_Finalize();
}

SweepTransport& MpiSession::transport() { return *transport_; }

}  // namespace genu
