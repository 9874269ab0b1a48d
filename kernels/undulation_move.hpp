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
#include "bead_grid.hpp"
#include "field_columns.hpp"
#include "geometry_sweep.hpp"
#include "helfrich_energy.hpp"
#include "local_geometry.hpp"
#include "metropolis.hpp"
#include "move_constraints.hpp"
#include "random.hpp"

namespace memtube {

// Up to this many fields the moved field at a vertex sums all of them (cheaper than the host
// index's range query over a disc of radius r_c).
constexpr int kUndulationDirectFields = 32;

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
  using HeightView = decltype(State::undulation_height);
  using OutcomeView = decltype(State::undulation_outcome);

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

  // Energy change of replica r when every height rises by dz: the moved energy of each vertex
  // minus its cached one (as every local move's dE); false if the moved state breaks a tether or
  // folds. The fields at each moved vertex: all of them in field order when there are few, else
  // those the host index puts within r_c in x and y (heights do not change xy distances).
  KOKKOS_INLINE_FUNCTION bool energy_change(int r, Real& change) const {
    const PeriodicBox box = replica_box(batch, r);
    const FieldShape shape = field_shape_of(batch, r);
    const BendingParameters bending = bending_of(batch, r);
    const auto columns = field_columns_of(state, r, box);  // host index built with the cell lists
    const Real cutoff = batch.field_cutoff(r);
    const bool all_fields = cutoff <= 0 || batch.protein_count(r) <= kUndulationDirectFields;
    const HeightView dz = state.undulation_height;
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
    const HeightView dz = state.undulation_height;
    for (int v = 0; v < batch.vertex_count; ++v)
      if (beads.any_in_columns(batch.positions, vertex_position(batch, r, v), v, [&](int other, Vec3 d) {
            d.z += dz(r, other) - dz(r, v);
            return norm_squared(d) <= limits.bead_diameter_squared;
          }))
        return true;
    return false;
  }

  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member& member) const {
    const int r = member.league_rank();
    Kokkos::single(Kokkos::PerTeam(member), [&]() {
      const RandomStream random{seed, batch.replica_id(r), static_cast<std::uint32_t>(step)};
      const UndulationProposal p = apply ? draw(r, random) : given(r);
      const Vec3 q = wave_vector(r, p);
      for (int v = 0; v < batch.vertex_count; ++v)
        state.undulation_height(r, v) = p.amplitude * Kokkos::cos(q.x * batch.positions(r, v, 0) +
                                                                  q.y * batch.positions(r, v, 1) + p.phase);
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
      const auto bits =
          random.words(RandomPhase::undulation_moves, 0, static_cast<std::uint32_t>(attempt), 1);
      ++state.move_counts(r, undulation_attempts);
      // Accepted iff allowed and Metropolis says yes: the costly bead check only for the latter.
      if (!allowed || !metropolis_accepts(change, uniform_open(bits[0])) || beads_overlap(r)) return;
      for (int v = 0; v < batch.vertex_count; ++v) batch.positions(r, v, 2) += state.undulation_height(r, v);
      out(r, 0) = 1;  // accepted: the host recomputes this replica's caches
      out(r, 1) = change;
      ++state.move_counts(r, undulation_accepts);
    });
  }
};

}  // namespace memtube
