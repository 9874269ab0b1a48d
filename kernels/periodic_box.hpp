#pragma once
// Minimum image in x and y for the axes that are periodic; z is never wrapped.
#include "vec3.hpp"

namespace memtube {

struct PeriodicBox {
  Real length_x = 0, length_y = 0;
  bool periodic_x = false, periodic_y = false;

  KOKKOS_INLINE_FUNCTION Vec3 minimum_image(Vec3 d) const {
    if (periodic_x) d.x -= length_x * Kokkos::floor(d.x / length_x + 0.5);
    if (periodic_y) d.y -= length_y * Kokkos::floor(d.y / length_y + 0.5);
    return d;
  }
};

}  // namespace memtube
