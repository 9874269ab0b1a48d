#pragma once
// Spontaneous-curvature field of the proteins (docs/method.md section 3): each protein carries a
// Gaussian field C0 exp(-d^2 / (2 eps^2)) centred on the vertex that hosts it, with d the 3D
// distance under the minimum image in x and y.
#include "periodic_box.hpp"

namespace memtube {

struct FieldShape {
  Real c0;                  // field strength C0 (1/a0)
  Real minus_half_inverse;  // -1 / (2 eps^2), eps^2 the field width squared (a0^2)
  Real cutoff_squared;      // pairs beyond it contribute nothing; <= 0 means exact (no cutoff)

  KOKKOS_INLINE_FUNCTION FieldShape(Real c0_, Real epsilon2, Real cutoff_squared_)
      : c0(c0_), minus_half_inverse(-0.5 / epsilon2), cutoff_squared(cutoff_squared_) {}
};

KOKKOS_INLINE_FUNCTION Real field_contribution(const FieldShape& shape, Real distance_squared) {
  if (shape.cutoff_squared > 0 && distance_squared >= shape.cutoff_squared) return 0;
  return shape.c0 * Kokkos::exp(distance_squared * shape.minus_half_inverse);
}

// H0 at point r from the fields hosted at `host_positions(protein)`, each of amplitude
// strength(protein) C0, summed in protein order.
template <class HostPositionOf, class StrengthOf>
KOKKOS_INLINE_FUNCTION Real spontaneous_curvature_at(const Vec3& r, const FieldShape& shape,
                                                     const PeriodicBox& box, int protein_count,
                                                     const HostPositionOf& host_position,
                                                     const StrengthOf& strength) {
  Real h0 = 0;
  for (int p = 0; p < protein_count; ++p) {
    const Vec3 d = box.minimum_image(r - host_position(p));
    h0 += strength(p) * field_contribution(shape, norm_squared(d));
  }
  return h0;
}

}  // namespace memtube
