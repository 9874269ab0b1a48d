#pragma once
// The ranks of one run and their error protocol (docs/mpi.md). Work a rank does alone goes
// through attempt(): an error it throws waits, with the rank's later local work skipped, until
// the next agree(), where every rank learns it and throws. So no rank ever waits in a collective
// step for one that has already left. In one process both are plain calls.
#include <exception>
#include <string>
#include <utility>

#include "memtube/run_communicator.hpp"

namespace memtube {

class RankGroup {
 public:
  explicit RankGroup(RunCommunicator& communicator) : comm_(communicator) {}

  int rank() const { return comm_.rank(); }
  int size() const { return comm_.size(); }
  bool root() const { return comm_.rank() == 0; }
  bool alone() const { return comm_.size() == 1; }
  RunCommunicator& communicator() { return comm_; }

  template <class F>
  void attempt(F&& work) {
    if (alone()) {
      work();
      return;
    }
    if (pending_) return;
    try {
      work();
    } catch (...) {
      pending_ = std::current_exception();
    }
  }

  // Every rank's stop request and pending error: throws the first failing rank's error on every
  // rank (its own exception on that rank); returns whether any rank asked to stop.
  bool agree(bool stop_wanted = false);

  // The sum over ranks of a count each rank holds (in rank order).
  int sum(int mine);

 private:
  RunCommunicator& comm_;
  std::exception_ptr pending_;  // a local error not yet agreed on
};

}  // namespace memtube
