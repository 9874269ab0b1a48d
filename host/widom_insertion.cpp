#include "memtube/widom_insertion.hpp"

#include <stdexcept>

#include "kernels/widom_insertion.hpp"
#include "memtube/backends.hpp"
#include "memtube/sampler.hpp"

namespace memtube {

namespace {

// `state` null: every insertion sums over all N vertices.
template <class ExecutionSpace>
WidomSample sample_insertions(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                              const SamplerState<ExecutionSpace>* state, std::uint64_t seed,
                              std::int64_t step, int sample, int insertions) {
  if (insertions < 1 || insertions > batch.vertex_count) {
    throw std::invalid_argument("widom insertions must be in [1, N]");
  }
  using Memory = typename ExecutionSpace::memory_space;
  using IntView = Kokkos::View<int**, Kokkos::LayoutRight, Memory>;
  using RealView = Kokkos::View<Real**, Kokkos::LayoutRight, Memory>;
  const int R = batch.replica_count;
  IntView sites("memtube::widom_sites", R, insertions), occupied("memtube::widom_occupied", R, insertions);
  RealView energy("memtube::widom_energy", R, insertions),
      curvature("memtube::widom_curvature", R, insertions);
  using State = SamplerState<ExecutionSpace>;
  Kokkos::parallel_for("memtube::widom", Kokkos::TeamPolicy<ExecutionSpace>(exec, R, Kokkos::AUTO),
                       WidomInsertions<ReplicaBatch<ExecutionSpace>, State, IntView, RealView>{
                           batch, state ? *state : State{}, state != nullptr, seed, step, sample, insertions,
                           sites, occupied, energy, curvature});
  auto copy_int = [](const IntView& v) {
    const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
    return std::vector<int>(h.data(), h.data() + h.size());
  };
  auto copy_real = [](const RealView& v) {
    const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
    return std::vector<Real>(h.data(), h.data() + h.size());
  };
  WidomSample out;
  out.replica_count = R;
  out.insertions = insertions;
  out.sites = copy_int(sites);
  out.occupied = copy_int(occupied);
  out.energy = copy_real(energy);
  out.site_curvature = copy_real(curvature);
  return out;
}

}  // namespace

template <class ExecutionSpace>
WidomSample widom_sample(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                         std::uint64_t seed, std::int64_t step, int sample, int insertions) {
  return sample_insertions<ExecutionSpace>(exec, batch, nullptr, seed, step, sample, insertions);
}

template <class ExecutionSpace>
WidomSample widom_sample(const Sampler<ExecutionSpace>& sampler, std::uint64_t seed, std::int64_t step,
                         int sample, int insertions) {
  return sample_insertions(sampler.execution_space(), sampler.batch(), &sampler.state(), seed, step, sample,
                           insertions);
}

template <class ExecutionSpace>
std::vector<Real> insertion_energies(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                                     const std::vector<int>& sites) {
  if (static_cast<int>(sites.size()) != batch.replica_count)
    throw std::invalid_argument("one site per replica");
  using Memory = typename ExecutionSpace::memory_space;
  Kokkos::View<int*, Memory> device_sites("memtube::sites", sites.size());
  Kokkos::View<Real*, Memory> energy("memtube::energy", sites.size());
  auto host_sites = Kokkos::create_mirror_view(Kokkos::HostSpace(), device_sites);
  for (std::size_t r = 0; r < sites.size(); ++r) host_sites(r) = sites[r];
  Kokkos::deep_copy(exec, device_sites, host_sites);
  const auto b = batch;
  Kokkos::parallel_for(
      "memtube::widom_at", Kokkos::RangePolicy<ExecutionSpace>(exec, 0, batch.replica_count),
      KOKKOS_LAMBDA(const int r) { energy(r) = insertion_energy(b, r, device_sites(r)); });
  const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), energy);
  return std::vector<Real>(h.data(), h.data() + h.size());
}

#define MEMTUBE_INSTANTIATE_WIDOM(SPACE)                                                                   \
  template WidomSample widom_sample(const SPACE&, const ReplicaBatch<SPACE>&, std::uint64_t, std::int64_t, \
                                    int, int);                                                             \
  template WidomSample widom_sample(const Sampler<SPACE>&, std::uint64_t, std::int64_t, int, int);         \
  template std::vector<Real> insertion_energies(const SPACE&, const ReplicaBatch<SPACE>&,                  \
                                                const std::vector<int>&);
MEMTUBE_INSTANTIATE(MEMTUBE_INSTANTIATE_WIDOM)

}  // namespace memtube
