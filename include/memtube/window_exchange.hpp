#pragma once
// Hamiltonian replica exchange between the windows of a staged insertion: the replicas of one
// ladder carry test fields of couplings lambda_0 < ... < lambda_{K-1}; an exchange event proposes
// to swap the couplings of the replicas holding neighbouring windows (k, k+1) for every k of one
// parity (even events: k even), accepted with min(1, exp(-D)),
// D = u_{k+1}(x_i) + u_k(x_j) - u_k(x_i) - u_{k+1}(x_j), u_lambda(x) = lambda^2 a(x) - 2 lambda b(x)
// (the rest of the energy does not depend on lambda). Random numbers from Philox keyed by (seed,
// ladder, event, pair), so runs are reproducible on any thread count and on resume.
#include <cstdint>
#include <vector>

#include "memtube/replica_batch.hpp"

namespace memtube {

struct WindowLadder {
  std::vector<double> lambdas;                  // K couplings, increasing
  std::vector<int> replica_of_window;           // batch replica holding window k
  std::vector<std::int64_t> attempts, accepts;  // per neighbour pair (K - 1)
  // Round trips: a replica that has been at window K-1 counts one on reaching window 0 again.
  std::vector<int> last_end;  // per window slot's replica (indexed by replica position in the ladder)
  std::vector<int> members;   // the ladder's replicas (fixed order)
  std::vector<std::int64_t> round_trips;  // per member
  std::uint32_t key = 0;                  // distinguishes ladders in the random numbers

  WindowLadder() = default;
  WindowLadder(std::vector<double> couplings, std::vector<int> replicas, std::uint32_t ladder_key);
  double acceptance(int pair) const {
    return attempts[pair] > 0 ? double(accepts[pair]) / attempts[pair] : 0.0;
  }
};

// One exchange event on every ladder: couplings swapped in the batch (test-field strengths) and
// the caches recomputed. The batch's test fields must carry the ladders' couplings.
template <class ExecutionSpace>
void exchange_windows(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                      std::vector<WindowLadder>& ladders, std::uint64_t seed, std::int64_t event);

// Sets every ladder replica's test-field coupling to its window's lambda (after the ladder's
// couplings changed, e.g. by a pilot) and recomputes the caches.
template <class ExecutionSpace>
void apply_window_couplings(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                            const std::vector<WindowLadder>& ladders);

}  // namespace memtube
