#include "memtube/geometry.hpp"

#include "kernels/geometry_sweep.hpp"
#include "memtube/backends.hpp"

namespace memtube {

template <class ExecutionSpace>
void compute_geometry(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch) {
  const int items = batch.replica_count * batch.vertex_count;
  Kokkos::parallel_for("memtube::vertex_geometry", Kokkos::RangePolicy<ExecutionSpace>(exec, 0, items),
                       GeometrySweep<ReplicaBatch<ExecutionSpace>>{batch});
  sum_replica_energies(exec, batch);
}

template <class ExecutionSpace>
void sum_replica_energies(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch) {
  Kokkos::parallel_for("memtube::replica_energy",
                       Kokkos::RangePolicy<ExecutionSpace>(exec, 0, batch.replica_count),
                       ReplicaEnergySum<ReplicaBatch<ExecutionSpace>>{batch});
}

template <class ExecutionSpace>
typename ReplicaBatch<ExecutionSpace>::template View<Real**> compute_cotangent_mean_curvature(
    const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch) {
  using OutputView = typename ReplicaBatch<ExecutionSpace>::template View<Real**>;
  OutputView out(Kokkos::view_alloc(exec, "memtube::cotangent_mean_curvature"), batch.replica_count,
                 batch.vertex_count);
  const int items = batch.replica_count * batch.vertex_count;
  Kokkos::parallel_for("memtube::cotangent_curvature", Kokkos::RangePolicy<ExecutionSpace>(exec, 0, items),
                       CotangentCurvatureSweep<ReplicaBatch<ExecutionSpace>, OutputView>{batch, out});
  return out;
}

#define MEMTUBE_INSTANTIATE_GEOMETRY(SPACE)                                                 \
  template void compute_geometry(const SPACE&, const ReplicaBatch<SPACE>&);                 \
  template void sum_replica_energies(const SPACE&, const ReplicaBatch<SPACE>&);             \
  template ReplicaBatch<SPACE>::View<Real**> compute_cotangent_mean_curvature(const SPACE&, \
                                                                              const ReplicaBatch<SPACE>&);
MEMTUBE_INSTANTIATE(MEMTUBE_INSTANTIATE_GEOMETRY)

}  // namespace memtube
