#pragma once
// Staged (alchemical) insertion of a test field: per replica with a test field the couplings
// (a, b) that give its energy at every lambda, E(lambda) = E_others + lambda^2 a - 2 lambda b
// (kernel memtube::test_field_couplings). Returns host copies.
#include <vector>

#include "memtube/replica_batch.hpp"
#include "memtube/window_energy.hpp"

namespace memtube {

struct TestFieldSample {
  std::vector<Real> a, b;              // (R); NaN for replicas without a test field
  std::vector<Real> host_curvature;    // (R) H at the test field's host (geometry only)
  std::vector<Real> tubular_fraction;  // (R) share of the vertices with H >= curvature_cut
};

template <class ExecutionSpace>
TestFieldSample test_field_sample(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                                  Real curvature_cut = 0.5);

}  // namespace memtube
