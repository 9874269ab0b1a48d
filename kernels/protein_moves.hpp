#pragma once
// Moves that change the protein field everywhere (METHOD.md section 4), run serially per replica:
// displacements of field-hosting vertices (the field moves with its host) and Kawasaki exchanges
// of a field across a link. The field is an exact sum unless a cutoff is set, so every vertex's
// energy enters dE; trial fields and energies go to scratch arrays and are copied on acceptance.
#include "vertex_move.hpp"

namespace memtube {

// dE of moving a field from `from` (its position) to `to_position`: every vertex's field changes
// by g(|w - to|) - g(|w - from|); geometry unchanged except where `local_*` overrides it (the
// displaced host and its ring, for host moves). Writes trial fields/energies to the scratch views.
template <class Batch, class Scratch>
KOKKOS_INLINE_FUNCTION Real field_move_energy_change(const Batch& batch, const Scratch& trial_field,
                                                     const Scratch& trial_energy, const PeriodicBox& box,
                                                     int replica, const Vec3& from_position,
                                                     const Vec3& to_position) {
  const FieldShape shape = field_shape_of(batch, replica);
  const BendingParameters bending = bending_of(batch, replica);
  Real change = 0;
  for (int w = 0; w < batch.vertex_count; ++w) {
    const Vec3 r = vertex_position(batch, replica, w);
    const Real h0 = batch.spontaneous_curvature(replica, w) +
                    field_contribution(shape, norm_squared(box.minimum_image(r - to_position))) -
                    field_contribution(shape, norm_squared(box.minimum_image(r - from_position)));
    const Real curvature_sum =
        batch.principal_curvatures(replica, w, 0) + batch.principal_curvatures(replica, w, 1);
    const Real energy = vertex_energy(bending, curvature_sum, h0, batch.vertex_area(replica, w));
    trial_field(replica, w) = h0;
    trial_energy(replica, w) = energy;
    change += energy - batch.vertex_energy(replica, w);
  }
  return change;
}

// Host-vertex displacement: the field moves with the vertex. Corrects the scratch values of the
// vertex (its field is recomputed at the trial position, self term C0 included) and its ring
// (new geometry). Returns dE for the whole replica.
template <class Batch, class Scratch>
KOKKOS_INLINE_FUNCTION Real host_move_energy_change(const Batch& batch, const Scratch& trial_field,
                                                    const Scratch& trial_energy, const PeriodicBox& box,
                                                    int replica, int vertex, const Vec3& trial,
                                                    const VertexMoveTrial& t) {
  const Vec3 old_position = vertex_position(batch, replica, vertex);
  Real change = field_move_energy_change(batch, trial_field, trial_energy, box, replica, old_position, trial);
  const BendingParameters bending = bending_of(batch, replica);
  // Replace the field-only estimates of the local set by the values with the new geometry.
  change -= trial_energy(replica, vertex) - batch.vertex_energy(replica, vertex);
  const Real centre_field = trial_field_at(batch, box, replica, trial, vertex, trial);
  trial_field(replica, vertex) = centre_field;
  trial_energy(replica, vertex) =
      vertex_energy(bending, t.centre.curvature_sum(), centre_field, t.centre.area);
  change += trial_energy(replica, vertex) - batch.vertex_energy(replica, vertex);
  for (int k = 0; k < t.degree; ++k) {
    const int u = t.ring[k];
    change -= trial_energy(replica, u) - batch.vertex_energy(replica, u);
    trial_energy(replica, u) = vertex_energy(bending, t.neighbours[k].curvature_sum(),
                                             trial_field(replica, u), t.neighbours[k].area);
    change += trial_energy(replica, u) - batch.vertex_energy(replica, u);
  }
  return change;
}

// Copies the scratch fields and energies of every vertex into the caches.
template <class Batch, class Scratch>
KOKKOS_INLINE_FUNCTION void commit_field_change(const Batch& batch, const Scratch& trial_field,
                                                const Scratch& trial_energy, int replica) {
  for (int w = 0; w < batch.vertex_count; ++w) {
    batch.spontaneous_curvature(replica, w) = trial_field(replica, w);
    batch.vertex_energy(replica, w) = trial_energy(replica, w);
  }
}

// Host move accepted: position, bucket, geometry of the local set, then all fields and energies.
template <class Batch, class Grid, class Scratch>
KOKKOS_INLINE_FUNCTION void commit_host_move(const Batch& batch, const Grid& grid, const Scratch& trial_field,
                                             const Scratch& trial_energy, int replica, int vertex,
                                             const Vec3& trial, const VertexMoveTrial& t) {
  Real neighbour_energies[kMaxDegree];
  for (int k = 0; k < t.degree; ++k) neighbour_energies[k] = trial_energy(replica, t.ring[k]);
  commit_vertex_move(batch, grid, replica, vertex, trial, t, trial_field(replica, vertex),
                     trial_energy(replica, vertex), neighbour_energies);
  commit_field_change(batch, trial_field, trial_energy, replica);
}

}  // namespace memtube
