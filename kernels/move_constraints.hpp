#pragma once
// Hard constraints shared by every move, copied from SamplerSettings into kernels.
#include <Kokkos_Macros.hpp>
#include "memtube/sampler_settings.hpp"

namespace memtube {

struct MoveConstraints {
  Real min_tether_squared, max_tether_squared, bead_diameter_squared, fold_limit;
  int min_degree, max_degree;

  static MoveConstraints from(const SamplerSettings& s) {
    return {s.min_tether_squared, s.max_tether_squared, s.bead_diameter_squared,
            s.fold_limit,         s.min_degree,         s.max_degree};
  }
  KOKKOS_INLINE_FUNCTION bool tether_ok(Real length_squared) const {
    return length_squared > min_tether_squared && length_squared < max_tether_squared;
  }
};

}  // namespace memtube
