#pragma once
// Box moves at constant frame tension tau (docs/sampler.md, box moves): x and y of every vertex
// and the box of a replica scale together by s = exp(delta / 2), delta uniform in
// [-step, step] (a symmetric proposal in ln A_p), heights unchanged. The ensemble is
// exp(-E + tau A_p) over the vertex coordinates and A_p; in the scaled in-plane coordinates the
// N vertices contribute a Jacobian (A_p' / A_p)^N and the ln A_p proposal one more A_p' / A_p,
// so a move is accepted with probability min(1, exp(-(dE - tau dA_p) + (N + 1) delta)) (kT
// units). A scaled state that breaks a hard constraint (tether, bead overlap, fold) is rejected,
// and so is one whose side would fall below the replica's box floor (the smallest box for which
// its checkerboard and bead grid, sized at the start, stay valid; counted as box_floor_rejects).
// One thread per replica, vertices in order (the same bits on any thread count); the host
// refreshes the caches of the replicas that moved (AcceptedReplicaGeometry).
#include "metropolis.hpp"
#include "random.hpp"
#include "scaled_energy.hpp"

namespace memtube {

// kJacobian = false drops the (N + 1) delta term: the mutation the detailed-balance test must
// catch (tests/test_box_moves.cpp); the sampler always uses true.
template <class Batch, class State, bool kJacobian = true>
struct BoxMove {
  Batch batch;
  State state;
  MoveConstraints limits;
  std::uint64_t seed;
  std::int64_t step;
  int attempt;  // counter word: several attempts per step draw different proposals

  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member& member) const {
    const int r = member.league_rank();
    Kokkos::single(Kokkos::PerTeam(member), [&]() {
      state.box_outcome(r, 0) = 0;
      const RandomStream random{seed, batch.replica_id(r), static_cast<std::uint32_t>(step)};
      const auto bits = random.words(RandomPhase::box_moves, 0, static_cast<std::uint32_t>(attempt), 0);
      const Real delta = state.box_step(r) * (2 * uniform_open(bits[0]) - 1);
      const Real scale = Kokkos::exp(delta / 2);
      ++state.move_counts(r, box_attempts);
      if (scale * batch.box_length(r, 0) < state.box_floor(r, 0) ||
          scale * batch.box_length(r, 1) < state.box_floor(r, 1)) {
        ++state.move_counts(r, box_floor_rejects);
        return;
      }
      const Real cutoff = batch.field_cutoff(r);
      const Real reach = cutoff > 0 ? cutoff / (scale < 1 ? scale : Real(1)) + 1e-6 : Real(1e30);
      Real scaled = 0;
      if (!scaled_replica_energy(batch, state, limits, r, scale, reach, scaled)) return;
      // The current energy from the per-vertex caches the local moves keep exact (in vertex
      // order); batch.total_energy is refreshed only by energy checks and collective moves.
      Real current = 0;
      for (int v = 0; v < batch.vertex_count; ++v) current += batch.vertex_energy(r, v);
      const Real area = batch.box_length(r, 0) * batch.box_length(r, 1);
      const Real area_change = area * Kokkos::expm1(delta);
      const Real jacobian = kJacobian ? (batch.vertex_count + 1) * delta : Real(0);
      const Real exponent = (scaled - current) - batch.frame_tension(r) * area_change - jacobian;
      if (!metropolis_accepts(exponent, uniform_open(bits[1]))) return;
      for (int v = 0; v < batch.vertex_count; ++v) {
        batch.positions(r, v, 0) *= scale;
        batch.positions(r, v, 1) *= scale;
      }
      batch.box_length(r, 0) *= scale;
      batch.box_length(r, 1) *= scale;
      state.box_outcome(r, 0) = 1;  // accepted: the host recomputes this replica's caches
      state.box_outcome(r, 1) = exponent;
      ++state.move_counts(r, box_accepts);
    });
  }
};

}  // namespace memtube
