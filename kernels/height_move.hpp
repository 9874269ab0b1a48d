#pragma once
// What every collective height move shares (undulation moves, bump moves): all vertices of a
// replica rise by their own dz at once, x and y stay put. The energy change of the moved replica
// (every vertex recomputed, minus its cached energy), the hard constraints of the moved state,
// and applying it. x and y do not move, so the map z -> z + dz is a translation whose reverse is
// -dz exactly (Jacobian 1): with a symmetric proposal, Metropolis on dE is detailed balance.
#include "bead_grid.hpp"
#include "field_columns.hpp"
#include "geometry_sweep.hpp"
#include "helfrich_energy.hpp"
#include "local_geometry.hpp"
#include "metropolis.hpp"
#include "move_constraints.hpp"

namespace memtube {

// Up to this many fields the moved field at a vertex sums all of them (cheaper than the host
// index's range query over a disc of radius r_c).
constexpr int kUndulationDirectFields = 32;

template <class Batch, class State>
struct CollectiveHeightChange {
  using HeightView = decltype(State::height_change);

  Batch batch;
  State state;
  MoveConstraints limits;

  // Energy change of replica r when every height rises by state.height_change: the moved energy
  // of each vertex minus its cached one (as every local move's dE); false if the moved state
  // breaks a tether or folds. The fields at each moved vertex: all of them in field order when
  // there are few, else those the host index puts within r_c in x and y (heights do not change xy
  // distances).
  KOKKOS_INLINE_FUNCTION bool energy_change(int r, Real& change) const {
    const PeriodicBox box = replica_box(batch, r);
    const FieldShape shape = field_shape_of(batch, r);
    const BendingParameters bending = bending_of(batch, r);
    const auto columns = field_columns_of(state, r, box);  // host index built with the cell lists
    const Real cutoff = batch.field_cutoff(r);
    const bool all_fields = cutoff <= 0 || batch.protein_count(r) <= kUndulationDirectFields;
    const HeightView dz = state.height_change;
    change = 0;
    for (int v = 0; v < batch.vertex_count; ++v) {
      const Vec3 centre = vertex_position(batch, r, v);
      Vec3 ring_vectors[kMaxDegree];
      const int degree = batch.degree(r, v);
      for (int k = 0; k < degree; ++k) {
        const int neighbour = batch.neighbors(r, v, k);
        ring_vectors[k] = box.minimum_image(vertex_position(batch, r, neighbour) - centre);
        ring_vectors[k].z += dz(r, neighbour) - dz(r, v);
        if (!limits.tether_ok(norm_squared(ring_vectors[k]))) return false;
      }
      const VertexGeometry g = shape_operator_geometry(ring_vectors, degree);
      if (g.min_face_dot < limits.fold_limit) return false;
      const Vec3 moved_centre{centre.x, centre.y, centre.z + dz(r, v)};
      Real h0 = 0;
      auto add_field = [&](int p) {
        const int host = batch.protein_vertex(r, p);
        Vec3 host_position = vertex_position(batch, r, host);
        host_position.z += dz(r, host);
        h0 += batch.protein_strength(r, p) *
              field_contribution(shape, norm_squared(box.minimum_image(moved_centre - host_position)));
      };
      if (all_fields) {
        for (int p = 0; p < batch.protein_count(r); ++p) add_field(p);
      } else {
        columns.for_each_field_near(centre.x, centre.y, cutoff + 1e-6, add_field);
      }
      change += vertex_energy(bending, g.curvature_sum(), h0, g.area) - batch.vertex_energy(r, v);
    }
    return true;
  }

  // True if the moved heights bring two beads into contact. Such pairs lie in the 3 x 3 bucket
  // columns around each other (x, y stay put), at any z bucket: z buckets are one bead tall.
  KOKKOS_INLINE_FUNCTION bool beads_overlap(int r) const {
    const PeriodicBox box = replica_box(batch, r);
    const auto beads = bead_grid_of(state, r, box);
    const HeightView dz = state.height_change;
    for (int v = 0; v < batch.vertex_count; ++v)
      if (beads.any_in_columns(batch.positions, vertex_position(batch, r, v), v, [&](int other, Vec3 d) {
            d.z += dz(r, other) - dz(r, v);
            return norm_squared(d) <= limits.bead_diameter_squared;
          }))
        return true;
    return false;
  }

  // The rest of a move once state.height_change holds its dz: evaluated only (`apply` false:
  // out = allowed, dE) or a Metropolis step with the uniform `draw` (out = accepted, dE; the
  // attempt and, if accepted, the acceptance counted; an accepted move's caches are recomputed by
  // the host's refresh kernel).
  template <class Outcome>
  KOKKOS_INLINE_FUNCTION void finish(int r, bool apply, Real draw, const Outcome& out, int attempts,
                                     int accepts) const {
    Real change = 0;
    bool allowed = energy_change(r, change);
    out(r, 0) = 0;
    out(r, 1) = Kokkos::Experimental::infinity_v<Real>;
    if (!apply) {
      allowed = allowed && !beads_overlap(r);
      out(r, 0) = allowed ? 1 : 0;
      if (allowed) out(r, 1) = change;
      return;
    }
    ++state.move_counts(r, attempts);
    // Accepted iff allowed and Metropolis says yes: the costly bead check only for the latter.
    if (!allowed || !metropolis_accepts(change, draw) || beads_overlap(r)) return;
    for (int v = 0; v < batch.vertex_count; ++v) batch.positions(r, v, 2) += state.height_change(r, v);
    out(r, 0) = 1;
    out(r, 1) = change;
    ++state.move_counts(r, accepts);
  }
};

}  // namespace memtube
