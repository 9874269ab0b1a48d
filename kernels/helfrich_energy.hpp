#pragma once
// Discrete Canham-Helfrich energy of one vertex (docs/method.md section 3):
// E_v = { (kappa/2) (C1 + C2 - H0_v)^2 + sigma_bare } A_v.
#include <Kokkos_Macros.hpp>
#include "memtube/types.hpp"

namespace memtube {

struct BendingParameters {
  Real kappa;       // bending rigidity (kT)
  Real sigma_bare;  // bare surface tension (kT / a0^2)
};

KOKKOS_INLINE_FUNCTION Real vertex_energy(const BendingParameters& p, Real curvature_sum,
                                          Real spontaneous_curvature, Real area) {
  const Real mismatch = curvature_sum - spontaneous_curvature;
  return (0.5 * p.kappa * mismatch * mismatch + p.sigma_bare) * area;
}

}  // namespace memtube
