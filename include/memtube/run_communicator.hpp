#pragma once
// How the ranks of one run talk (docs/mpi.md): byte messages between the host orchestrations of
// MPI ranks, or nothing at all in one process. The run driver uses it at step boundaries only
// (agreement on stops and errors, checkpoints, snapshots, the pilot); kernels never see it.
// Pure C++; the MPI implementation lives in host/mpi/ and exists only in builds with MPI.
#include <memory>
#include <vector>

namespace memtube {

using Bytes = std::vector<unsigned char>;

class RunCommunicator {
 public:
  virtual ~RunCommunicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Every rank's bytes on rank 0, in rank order (the other ranks get an empty list).
  virtual std::vector<Bytes> gather(const Bytes& bytes) = 0;
  // Rank 0's `parts[k]` on rank k (`parts` is read on rank 0 only).
  virtual Bytes scatter(const std::vector<Bytes>& parts) = 0;
  // Every rank's bytes on every rank, in rank order.
  virtual std::vector<Bytes> all_gather(const Bytes& bytes) = 0;
};

// One process: rank 0 of 1.
std::unique_ptr<RunCommunicator> single_process_communicator();

}  // namespace memtube
