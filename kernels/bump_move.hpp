#pragma once
// Collective bump moves (docs/sampler.md, bump moves): the membrane under one field rises or
// sinks as a whole, dz_v = delta (1 - d_v^2 / R^2)^2 for d_v < R, d_v the in-plane (minimum-image)
// distance of vertex v from the centre. The shape a strong field draws under itself (a bud of
// mean curvature ~ C0 / 2 at its host) forms and dissolves by local moves only slowly; in a
// staged-insertion ladder a replica keeps its bud for longer than a production run, and the
// ladder splits (docs/validation.md, section 8.6). One accepted bump move changes the curvature
// at the centre by up to 4 delta / R^2 at once.
// The centre is the host vertex of a field drawn uniformly among the replica's fields (a vertex
// drawn uniformly where there are none). Neither the draw nor the centre's x, y depend on the
// heights, and delta and -delta are equally likely, so the proposal is symmetric and the move
// (heights only) has Jacobian 1: Metropolis on dE (kernels/height_move.hpp).
#include "height_move.hpp"
#include "random.hpp"

namespace memtube {

// One proposal: the centre vertex and the height change there.
struct BumpProposal {
  int centre = 0;
  Real amplitude = 0;
};

// The bump's shape: 1 at the centre, falling to 0 with zero slope at d = R, 0 beyond.
KOKKOS_INLINE_FUNCTION Real bump_profile(Real distance_squared, Real radius_squared) {
  if (distance_squared >= radius_squared) return 0;
  const Real rest = 1 - distance_squared / radius_squared;
  return rest * rest;
}

template <class Batch, class State>
struct BumpMove {
  using OutcomeView = decltype(State::height_move_outcome);

  Batch batch;
  State state;
  MoveConstraints limits;
  std::uint64_t seed;
  std::int64_t step;
  int attempt;             // counter word: several attempts per step draw different proposals
  Real radius;             // R, a0
  Real largest_amplitude;  // delta uniform in [-largest_amplitude, largest_amplitude], a0
  bool apply;              // false: evaluate a given proposal only (tests, diagnostics)
  Kokkos::View<BumpProposal*, typename State::memory_space> given;  // (R) when !apply
  OutcomeView out;  // (R): allowed (evaluated) or accepted (applied), dE

  KOKKOS_INLINE_FUNCTION BumpProposal draw(int r, const RandomStream& random) const {
    const auto bits = random.words(RandomPhase::bump_moves, 0, static_cast<std::uint32_t>(attempt), 0);
    const int fields = batch.protein_count(r);
    BumpProposal p;
    p.centre = fields > 0 ? batch.protein_vertex(r, uniform_index(bits[0], fields))
                          : uniform_index(bits[0], batch.vertex_count);
    p.amplitude = largest_amplitude * (2 * uniform_open(bits[1]) - 1);
    return p;
  }

  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member& member) const {
    const int r = member.league_rank();
    Kokkos::single(Kokkos::PerTeam(member), [&]() {
      const RandomStream random{seed, batch.replica_id(r), static_cast<std::uint32_t>(step)};
      const BumpProposal p = apply ? draw(r, random) : given(r);
      const PeriodicBox box = replica_box(batch, r);
      const Vec3 centre = vertex_position(batch, r, p.centre);
      const Real radius_squared = radius * radius;
      for (int v = 0; v < batch.vertex_count; ++v) {
        Vec3 d = box.minimum_image(vertex_position(batch, r, v) - centre);
        d.z = 0;
        state.height_change(r, v) = p.amplitude * bump_profile(norm_squared(d), radius_squared);
      }
      const auto bits = random.words(RandomPhase::bump_moves, 0, static_cast<std::uint32_t>(attempt), 1);
      CollectiveHeightChange<Batch, State>{batch, state, limits}.finish(r, apply, uniform_open(bits[0]), out,
                                                                        bump_attempts, bump_accepts);
    });
  }
};

}  // namespace memtube
