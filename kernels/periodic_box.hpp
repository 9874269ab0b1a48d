#pragma once
// Minimum image in x and y for the axes that are periodic; z is never wrapped.
#include "vec3.hpp"

namespace memtube {

// x wrapped into [0, length). Points at most one box length outside need one compare and one
// add (floor is a library call on CPUs without SSE4.1); the same arithmetic as the general
// x - L floor(x / L) in that range, so results do not depend on the path.
KOKKOS_INLINE_FUNCTION Real wrap_coordinate(Real x, Real length) {
  if (x >= 0) {
    if (x < length) return x;
    if (x < 2 * length) return x - length;
  } else if (x >= -length) {
    return x + length;
  }
  return x - length * Kokkos::floor(x / length);
}

// floor(x) as an int for |x| < 2^31, without the library call.
KOKKOS_INLINE_FUNCTION int floor_to_int(Real x) {
  const int i = static_cast<int>(x);  // truncates towards zero
  return x < i ? i - 1 : i;
}

struct PeriodicBox {
  Real length_x = 0, length_y = 0;
  bool periodic_x = false, periodic_y = false;
  Real inverse_x = 0, inverse_y = 0;  // 1 / length: a multiply instead of a divide per image

  KOKKOS_INLINE_FUNCTION PeriodicBox() = default;
  KOKKOS_INLINE_FUNCTION PeriodicBox(Real lx, Real ly, bool px, bool py)
      : length_x(lx),
        length_y(ly),
        periodic_x(px),
        periodic_y(py),
        inverse_x(px ? 1.0 / lx : 0.0),
        inverse_y(py ? 1.0 / ly : 0.0) {}

  KOKKOS_INLINE_FUNCTION Vec3 minimum_image(Vec3 d) const {
    if (periodic_x) d.x = nearest_image(d.x, length_x, inverse_x);
    if (periodic_y) d.y = nearest_image(d.y, length_y, inverse_y);
    return d;
  }

  // Differences of positions inside the box lie in (-L, L) and need at most one shift by L; a
  // compare and a subtract are much cheaper than floor on CPUs without SSE4.1 rounding (floor was
  // 17 % of the instructions of an MC step). Larger differences take the general formula.
  KOKKOS_INLINE_FUNCTION static Real nearest_image(Real d, Real length, Real inverse) {
    const Real half = 0.5 * length;
    if (d > half) {
      d -= length;
    } else if (d < -half) {
      d += length;
    } else {
      return d;
    }
    if (d > half || d < -half) d -= length * Kokkos::floor(d * inverse + 0.5);
    return d;
  }
};

}  // namespace memtube
