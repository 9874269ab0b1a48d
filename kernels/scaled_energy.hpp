#pragma once
// The energy of one replica with x and y of every vertex and the box scaled by the same factor,
// heights unchanged: what the test-area method (kernels/test_area.hpp) and the box moves
// (kernels/box_move.hpp) both need. Every vertex's geometry and field are recomputed at the
// scaled positions (the formulas of the sampler); a scaled state that breaks a hard constraint
// (tether, bead overlap, fold) has no energy. Read-only, one thread per replica, vertices in order
// (the same bits on any thread count).
#include "bead_grid.hpp"
#include "field_columns.hpp"
#include "helfrich_energy.hpp"
#include "local_geometry.hpp"
#include "move_constraints.hpp"

namespace memtube {

KOKKOS_INLINE_FUNCTION Vec3 scaled_in_plane(const Vec3& d, Real scale) {
  return Vec3{scale * d.x, scale * d.y, d.z};
}

// Energy of replica r with xy scaled by `scale`; false if a hard constraint breaks. The field at a
// scaled vertex sums the fields whose hosts the unscaled host index puts within `field_reach` of
// it (at least r_c / scale when shrinking), so O(N r_c^2). The bead check looks at the 27 buckets
// around each bead: complete for a shrink of up to 1 % (kernels/bead_grid.hpp).
template <class Batch, class State>
KOKKOS_INLINE_FUNCTION bool scaled_replica_energy(const Batch& batch, const State& state,
                                                  const MoveConstraints& limits, int r, Real scale,
                                                  Real field_reach, Real& energy) {
  const PeriodicBox box = replica_box(batch, r);
  const PeriodicBox scaled_box(scale * box.length_x, scale * box.length_y, box.periodic_x, box.periodic_y);
  const auto beads = bead_grid_of(state, r, box);
  const FieldShape shape = field_shape_of(batch, r);
  const BendingParameters bending = bending_of(batch, r);
  const auto columns = field_columns_of(state, r, box);  // host index built with the cell lists
  energy = 0;
  for (int v = 0; v < batch.vertex_count; ++v) {
    const Vec3 centre = vertex_position(batch, r, v);
    Vec3 ring_vectors[kMaxDegree];
    const int degree = load_ring_vectors(batch, box, r, v, centre, ring_vectors);
    for (int k = 0; k < degree; ++k) {
      ring_vectors[k] = scaled_in_plane(ring_vectors[k], scale);
      if (!limits.tether_ok(norm_squared(ring_vectors[k]))) return false;
    }
    // Shrinking brings beads closer; every pair that can reach contact is in the 27 buckets.
    if (scale < 1 && beads.any_near(batch.positions, centre, v, [&](const Vec3& d) {
          return norm_squared(scaled_in_plane(d, scale)) <= limits.bead_diameter_squared;
        }))
      return false;
    const VertexGeometry g = shape_operator_geometry(ring_vectors, degree);
    if (g.min_face_dot < limits.fold_limit) return false;
    const Vec3 scaled_centre = scaled_in_plane(centre, scale);
    Real h0 = 0;
    columns.for_each_field_near(centre.x, centre.y, field_reach, [&](int p) {
      const Vec3 host = scaled_in_plane(vertex_position(batch, r, batch.protein_vertex(r, p)), scale);
      h0 += batch.protein_strength(r, p) *
            field_contribution(shape, norm_squared(scaled_box.minimum_image(scaled_centre - host)));
    });
    energy += vertex_energy(bending, g.curvature_sum(), h0, g.area);
  }
  return true;
}

}  // namespace memtube
