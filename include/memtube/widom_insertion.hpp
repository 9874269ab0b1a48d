#pragma once
// Batched Widom insertions on a replica batch (kernel memtube::widom). Returns host copies.
#include <cstdint>
#include <vector>

#include "memtube/replica_batch.hpp"

namespace memtube {

struct WidomSample {
  int replica_count = 0, insertions = 0;
  std::vector<int> sites, occupied;          // (R, insertions)
  std::vector<Real> energy, site_curvature;  // (R, insertions): dH and H at the site before insertion
};

// `insertions` distinct random sites per replica (keyed by seed, replica id, step and sample).
template <class ExecutionSpace>
WidomSample widom_sample(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                         std::uint64_t seed, std::int64_t step, int sample, int insertions);

template <class ExecutionSpace>
class Sampler;

// The same on a sampler's batch, through its field-column lists: with a field cutoff an insertion
// visits only the vertices of the columns within r_c of its site (O(r_c^2) instead of O(N)); the
// energies equal widom_sample's up to the order of the sum (bitwise without a cutoff).
template <class ExecutionSpace>
WidomSample widom_sample(const Sampler<ExecutionSpace>& sampler, std::uint64_t seed, std::int64_t step,
                         int sample, int insertions);

// dH of a test field at the given site of each replica (sites[r]), one insertion per replica.
template <class ExecutionSpace>
std::vector<Real> insertion_energies(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                                     const std::vector<int>& sites);

}  // namespace memtube
