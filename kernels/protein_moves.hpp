#pragma once
// Moves that change the protein field (docs/method.md section 4), run serially per replica:
// displacements of field-hosting vertices (the field moves with its host) and Kawasaki exchanges
// of a field across a link. Only vertices within the field's reach of the host can change, so a
// move visits the field columns near the host (all vertices for exact sums). The cached
// per-field contributions give the old field of the moving protein without recomputation; trial
// values go to scratch arrays, with the list of visited vertices, and are copied on acceptance.
#include "field_columns.hpp"
#include "vertex_move.hpp"

namespace memtube {

// Scratch of the serial field moves, (R, N) each.
template <class RealView, class IntView>
struct FieldMoveScratch {
  RealView field, energy, contribution;
  IntView visited;  // vertices whose scratch values are set, in visiting order
};

struct FieldMoveChange {
  Real energy_change;  // dE of the whole replica
  int visited;         // entries of scratch.visited
};

// Range of a field: its cutoff, or unbounded for exact sums.
template <class Batch>
KOKKOS_INLINE_FUNCTION Real field_reach(const Batch& batch, int replica) {
  const Real cutoff = batch.field_cutoff(replica);
  return cutoff > 0 ? cutoff : Real(1e30);
}

KOKKOS_INLINE_FUNCTION Real xy_distance(const PeriodicBox& box, const Vec3& a, const Vec3& b) {
  const Vec3 d = box.minimum_image(a - b);
  return Kokkos::sqrt(d.x * d.x + d.y * d.y);
}

// Change of field `protein` at a vertex at r when its centre moves to `to_position`, and the new
// contribution. Zero exactly where both the old and the new contribution are cut off.
template <class Batch>
KOKKOS_INLINE_FUNCTION Real field_change_at(const Batch& batch, const FieldShape& shape,
                                            const PeriodicBox& box, int replica, int protein, int w,
                                            const Vec3& to_position, Real& moved) {
  moved = batch.protein_strength(replica, protein) *
          field_contribution(
              shape, norm_squared(box.minimum_image(vertex_position(batch, replica, w) - to_position)));
  return moved - batch.field_contributions(replica, protein, w);
}

// dE of moving field `protein` so that it is centred at `to_position`; geometry unchanged.
// Visits the columns within `radius` of the current host or of `to_position`, which must cover
// every vertex within the reach of either centre; vertices whose field changes get scratch values
// and a place in scratch.visited (the others keep field and energy bit for bit).
template <class Batch, class RealView, class IntView, class Columns>
KOKKOS_INLINE_FUNCTION FieldMoveChange field_move_energy_change(
    const Batch& batch, const FieldMoveScratch<RealView, IntView>& scratch, const Columns& columns,
    const PeriodicBox& box, int replica, int protein, const Vec3& to_position, Real radius) {
  const FieldShape shape = field_shape_of(batch, replica);
  const BendingParameters bending = bending_of(batch, replica);
  // Views of this replica: the loop runs over hundreds of vertices per move.
  const auto positions = Kokkos::subview(batch.positions, replica, Kokkos::ALL, Kokkos::ALL);
  const auto contributions = Kokkos::subview(batch.field_contributions, replica, protein, Kokkos::ALL);
  const auto fields = Kokkos::subview(batch.spontaneous_curvature, replica, Kokkos::ALL);
  const auto curvatures = Kokkos::subview(batch.principal_curvatures, replica, Kokkos::ALL, Kokkos::ALL);
  const auto areas = Kokkos::subview(batch.vertex_area, replica, Kokkos::ALL);
  const auto energies = Kokkos::subview(batch.vertex_energy, replica, Kokkos::ALL);
  const auto new_contributions = Kokkos::subview(scratch.contribution, replica, Kokkos::ALL);
  const auto new_fields = Kokkos::subview(scratch.field, replica, Kokkos::ALL);
  const auto new_energies = Kokkos::subview(scratch.energy, replica, Kokkos::ALL);
  const auto visited = Kokkos::subview(scratch.visited, replica, Kokkos::ALL);
  FieldMoveChange result{0, 0};
  const Real strength = batch.protein_strength(replica, protein);
  const Vec3 from_position = vertex_position(batch, replica, batch.protein_vertex(replica, protein));
  columns.for_each_near(from_position, to_position, radius, [&](int w) {
    const Vec3 d = box.minimum_image(Vec3{positions(w, 0), positions(w, 1), positions(w, 2)} - to_position);
    const Real moved = strength * field_contribution(shape, norm_squared(d));
    const Real change = moved - contributions(w);
    if (change == 0) return;
    const Real h0 = fields(w) + change;
    const Real energy = vertex_energy(bending, curvatures(w, 0) + curvatures(w, 1), h0, areas(w));
    new_contributions(w) = moved;
    new_fields(w) = h0;
    new_energies(w) = energy;
    visited(result.visited++) = w;
    result.energy_change += energy - energies(w);
  });
  return result;
}

// Host-vertex displacement: the field moves with the vertex. Then the local set (the vertex,
// whose field is recomputed at the trial position with the self term, and its ring) gets the
// energies of the new geometry, added to the visited list where the field loop left it out.
// `slack`: xy displacement of hosts since the columns were built.
template <class Batch, class RealView, class IntView, class Columns>
KOKKOS_INLINE_FUNCTION FieldMoveChange
host_move_energy_change(const Batch& batch, const FieldMoveScratch<RealView, IntView>& scratch,
                        const Columns& columns, const PeriodicBox& box, int replica, int vertex,
                        const Vec3& trial, const VertexMoveTrial& t, Real slack) {
  const int protein = batch.vertex_protein(replica, vertex);
  const Real radius = field_reach(batch, replica) + slack;
  FieldMoveChange result =
      field_move_energy_change(batch, scratch, columns, box, replica, protein, trial, radius);
  const FieldShape shape = field_shape_of(batch, replica);
  const BendingParameters bending = bending_of(batch, replica);
  for (int k = -1; k < t.degree; ++k) {
    const int x = k < 0 ? vertex : t.ring[k];
    Real moved;
    const Real field_change = field_change_at(batch, shape, box, replica, protein, x, trial, moved);
    if (field_change != 0) {
      result.energy_change -= scratch.energy(replica, x) - batch.vertex_energy(replica, x);
    } else {
      scratch.visited(replica, result.visited++) = x;
      scratch.contribution(replica, x) = moved;
      scratch.field(replica, x) = batch.spontaneous_curvature(replica, x);
    }
    const VertexGeometry& g = k < 0 ? t.centre : t.neighbours[k];
    if (k < 0) scratch.field(replica, x) = trial_field_at(batch, box, replica, trial, vertex, trial);
    scratch.energy(replica, x) = vertex_energy(bending, g.curvature_sum(), scratch.field(replica, x), g.area);
    result.energy_change += scratch.energy(replica, x) - batch.vertex_energy(replica, x);
  }
  return result;
}

// Copies the scratch fields, energies and the moved protein's contributions of the visited
// vertices into the caches (the others keep a zero contribution of this field).
template <class Batch, class RealView, class IntView>
KOKKOS_INLINE_FUNCTION void commit_field_change(const Batch& batch,
                                                const FieldMoveScratch<RealView, IntView>& scratch,
                                                int replica, int protein, int visited) {
  for (int m = 0; m < visited; ++m) {
    const int w = scratch.visited(replica, m);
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
      [&](int p) { return vertex_position(batch, replica, batch.protein_vertex(replica, p)); },
      [&](int p) { return batch.protein_strength(replica, p); });
}

// Free-vertex moves: H0 at the trial position with the contribution of each of the first
// kLocalFields fields kept, so that an accepted move stores them without a second pass (the
// same values bit for bit; with more fields than that the vertex is refreshed on acceptance).
inline constexpr int kLocalFields = 32;

template <class Batch>
KOKKOS_INLINE_FUNCTION Real trial_field_keeping_contributions(const Batch& batch, const PeriodicBox& box,
                                                              int replica, const Vec3& position,
                                                              Real (&contributions)[kLocalFields]) {
  const FieldShape shape = field_shape_of(batch, replica);
  const int proteins = batch.protein_count(replica);
  Real h0 = 0;
  for (int p = 0; p < proteins; ++p) {
    const Vec3 host = vertex_position(batch, replica, batch.protein_vertex(replica, p));
    const Real g = batch.protein_strength(replica, p) *
                   field_contribution(shape, norm_squared(box.minimum_image(position - host)));
    if (p < kLocalFields) contributions[p] = g;
    h0 += g;
  }
  return h0;
}

template <class Batch>
KOKKOS_INLINE_FUNCTION void store_kept_contributions(const Batch& batch, const PeriodicBox& box, int replica,
                                                     int vertex, const Real (&contributions)[kLocalFields]) {
  const int proteins = batch.protein_count(replica);
  if (proteins > kLocalFields) {
    refresh_contributions_at(batch, box, replica, vertex);
    return;
  }
  for (int p = 0; p < proteins; ++p) batch.field_contributions(replica, p, vertex) = contributions[p];
}

// Host move accepted: position, bucket, geometry of the local set, then all fields and energies.
template <class Batch, class Grid, class RealView, class IntView>
KOKKOS_INLINE_FUNCTION void commit_host_move(const Batch& batch, const Grid& grid,
                                             const FieldMoveScratch<RealView, IntView>& scratch,
                                             const PeriodicBox& box, int replica, int vertex,
                                             const Vec3& trial, const VertexMoveTrial& t, int visited) {
  Real neighbour_energies[kMaxDegree];
  for (int k = 0; k < t.degree; ++k) neighbour_energies[k] = scratch.energy(replica, t.ring[k]);
  commit_vertex_move(batch, grid, replica, vertex, trial, t, scratch.field(replica, vertex),
                     scratch.energy(replica, vertex), neighbour_energies);
  commit_field_change(batch, scratch, replica, batch.vertex_protein(replica, vertex), visited);
  refresh_contributions_at(batch, box, replica, vertex);
}

}  // namespace memtube
