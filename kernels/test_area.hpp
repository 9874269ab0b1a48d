#pragma once
// Test-area perturbations of the frozen state (frame tension by the test-area method: Gloor et
// al., J. Chem. Phys. 123, 134703, 2005): x and y of every vertex and the box scaled by
// 1 + epsilon and by 1 - epsilon, heights unchanged, and the energy change of each. Every vertex's
// geometry and field are recomputed at the scaled positions (the same formulas as the sampler);
// a scaled state that breaks a hard constraint (tether, bead overlap, fold) gets dE = +inf
// (weight 0). Read-only; one team per replica, vertices in order (the same bits on any thread
// count). The field at a scaled vertex sums the fields whose hosts the unscaled host index puts
// within r_c / (1 - epsilon) of it (all fields in field order for exact sums): O(N r_c^2).
#include "scaled_energy.hpp"

namespace memtube {

template <class Batch, class State, class OutputView>
struct TestAreaEnergies {
  Batch batch;
  State state;
  MoveConstraints limits;
  Real epsilon;
  OutputView out;  // out(r, 0) = dE(+epsilon), out(r, 1) = dE(-epsilon)

  // Energy of replica r with xy scaled by `scale`; false if a hard constraint breaks. The field
  // reach covers the largest shrink the method allows.
  KOKKOS_INLINE_FUNCTION bool scaled_energy(int r, Real scale, Real& energy) const {
    const Real cutoff = batch.field_cutoff(r);
    const Real reach = cutoff > 0 ? cutoff / (1 - kMaxTestAreaEpsilon) + 1e-6 : Real(1e30);
    return scaled_replica_energy(batch, state, limits, r, scale, reach, energy);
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
