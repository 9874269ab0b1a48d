#pragma once
// Geometry of one vertex for a trial configuration: an explicit ring (for flips) and at most one
// vertex displaced to a trial position (for vertex moves), without writing anything.
#include "helfrich_energy.hpp"
#include "protein_field.hpp"
#include "ring_access.hpp"
#include "vertex_geometry.hpp"

namespace memtube {

// Position of `vertex` with `moved` displaced to `moved_position` (moved = -1: nothing moved).
template <class Batch>
KOKKOS_INLINE_FUNCTION Vec3 trial_position(const Batch& batch, int replica, int vertex, int moved,
                                           const Vec3& moved_position) {
  return vertex == moved ? moved_position : vertex_position(batch, replica, vertex);
}

template <class Batch>
KOKKOS_INLINE_FUNCTION VertexGeometry trial_geometry(const Batch& batch, const PeriodicBox& box, int replica,
                                                     int vertex, const int* ring, int degree, int moved,
                                                     const Vec3& moved_position) {
  const Vec3 centre = trial_position(batch, replica, vertex, moved, moved_position);
  Vec3 ring_vectors[kMaxDegree];
  for (int k = 0; k < degree; ++k) {
    ring_vectors[k] =
        box.minimum_image(trial_position(batch, replica, ring[k], moved, moved_position) - centre);
  }
  return shape_operator_geometry(ring_vectors, degree);
}

// Current ring of a vertex into a local array; returns the degree.
template <class Batch>
KOKKOS_INLINE_FUNCTION int load_ring(const Batch& batch, int replica, int vertex, int (&ring)[kMaxDegree]) {
  const int degree = batch.degree(replica, vertex);
  for (int k = 0; k < degree; ++k) ring[k] = batch.neighbors(replica, vertex, k);
  return degree;
}

template <class Batch>
KOKKOS_INLINE_FUNCTION BendingParameters bending_of(const Batch& batch, int replica) {
  return {batch.kappa(replica), batch.sigma_bare(replica)};
}

template <class Batch>
KOKKOS_INLINE_FUNCTION FieldShape field_shape_of(const Batch& batch, int replica) {
  const Real cutoff = batch.field_cutoff(replica);
  return {batch.c0(replica), batch.epsilon2(replica), cutoff * cutoff};
}

// Stores a vertex's geometry, field and energy in the batch caches.
template <class Batch>
KOKKOS_INLINE_FUNCTION void store_vertex(const Batch& batch, int replica, int vertex, const VertexGeometry& g,
                                         Real h0, Real energy) {
  batch.vertex_area(replica, vertex) = g.area;
  batch.vertex_normal(replica, vertex, 0) = g.normal.x;
  batch.vertex_normal(replica, vertex, 1) = g.normal.y;
  batch.vertex_normal(replica, vertex, 2) = g.normal.z;
  batch.principal_curvatures(replica, vertex, 0) = g.c1;
  batch.principal_curvatures(replica, vertex, 1) = g.c2;
  batch.mean_curvature(replica, vertex) = g.mean_curvature();
  batch.spontaneous_curvature(replica, vertex) = h0;
  batch.vertex_energy(replica, vertex) = energy;
}

}  // namespace memtube
