#pragma once
// Reading a vertex, its ring and its box out of a ReplicaBatch inside a kernel.
#include "memtube/replica_batch.hpp"
#include "periodic_box.hpp"

namespace memtube {

template <class Batch>
KOKKOS_INLINE_FUNCTION Vec3 vertex_position(const Batch& batch, int replica, int vertex) {
  return {batch.positions(replica, vertex, 0), batch.positions(replica, vertex, 1),
          batch.positions(replica, vertex, 2)};
}

template <class Batch>
KOKKOS_INLINE_FUNCTION PeriodicBox replica_box(const Batch& batch, int replica) {
  return {batch.box_length(replica, 0), batch.box_length(replica, 1), batch.box_periodic(replica, 0) != 0,
          batch.box_periodic(replica, 1) != 0};
}

// Fills ring_vectors[k] = r_{n_k} - r_centre (minimum image) and returns the degree.
template <class Batch>
KOKKOS_INLINE_FUNCTION int load_ring_vectors(const Batch& batch, const PeriodicBox& box, int replica,
                                             int vertex, const Vec3& centre,
                                             Vec3 (&ring_vectors)[kMaxDegree]) {
  const int degree = batch.degree(replica, vertex);
  for (int k = 0; k < degree; ++k) {
    const int neighbour = batch.neighbors(replica, vertex, k);
    ring_vectors[k] = box.minimum_image(vertex_position(batch, replica, neighbour) - centre);
  }
  return degree;
}

}  // namespace memtube
