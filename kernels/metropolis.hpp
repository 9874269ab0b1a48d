#pragma once
#include <Kokkos_Core.hpp>

#include "memtube/types.hpp"

namespace memtube {

// Metropolis acceptance min(1, exp(-dE)) with kT = 1; `uniform` in (0, 1).
KOKKOS_INLINE_FUNCTION bool metropolis_accepts(Real energy_change, Real uniform) {
  return energy_change <= 0 || uniform < Kokkos::exp(-energy_change);
}

}  // namespace memtube
