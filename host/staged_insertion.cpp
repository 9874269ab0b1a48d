#include "memtube/staged_insertion.hpp"

#include "kernels/staged_insertion.hpp"
#include "memtube/backends.hpp"

namespace memtube {

template <class ExecutionSpace>
TestFieldSample test_field_sample(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                                  Real curvature_cut) {
  using RealView = Kokkos::View<Real* [4], Kokkos::LayoutRight, typename ExecutionSpace::memory_space>;
  const int R = batch.replica_count;
  RealView couplings("memtube::test_field_couplings", R);
  Kokkos::parallel_for(
      "memtube::test_field_couplings", Kokkos::TeamPolicy<ExecutionSpace>(exec, R, Kokkos::AUTO),
      TestFieldCouplings<ReplicaBatch<ExecutionSpace>, RealView>{batch, couplings, curvature_cut});
  const auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), couplings);
  TestFieldSample out;
  for (int r = 0; r < R; ++r) {
    out.a.push_back(host(r, 0));
    out.b.push_back(host(r, 1));
    out.host_curvature.push_back(host(r, 2));
    out.tubular_fraction.push_back(host(r, 3));
  }
  return out;
}

#define MEMTUBE_INSTANTIATE_TEST_FIELD(SPACE) \
  template TestFieldSample test_field_sample<SPACE>(const SPACE&, const ReplicaBatch<SPACE>&, Real);
MEMTUBE_INSTANTIATE(MEMTUBE_INSTANTIATE_TEST_FIELD)

}  // namespace memtube
