#pragma once
// Moves that change the protein field everywhere (METHOD.md section 4), run serially per replica:
// displacements of field-hosting vertices (the field moves with its host) and Kawasaki exchanges
// of a field across a link. The field is an exact sum unless a cutoff is set, so every vertex's
// energy enters dE. The cached per-field contributions give the old field of the moving protein
// without recomputation; trial values go to scratch arrays and are copied on acceptance.
#include "vertex_move.hpp"

namespace memtube {

// Scratch of the serial field moves, (R, N) each.
template <class View>
struct FieldMoveScratch {
  View field, energy, contribution;
};

// dE of moving field `protein` so that it is centred at `to_position`: every vertex's field
// changes by g(|w - to|) - (its cached contribution); geometry unchanged. Fills the scratch.
template <class Batch, class View>
KOKKOS_INLINE_FUNCTION Real field_move_energy_change(const Batch& batch,
                                                     const FieldMoveScratch<View>& scratch,
                                                     const PeriodicBox& box, int replica, int protein,
                                                     const Vec3& to_position) {
  const FieldShape shape = field_shape_of(batch, replica);
  const BendingParameters bending = bending_of(batch, replica);
  Real change = 0;
  for (int w = 0; w < batch.vertex_count; ++w) {
    const Vec3 r = vertex_position(batch, replica, w);
    const Real moved = field_contribution(shape, norm_squared(box.minimum_image(r - to_position)));
    const Real h0 =
        batch.spontaneous_curvature(replica, w) + moved - batch.field_contributions(replica, protein, w);
    const Real curvature_sum =
        batch.principal_curvatures(replica, w, 0) + batch.principal_curvatures(replica, w, 1);
    const Real energy = vertex_energy(bending, curvature_sum, h0, batch.vertex_area(replica, w));
    scratch.contribution(replica, w) = moved;
    scratch.field(replica, w) = h0;
    scratch.energy(replica, w) = energy;
    change += energy - batch.vertex_energy(replica, w);
  }
  return change;
}

// Host-vertex displacement: the field moves with the vertex. Corrects the scratch values of the
// vertex (its field is recomputed at the trial position, self term C0 included) and its ring
// (new geometry). Returns dE for the whole replica.
template <class Batch, class View>
KOKKOS_INLINE_FUNCTION Real host_move_energy_change(const Batch& batch, const FieldMoveScratch<View>& scratch,
                                                    const PeriodicBox& box, int replica, int vertex,
                                                    const Vec3& trial, const VertexMoveTrial& t) {
  const int protein = batch.vertex_protein(replica, vertex);
  Real change = field_move_energy_change(batch, scratch, box, replica, protein, trial);
  const BendingParameters bending = bending_of(batch, replica);
  // Replace the field-only estimates of the local set by the values with the new geometry.
  change -= scratch.energy(replica, vertex) - batch.vertex_energy(replica, vertex);
  const Real centre_field = trial_field_at(batch, box, replica, trial, vertex, trial);
  scratch.field(replica, vertex) = centre_field;
  scratch.energy(replica, vertex) =
      vertex_energy(bending, t.centre.curvature_sum(), centre_field, t.centre.area);
  change += scratch.energy(replica, vertex) - batch.vertex_energy(replica, vertex);
  for (int k = 0; k < t.degree; ++k) {
    const int u = t.ring[k];
    change -= scratch.energy(replica, u) - batch.vertex_energy(replica, u);
    scratch.energy(replica, u) = vertex_energy(bending, t.neighbours[k].curvature_sum(),
                                               scratch.field(replica, u), t.neighbours[k].area);
    change += scratch.energy(replica, u) - batch.vertex_energy(replica, u);
  }
  return change;
}

// Copies the scratch fields, energies and the moved protein's contributions into the caches.
template <class Batch, class View>
KOKKOS_INLINE_FUNCTION void commit_field_change(const Batch& batch, const FieldMoveScratch<View>& scratch,
                                                int replica, int protein) {
  for (int w = 0; w < batch.vertex_count; ++w) {
    batch.spontaneous_curvature(replica, w) = scratch.field(replica, w);
    batch.vertex_energy(replica, w) = scratch.energy(replica, w);
    batch.field_contributions(replica, protein, w) = scratch.contribution(replica, w);
  }
}

// Contributions of every field at `vertex` after it moved (its own H0 is already stored).
template <class Batch>
KOKKOS_INLINE_FUNCTION void refresh_contributions_at(const Batch& batch, const PeriodicBox& box, int replica,
                                                     int vertex) {
  store_field_contributions(
      batch.field_contributions, replica, vertex, vertex_position(batch, replica, vertex),
      field_shape_of(batch, replica), box, batch.protein_count(replica),
      [&](int p) { return vertex_position(batch, replica, batch.protein_vertex(replica, p)); });
}

// Host move accepted: position, bucket, geometry of the local set, then all fields and energies.
template <class Batch, class Grid, class View>
KOKKOS_INLINE_FUNCTION void commit_host_move(const Batch& batch, const Grid& grid,
                                             const FieldMoveScratch<View>& scratch, const PeriodicBox& box,
                                             int replica, int vertex, const Vec3& trial,
                                             const VertexMoveTrial& t) {
  Real neighbour_energies[kMaxDegree];
  for (int k = 0; k < t.degree; ++k) neighbour_energies[k] = scratch.energy(replica, t.ring[k]);
  commit_vertex_move(batch, grid, replica, vertex, trial, t, scratch.field(replica, vertex),
                     scratch.energy(replica, vertex), neighbour_energies);
  commit_field_change(batch, scratch, replica, batch.vertex_protein(replica, vertex));
  refresh_contributions_at(batch, box, replica, vertex);
}

}  // namespace memtube
