#pragma once
// Widom test-field insertion (docs/method.md section 5): the energy cost of adding one field centred
// on vertex s to the frozen state, dH(s) = sum_v (kappa/2) A_v (h_v^2 - 2 h_v m_v) with
// h_v = C0 exp(-d(r_v, r_s)^2 / (2 eps^2)) (same cutoff as the sampler) and m_v = C1 + C2 - H0_v.
// Read-only on the configuration: one team per replica, team threads over the insertion sites.
// With a cutoff and the sampler's field-column lists, an insertion visits only the vertices of the
// columns within r_c of its site (about 1.4 pi r_c^2 of area) instead of all N.
#include "field_columns.hpp"
#include "local_geometry.hpp"
#include "random.hpp"

namespace memtube {

// Insertion sites of one replica for one sample: `count` distinct vertices drawn uniformly
// (a repeat is redrawn), from Philox (phase: widom).
KOKKOS_INLINE_FUNCTION int widom_site(const RandomStream& random, int n, int sample, int index) {
  const auto bits = random.words(RandomPhase::widom, static_cast<std::uint32_t>(sample), index, 0);
  return uniform_index(bits[0], n);
}

// The vertices an insertion visits: all of them in index order ...
struct AllVertices {
  int vertex_count;
  template <class F>
  KOKKOS_INLINE_FUNCTION void operator()(const F& visit) const {
    for (int v = 0; v < vertex_count; ++v) visit(v);
  }
};

// ... or those of the field columns within `reach` of `centre` (every vertex within the cutoff is
// among them; the others contribute exactly zero, so only the order of the sum differs).
template <class Columns>
struct VerticesNear {
  Columns columns;
  Vec3 centre;
  Real reach;
  template <class F>
  KOKKOS_INLINE_FUNCTION void operator()(const F& visit) const {
    columns.for_each_near(centre, centre, reach, visit);
  }
};

// visit((kappa/2) A_v, h_v, m_v) for every vertex of `vertices`: h_v of a unit-strength field
// centred on `site` (same shape and cutoff as the sampler's fields), m_v = C1 + C2 - H0_v of the
// current state.
template <class Batch, class Vertices, class Visit>
KOKKOS_INLINE_FUNCTION void visit_test_field(const Batch& batch, int replica, int site,
                                             const Vertices& vertices, const Visit& visit) {
  const PeriodicBox box = replica_box(batch, replica);
  const FieldShape shape = field_shape_of(batch, replica);
  const Real half_kappa = 0.5 * batch.kappa(replica);
  const Vec3 centre = vertex_position(batch, replica, site);
  vertices([&](int v) {
    const Real h = field_contribution(
        shape, norm_squared(box.minimum_image(vertex_position(batch, replica, v) - centre)));
    const Real mismatch = batch.principal_curvatures(replica, v, 0) +
                          batch.principal_curvatures(replica, v, 1) - batch.spontaneous_curvature(replica, v);
    visit(half_kappa * batch.vertex_area(replica, v), h, mismatch);
  });
}

template <class Batch, class Visit>
KOKKOS_INLINE_FUNCTION void visit_test_field(const Batch& batch, int replica, int site, const Visit& visit) {
  visit_test_field(batch, replica, site, AllVertices{batch.vertex_count}, visit);
}

template <class Batch, class Vertices>
KOKKOS_INLINE_FUNCTION Real insertion_energy(const Batch& batch, int replica, int site,
                                             const Vertices& vertices) {
  Real cost = 0;
  visit_test_field(batch, replica, site, vertices,
                   [&](Real weight, Real h, Real mismatch) { cost += weight * (h * h - 2 * h * mismatch); });
  return cost;
}

template <class Batch>
KOKKOS_INLINE_FUNCTION Real insertion_energy(const Batch& batch, int replica, int site) {
  return insertion_energy(batch, replica, site, AllVertices{batch.vertex_count});
}

// Through the field columns of replica `replica` (built for the current positions).
template <class Batch, class Columns>
KOKKOS_INLINE_FUNCTION Real insertion_energy_near(const Batch& batch, const Columns& columns, int replica,
                                                  int site) {
  const VerticesNear<Columns> near{columns, vertex_position(batch, replica, site),
                                   batch.field_cutoff(replica)};
  return insertion_energy(batch, replica, site, near);
}

// out_sites(r, i), out_energy(r, i), out_curvature(r, i) (H at the site before insertion) and
// out_occupied(r, i) for i < insertions.
// `State` holds the field-column lists (SamplerState); `use_columns` false: the full loop.
template <class Batch, class State, class IntView, class RealView>
struct WidomInsertions {
  Batch batch;
  State state;
  bool use_columns;
  std::uint64_t seed;
  std::int64_t step;
  int sample;  // index of this Widom sample in the run (part of the counter)
  int insertions;
  IntView out_sites, out_occupied;
  RealView out_energy, out_curvature;

  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member& member) const {
    const int r = member.league_rank();
    const RandomStream random{seed, batch.replica_id(r), static_cast<std::uint32_t>(step)};
    Kokkos::single(Kokkos::PerTeam(member), [&]() {
      // Distinct sites: redraw on a repeat (insertions << N).
      for (int i = 0; i < insertions; ++i) {
        int site = widom_site(random, batch.vertex_count, sample, i);
        for (int redraw = 1;; ++redraw) {
          bool repeated = false;
          for (int j = 0; j < i; ++j) repeated = repeated || out_sites(r, j) == site;
          if (!repeated) break;
          site = widom_site(random, batch.vertex_count, sample, i + 4096 * redraw);
        }
        out_sites(r, i) = site;
      }
      // The columns of the current positions (the sampler rebuilds them before it uses them).
      if (use_columns && batch.field_cutoff(r) > 0)
        field_columns_of(state, r, replica_box(batch, r)).build(batch);
    });
    member.team_barrier();
    Kokkos::parallel_for(Kokkos::TeamThreadRange(member, insertions), [&](int i) {
      const int site = out_sites(r, i);
      out_curvature(r, i) = batch.mean_curvature(r, site);
      out_occupied(r, i) = batch.vertex_protein(r, site) >= 0 ? 1 : 0;
      out_energy(r, i) =
          use_columns && batch.field_cutoff(r) > 0
              ? insertion_energy_near(batch, field_columns_of(state, r, replica_box(batch, r)), r, site)
              : insertion_energy(batch, r, site);
    });
  }
};

}  // namespace memtube
