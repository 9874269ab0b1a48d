#pragma once
// Samples of a staged-insertion window (docs/analysis.md, staged insertion): the replica's test
// field of strength lambda sits on vertex s; with h_v its unit-strength field and m_v = C1 + C2 -
// H0_v^others (H0 without the test field), the energy at any coupling lambda' of the same state is
// E(lambda') = E_others + lambda'^2 a - 2 lambda' b, a = sum_v (kappa/2) A_v h_v^2,
// b = sum_v (kappa/2) A_v h_v m_v, and the share of the vertices with H >= cut (the tubular
// fraction F_t). Read-only; one team per replica, vertices in order.
#include "widom_insertion.hpp"

namespace memtube {

template <class Batch, class RealView>
struct TestFieldCouplings {
  Batch batch;
  RealView out;  // (R, 4): a, b, H at the test field's host (NaN without one), tubular fraction
  Real cut;

  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member& member) const {
    const int r = member.league_rank();
    Kokkos::single(Kokkos::PerTeam(member), [&]() {
      int tubular = 0;
      for (int v = 0; v < batch.vertex_count; ++v) tubular += batch.mean_curvature(r, v) >= cut;
      out(r, 3) = static_cast<Real>(tubular) / batch.vertex_count;
      const int field = batch.test_field(r);
      if (field < 0) {
        for (int k = 0; k < 3; ++k) out(r, k) = Kokkos::Experimental::quiet_NaN_v<Real>;
        return;
      }
      const int site = batch.protein_vertex(r, field);
      const Real lambda = batch.protein_strength(r, field);
      Real a = 0, b = 0;
      visit_test_field(batch, r, site, [&](Real weight, Real h, Real mismatch) {
        a += weight * h * h;
        b += weight * h * (mismatch + lambda * h);  // the test field's own lambda h is not "others"
      });
      out(r, 0) = a;
      out(r, 1) = b;
      out(r, 2) = batch.mean_curvature(r, site);
    });
  }
};

}  // namespace memtube
