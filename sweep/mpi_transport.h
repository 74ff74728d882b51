// The MPI transport of a distributed sweep (sweep/runner.h): `mpirun -n N genu sweep ...`.
// Built when CMake finds MPI (GENU_WITH_MPI). Records travel as the same checksummed byte
// strings the journal stores.
#pragma once

#include <memory>

#include "sweep/runner.h"

namespace genu {

// True when this process was started by an MPI launcher with more than one rank.
bool LaunchedByMpi();

// Initialises MPI (thread support MPI_THREAD_MULTIPLE) for the life of the object.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  SweepTransport& transport();

 private:
  std::unique_ptr<SweepTransport> transport_;
};

}  // namespace genu
