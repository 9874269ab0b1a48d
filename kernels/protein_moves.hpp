#pragma once
// Moves that change the protein field (docs/method.md section 4), run serially per replica:
// displacements of field-hosting vertices (the field moves with its host) and Kawasaki exchanges
// of a field across a link. Only vertices within the field's reach of the host can change, so a
// move visits the field columns near the host (all vertices for exact sums). The old value of the
// moving field at a vertex comes from the per-field cache of small batches, or is recomputed from
// the same two positions that gave it (the same bits, without an N x n_P array); trial values go
// to scratch arrays, with the list of visited vertices, and are copied on acceptance.
#include "field_columns.hpp"
#include "vertex_move.hpp"

namespace memtube {

// Scratch of the serial field moves, (R, N) each.
template <class RealView, class IntView>
struct FieldMoveScratch {
  RealView field, energy, contribution;  // contribution: only with the per-field cache
  IntView visited;  // (R x lists, N): vertices whose scratch values are set, in visiting order
  int list;         // the row of `visited` this thread fills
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

// Contribution of a field of strength `strength` centred at `centre` to H0 at `position`.
KOKKOS_INLINE_FUNCTION Real field_value(const FieldShape& shape, const PeriodicBox& box, Real strength,
                                        const Vec3& position, const Vec3& centre) {
  return strength * field_contribution(shape, norm_squared(box.minimum_image(position - centre)));
}

// Change of field `protein` at vertex w when its centre moves from `from_position` to
// `to_position`. Zero exactly where both the old and the new contribution are cut off.
template <class Batch>
KOKKOS_INLINE_FUNCTION Real field_change_at(const Batch& batch, const FieldShape& shape,
                                            const PeriodicBox& box, int replica, int protein, int w,
                                            const Vec3& from_position, const Vec3& to_position) {
  const Real strength = batch.protein_strength(replica, protein);
  const Vec3 position = vertex_position(batch, replica, w);
  return field_value(shape, box, strength, position, to_position) -
         field_value(shape, box, strength, position, from_position);
}

// H0 at `point` from every field whose host lies within `radius` (xy) of it, through the host
// index of `columns` (small batches with the per-field cache: all fields, in field order), the host of field
// p taken at moved_position where it is vertex `moved`
// (-1: none). `radius` must cover the cutoff plus any host displacement since the index was built.
template <class Batch, class Columns>
KOKKOS_INLINE_FUNCTION Real field_near(const Batch& batch, const Columns& columns, const PeriodicBox& box,
                                       int replica, const Vec3& point, Real radius, int moved,
                                       const Vec3& moved_position) {
  const FieldShape shape = field_shape_of(batch, replica);
  Real h0 = 0;
  const auto add = [&](int p) {
    const int host = batch.protein_vertex(replica, p);
    const Vec3 centre = host == moved ? moved_position : vertex_position(batch, replica, host);
    h0 += field_value(shape, box, batch.protein_strength(replica, p), point, centre);
  };
  if (batch.cached_field_contributions) {  // small batches: every field, in field order
    for (int p = 0; p < batch.protein_count(replica); ++p) add(p);
  } else {
    columns.for_each_field_near(point.x, point.y, radius, add);
  }
  return h0;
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
  const auto fields = Kokkos::subview(batch.spontaneous_curvature, replica, Kokkos::ALL);
  const auto curvatures = Kokkos::subview(batch.principal_curvatures, replica, Kokkos::ALL, Kokkos::ALL);
  const auto areas = Kokkos::subview(batch.vertex_area, replica, Kokkos::ALL);
  const auto energies = Kokkos::subview(batch.vertex_energy, replica, Kokkos::ALL);
  const auto new_fields = Kokkos::subview(scratch.field, replica, Kokkos::ALL);
  const auto new_energies = Kokkos::subview(scratch.energy, replica, Kokkos::ALL);
  const auto visited = Kokkos::subview(scratch.visited, scratch.list, Kokkos::ALL);
  FieldMoveChange result{0, 0};
  const Real strength = batch.protein_strength(replica, protein);
  const Vec3 from_position = vertex_position(batch, replica, batch.protein_vertex(replica, protein));
  const bool cached = batch.cached_field_contributions;
  columns.for_each_near(from_position, to_position, radius, [&](int w) {
    const Vec3 position{positions(w, 0), positions(w, 1), positions(w, 2)};
    const Real moved = field_value(shape, box, strength, position, to_position);
    const Real change = moved - (cached ? batch.field_contributions(replica, protein, w)
                                        : field_value(shape, box, strength, position, from_position));
    if (change == 0) return;
    if (cached) scratch.contribution(replica, w) = moved;
    const Real h0 = fields(w) + change;
    const Real energy = vertex_energy(bending, curvatures(w, 0) + curvatures(w, 1), h0, areas(w));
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
// `slack`: xy displacement of hosts since the columns and the host index were built.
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
  const Vec3 from_position = vertex_position(batch, replica, vertex);
  for (int k = -1; k < t.degree; ++k) {
    const int x = k < 0 ? vertex : t.ring[k];
    if (field_change_at(batch, shape, box, replica, protein, x, from_position, trial) != 0) {
      result.energy_change -= scratch.energy(replica, x) - batch.vertex_energy(replica, x);
    } else {
      scratch.visited(scratch.list, result.visited++) = x;
      scratch.field(replica, x) = batch.spontaneous_curvature(replica, x);
      if (batch.cached_field_contributions)
        scratch.contribution(replica, x) = field_value(shape, box, batch.protein_strength(replica, protein),
                                                       vertex_position(batch, replica, x), trial);
    }
    const VertexGeometry& g = k < 0 ? t.centre : t.neighbours[k];
    // The moving host is still listed where the index was built: widen by its own step too.
    if (k < 0)
      scratch.field(replica, x) = field_near(batch, columns, box, replica, trial,
                                             radius + xy_distance(box, trial, from_position), vertex, trial);
    scratch.energy(replica, x) = vertex_energy(bending, g.curvature_sum(), scratch.field(replica, x), g.area);
    result.energy_change += scratch.energy(replica, x) - batch.vertex_energy(replica, x);
  }
  return result;
}

// Copies the scratch fields, energies (and cached contributions of field `protein`) of the
// visited vertices into the caches.
template <class Batch, class RealView, class IntView>
KOKKOS_INLINE_FUNCTION void commit_field_change(const Batch& batch,
                                                const FieldMoveScratch<RealView, IntView>& scratch,
                                                int replica, int protein, int visited) {
  for (int m = 0; m < visited; ++m) {
    const int w = scratch.visited(scratch.list, m);
    batch.spontaneous_curvature(replica, w) = scratch.field(replica, w);
    batch.vertex_energy(replica, w) = scratch.energy(replica, w);
    if (batch.cached_field_contributions)
      batch.field_contributions(replica, protein, w) = scratch.contribution(replica, w);
  }
}

// Cached contributions of every field at `vertex` (after it moved, or in a full recomputation);
// returns their sum H0 in field order.
template <class Batch>
KOKKOS_INLINE_FUNCTION Real refresh_contributions_at(const Batch& batch, const PeriodicBox& box, int replica,
                                                     int vertex) {
  const FieldShape shape = field_shape_of(batch, replica);
  const Vec3 position = vertex_position(batch, replica, vertex);
  Real h0 = 0;
  for (int p = 0; p < batch.protein_count(replica); ++p) {
    const Real g = field_value(shape, box, batch.protein_strength(replica, p), position,
                               vertex_position(batch, replica, batch.protein_vertex(replica, p)));
    batch.field_contributions(replica, p, vertex) = g;
    h0 += g;
  }
  return h0;
}

// H0 at the trial position of a free vertex: with the per-field cache every field in field order,
// the first kLocalFields values kept for the commit (store_kept_contributions); else the fields
// of the host index within `reach`.
inline constexpr int kLocalFields = 32;

template <class Batch, class Columns>
KOKKOS_INLINE_FUNCTION Real free_vertex_field(const Batch& batch, const Columns& columns,
                                              const PeriodicBox& box, int replica, const Vec3& position,
                                              Real reach, Real (&kept)[kLocalFields]) {
  if (!batch.cached_field_contributions)
    return field_near(batch, columns, box, replica, position, reach, -1, position);
  const FieldShape shape = field_shape_of(batch, replica);
  Real h0 = 0;
  for (int p = 0; p < batch.protein_count(replica); ++p) {
    const Real g = field_value(shape, box, batch.protein_strength(replica, p), position,
                               vertex_position(batch, replica, batch.protein_vertex(replica, p)));
    if (p < kLocalFields) kept[p] = g;
    h0 += g;
  }
  return h0;
}

template <class Batch>
KOKKOS_INLINE_FUNCTION void store_kept_contributions(const Batch& batch, const PeriodicBox& box, int replica,
                                                     int vertex, const Real (&kept)[kLocalFields]) {
  if (!batch.cached_field_contributions) return;
  const int proteins = batch.protein_count(replica);
  if (proteins > kLocalFields) {
    refresh_contributions_at(batch, box, replica, vertex);
    return;
  }
  for (int p = 0; p < proteins; ++p) batch.field_contributions(replica, p, vertex) = kept[p];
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
  if (batch.cached_field_contributions) refresh_contributions_at(batch, box, replica, vertex);
}

}  // namespace memtube
