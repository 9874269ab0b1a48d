#pragma once
// Collective undulation moves (docs/sampler.md, undulation moves): the heights of all vertices of
// a replica move together by dz_v = delta cos(q . r_v + phi), one Fourier mode of the frame,
// q = 2 pi (m / L_x, n / L_y). Local moves relax a mode of wavelength L in a time growing as L^4;
// one accepted move of this kind shifts its amplitude by up to the thermal amplitude at once.
// The proposal is symmetric: the mode and phase do not depend on the state, delta and -delta are
// equally likely, and x, y stay put, so the reverse move displaces by -dz_v exactly (Jacobian 1).
// Metropolis on the energy change of the whole replica (every vertex recomputed at the moved
// heights, minus its cached energy); a moved state that breaks a hard constraint (tether, bead
// overlap, fold) is rejected. One team per replica, vertices in order (the same bits on any
// thread count).
#include "height_move.hpp"
#include "random.hpp"

namespace memtube {

// One proposal: the mode (m, n), its phase and its amplitude.
struct UndulationProposal {
  int m = 0, n = 0;
  Real phase = 0, amplitude = 0;
};

// The modes 0 < max(|m|, |n|) <= max_mode of one half plane (m > 0, or m = 0 and n > 0): q and
// -q are the same cosine up to the phase. There are max_mode (2 max_mode + 2) of them.
KOKKOS_INLINE_FUNCTION int undulation_mode_count(int max_mode) { return max_mode * (2 * max_mode + 2); }

KOKKOS_INLINE_FUNCTION void undulation_mode(int index, int max_mode, int& m, int& n) {
  if (index < max_mode) {
    m = 0;
    n = index + 1;
    return;
  }
  const int rest = index - max_mode, row = 2 * max_mode + 1;
  m = 1 + rest / row;
  n = rest % row - max_mode;
}

// Largest amplitude for a mode: `scale` times the amplitude whose mode energy
// (kappa / 4) q^4 L_x L_y delta^2 is 1 kT, and never more than 1 a0.
KOKKOS_INLINE_FUNCTION Real undulation_amplitude_limit(Real kappa, Real q_squared, Real frame_area,
                                                       Real scale) {
  const Real stiffness = kappa * q_squared * q_squared * frame_area;
  const Real limit = stiffness > 0 ? scale * 2 / Kokkos::sqrt(stiffness) : Real(1);
  return limit < 1 ? limit : Real(1);
}

template <class Batch, class State>
struct UndulationMove {
  using OutcomeView = decltype(State::height_move_outcome);

  Batch batch;
  State state;
  MoveConstraints limits;
  std::uint64_t seed;
  std::int64_t step;
  int attempt;   // counter word: several attempts per step draw different proposals
  int max_mode;  // modes with max(|m|, |n|) <= max_mode
  Real amplitude_scale;
  bool apply;  // false: evaluate a given proposal only (tests, diagnostics)
  Kokkos::View<UndulationProposal*, typename State::memory_space> given;  // (R) when !apply
  OutcomeView out;  // (R): allowed (evaluated) or accepted (applied), dE

  KOKKOS_INLINE_FUNCTION Vec3 wave_vector(int r, const UndulationProposal& p) const {
    return Vec3{2 * kPi * p.m / batch.box_length(r, 0), 2 * kPi * p.n / batch.box_length(r, 1), 0};
  }

  KOKKOS_INLINE_FUNCTION UndulationProposal draw(int r, const RandomStream& random) const {
    const auto bits = random.words(RandomPhase::undulation_moves, 0, static_cast<std::uint32_t>(attempt), 0);
    UndulationProposal p;
    undulation_mode(uniform_index(bits[0], undulation_mode_count(max_mode)), max_mode, p.m, p.n);
    p.phase = 2 * kPi * uniform_open(bits[1]);
    const Vec3 q = wave_vector(r, p);
    const Real limit = undulation_amplitude_limit(
        batch.kappa(r), norm_squared(q), batch.box_length(r, 0) * batch.box_length(r, 1), amplitude_scale);
    p.amplitude = limit * (2 * uniform_open(bits[2]) - 1);
    return p;
  }

  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member& member) const {
    const int r = member.league_rank();
    Kokkos::single(Kokkos::PerTeam(member), [&]() {
      const RandomStream random{seed, batch.replica_id(r), static_cast<std::uint32_t>(step)};
      const UndulationProposal p = apply ? draw(r, random) : given(r);
      const Vec3 q = wave_vector(r, p);
      for (int v = 0; v < batch.vertex_count; ++v)
        state.height_change(r, v) = p.amplitude * Kokkos::cos(q.x * batch.positions(r, v, 0) +
                                                              q.y * batch.positions(r, v, 1) + p.phase);
      const auto bits =
          random.words(RandomPhase::undulation_moves, 0, static_cast<std::uint32_t>(attempt), 1);
      CollectiveHeightChange<Batch, State>{batch, state, limits}.finish(
          r, apply, uniform_open(bits[0]), out, undulation_attempts, undulation_accepts);
    });
  }
};

}  // namespace memtube
