#pragma once
// MPI for `memtube run` (docs/mpi.md): initialised when an MPI launcher (mpirun, srun) started the
// process, so a plain `memtube run` stays a single process even in an MPI build. Pure C++; without
// MPI in the build a launch with several ranks is refused.
#include <memory>
#include <string>

#include "memtube/run_communicator.hpp"

namespace memtube {

class MpiSession {
 public:
  // Throws std::runtime_error when the process was launched as one of several ranks by a build
  // without MPI (every rank would run the whole sweep into the same file).
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  bool active() const { return size_ > 1 || initialised_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  int local_rank() const { return local_rank_; }  // among the ranks of this node
  int local_size() const { return local_size_; }  // ranks on this node
  // The ranks of MPI_COMM_WORLD (a single-process communicator when not active).
  RunCommunicator& communicator() { return *communicator_; }
  // Ends every rank with `code` (MPI_Abort), for errors that leave the ranks out of step.
  [[noreturn]] void abort(int code);

 private:
  bool initialised_ = false;
  int rank_ = 0, size_ = 1, local_rank_ = 0, local_size_ = 1;
  std::unique_ptr<RunCommunicator> communicator_;
};

// Whether an MPI launcher started this process (Open MPI, MPICH/Hydra or PMIx/Slurm variables),
// and how many ranks it started (1 when it does not say).
bool launched_by_mpi();
int launcher_rank_count();

// Whether this build has MPI.
bool mpi_enabled();

}  // namespace memtube
