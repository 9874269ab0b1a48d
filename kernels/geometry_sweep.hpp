#pragma once
// Full recomputation of the cached geometry, field and energy of every vertex of every replica.
#include "cotangent_curvature.hpp"
#include "helfrich_energy.hpp"
#include "local_geometry.hpp"
#include "protein_field.hpp"
#include "protein_moves.hpp"
#include "ring_access.hpp"
#include "vertex_geometry.hpp"

namespace memtube {

// One work item per (replica, vertex): flat index replica * N + vertex.
template <class Batch>
struct GeometrySweep {
  Batch batch;

  KOKKOS_INLINE_FUNCTION void operator()(const int item) const {
    const int replica = item / batch.vertex_count;
    const int vertex = item - replica * batch.vertex_count;
    const PeriodicBox box = replica_box(batch, replica);
    const Vec3 centre = vertex_position(batch, replica, vertex);
    Vec3 ring_vectors[kMaxDegree];
    const int degree = load_ring_vectors(batch, box, replica, vertex, centre, ring_vectors);
    const VertexGeometry g = shape_operator_geometry(ring_vectors, degree);

    const Real cutoff = batch.field_cutoff(replica);
    const FieldShape shape{batch.c0(replica), batch.epsilon2(replica), cutoff * cutoff};
    // With the per-field cache one pass stores each field's value and sums them (same order).
    const Real h0 =
        batch.cached_field_contributions
            ? refresh_contributions_at(batch, box, replica, vertex)
            : spontaneous_curvature_at(
                  centre, shape, box, batch.protein_count(replica),
                  [&](int p) { return vertex_position(batch, replica, batch.protein_vertex(replica, p)); },
                  [&](int p) { return batch.protein_strength(replica, p); });
    const BendingParameters bending{batch.kappa(replica), batch.sigma_bare(replica)};

    store_vertex(batch, replica, vertex, g, h0, vertex_energy(bending, g.curvature_sum(), h0, g.area));
  }
};

// Sum of vertex energies of one replica in vertex order: the same bits on every thread count.
template <class Batch>
struct ReplicaEnergySum {
  Batch batch;

  KOKKOS_INLINE_FUNCTION void operator()(const int replica) const {
    Real sum = 0;
    for (int v = 0; v < batch.vertex_count; ++v) sum += batch.vertex_energy(replica, v);
    batch.total_energy(replica) = sum;
  }
};

// Cotangent-Laplacian mean curvature of every vertex into out(replica, vertex).
template <class Batch, class OutputView>
struct CotangentCurvatureSweep {
  Batch batch;
  OutputView out;

  KOKKOS_INLINE_FUNCTION void operator()(const int item) const {
    const int replica = item / batch.vertex_count;
    const int vertex = item - replica * batch.vertex_count;
    const PeriodicBox box = replica_box(batch, replica);
    Vec3 ring_vectors[kMaxDegree];
    const int degree =
        load_ring_vectors(batch, box, replica, vertex, vertex_position(batch, replica, vertex), ring_vectors);
    out(replica, vertex) = cotangent_mean_curvature(ring_vectors, degree);
  }
};

// The caches and the energy sum of each replica whose collective move (undulation, box) was accepted: the
// team's threads share its vertices, then one sums the energies in vertex order (as ReplicaEnergySum).
template <class Batch, class OutcomeView>
struct AcceptedReplicaGeometry {
  GeometrySweep<Batch> sweep;
  OutcomeView outcome;

  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member& member) const {
    const int r = member.league_rank();
    if (outcome(r, 0) == 0) return;
    const Batch& batch = sweep.batch;
    const int n = batch.vertex_count;
    Kokkos::parallel_for(Kokkos::TeamThreadRange(member, n), [&](int v) { sweep(r * n + v); });
    member.team_barrier();
    Kokkos::single(Kokkos::PerTeam(member), [&]() {
      Real sum = 0;
      for (int v = 0; v < n; ++v) sum += batch.vertex_energy(r, v);
      batch.total_energy(r) = sum;
    });
  }
};

}  // namespace memtube
