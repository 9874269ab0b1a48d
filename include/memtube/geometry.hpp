#pragma once
// Host algorithms over the discrete geometry of a batch. Every call takes the execution-space
// instance it runs on and returns without fencing it.
#include "memtube/replica_batch.hpp"

namespace memtube {

// Recomputes vertex_area, vertex_normal, principal_curvatures, mean_curvature,
// spontaneous_curvature, vertex_energy and total_energy of every replica
// (kernels memtube::vertex_geometry and memtube::replica_energy).
template <class ExecutionSpace>
void compute_geometry(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch);

// total_energy(r) = sum of the cached vertex_energy of replica r, in vertex order
// (kernel memtube::replica_energy).
template <class ExecutionSpace>
void sum_replica_energies(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch);

// Cotangent-Laplacian mean curvature (R, N) as an independent cross-check
// (kernel memtube::cotangent_curvature).
template <class ExecutionSpace>
typename ReplicaBatch<ExecutionSpace>::template View<Real**> compute_cotangent_mean_curvature(
    const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch);

}  // namespace memtube
