#pragma once
// Test-area perturbations of the frozen state (frame tension by the test-area method: Gloor et
// al., J. Chem. Phys. 123, 134703, 2005): x and y of every vertex and the box scaled by
// 1 + epsilon and by 1 - epsilon, heights unchanged, and the energy change of each. Every vertex's
// geometry and field are recomputed at the scaled positions (the same formulas as the sampler);
// a scaled state that breaks a hard constraint (tether, bead overlap, fold) gets dE = +inf
// (weight 0). Read-only; one team per replica, vertices in order (the same bits on any thread
// count). The field at a scaled vertex sums the fields whose hosts the unscaled host index puts
// within r_c / (1 - epsilon) of it (all fields in field order for exact sums): O(N r_c^2).
#include "bead_grid.hpp"
#include "field_columns.hpp"
#include "helfrich_energy.hpp"
#include "local_geometry.hpp"
#include "move_constraints.hpp"

namespace memtube {

KOKKOS_INLINE_FUNCTION Vec3 scaled_in_plane(const Vec3& d, Real scale) {
  return Vec3{scale * d.x, scale * d.y, d.z};
}

template <class Batch, class State, class OutputView>
struct TestAreaEnergies {
  Batch batch;
  State state;
  MoveConstraints limits;
  Real epsilon;
  OutputView out;  // out(r, 0) = dE(+epsilon), out(r, 1) = dE(-epsilon)

  // Energy of replica r with xy scaled by `scale`; false if a hard constraint breaks.
  KOKKOS_INLINE_FUNCTION bool scaled_energy(int r, Real scale, Real& energy) const {
    const PeriodicBox box = replica_box(batch, r);
    const PeriodicBox scaled_box(scale * box.length_x, scale * box.length_y, box.periodic_x, box.periodic_y);
    const auto beads = bead_grid_of(state, r, box);
    const FieldShape shape = field_shape_of(batch, r);
    const BendingParameters bending = bending_of(batch, r);
    const auto columns = field_columns_of(state, r, box);  // host index built with the cell lists
    const Real cutoff = batch.field_cutoff(r);
    const Real reach = cutoff > 0 ? cutoff / (1 - kMaxTestAreaEpsilon) + 1e-6 : Real(1e30);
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
      columns.for_each_field_near(centre.x, centre.y, reach, [&](int p) {
        const Vec3 host = scaled_in_plane(vertex_position(batch, r, batch.protein_vertex(r, p)), scale);
        h0 += batch.protein_strength(r, p) *
              field_contribution(shape, norm_squared(scaled_box.minimum_image(scaled_centre - host)));
      });
      energy += vertex_energy(bending, g.curvature_sum(), h0, g.area);
    }
    return true;
  }

  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member& member) const {
    const int r = member.league_rank();
    Kokkos::single(Kokkos::PerTeam(member), [&]() {
      // The unscaled energy by the same loop (not the cached sum), so dE carries no cache drift.
      Real unscaled = 0, grown = 0, shrunk = 0;
      scaled_energy(r, 1, unscaled);
      const Real infinity = Kokkos::Experimental::infinity_v<Real>;
      out(r, 0) = scaled_energy(r, 1 + epsilon, grown) ? grown - unscaled : infinity;
      out(r, 1) = scaled_energy(r, 1 - epsilon, shrunk) ? shrunk - unscaled : infinity;
    });
  }
};

}  // namespace memtube
