#include "memtube/window_exchange.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "kernels/random.hpp"
#include "memtube/backends.hpp"
#include "memtube/geometry.hpp"
#include "memtube/staged_insertion.hpp"

namespace memtube {

WindowLadder::WindowLadder(std::vector<double> couplings, std::vector<int> replicas, std::uint32_t ladder_key)
    : lambdas(std::move(couplings)),
      replica_of_window(replicas),
      attempts(lambdas.size() > 0 ? lambdas.size() - 1 : 0, 0),
      accepts(attempts.size(), 0),
      last_end(replicas.size(), -1),
      members(replicas),
      round_trips(replicas.size(), 0),
      key(ladder_key) {
  if (lambdas.size() != replica_of_window.size() || lambdas.size() < 2)
    throw std::invalid_argument("a window ladder needs one replica per coupling and at least two windows");
  for (std::size_t k = 1; k < lambdas.size(); ++k)
    if (!(lambdas[k] > lambdas[k - 1])) throw std::invalid_argument("window couplings must increase");
}

template <class ExecutionSpace>
void exchange_windows(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                      std::vector<WindowLadder>& ladders, std::uint64_t seed, std::int64_t event) {
  const TestFieldSample sample = test_field_sample(exec, batch);
  auto strength = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.protein_strength);
  const auto test_field = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.test_field);
  for (WindowLadder& ladder : ladders) {
    const int windows = static_cast<int>(ladder.lambdas.size());
    for (int k = static_cast<int>(event % 2); k + 1 < windows; k += 2) {
      const int i = ladder.replica_of_window[k], j = ladder.replica_of_window[k + 1];
      const double lo = ladder.lambdas[k], hi = ladder.lambdas[k + 1];
      const double d =
          window_energy(sample.a[i], sample.b[i], hi) + window_energy(sample.a[j], sample.b[j], lo) -
          window_energy(sample.a[i], sample.b[i], lo) - window_energy(sample.a[j], sample.b[j], hi);
      const RandomStream random{seed, ladder.key, static_cast<std::uint32_t>(event)};
      const double u =
          uniform_open(random.words(RandomPhase::window_exchanges, static_cast<std::uint32_t>(k), 0, 0)[0]);
      ++ladder.attempts[k];
      if (!(d <= 0 || u < std::exp(-d))) continue;
      ++ladder.accepts[k];
      std::swap(ladder.replica_of_window[k], ladder.replica_of_window[k + 1]);
      strength(i, test_field(i)) = hi;
      strength(j, test_field(j)) = lo;
    }
    // Round trips of each member: window 0 after having been at the top.
    for (int k : {0, windows - 1}) {
      const int replica = ladder.replica_of_window[k];
      for (std::size_t m = 0; m < ladder.members.size(); ++m) {
        if (ladder.members[m] != replica) continue;
        if (k == 0 && ladder.last_end[m] == windows - 1) ++ladder.round_trips[m];
        ladder.last_end[m] = k;
      }
    }
  }
  // Every event recomputes every replica (swapped or not), so that a replica's trajectory does not
  // depend on what happened in other ladders of the batch.
  Kokkos::deep_copy(exec, batch.protein_strength, strength);
  compute_geometry(exec, batch);
}

template <class ExecutionSpace>
void apply_window_couplings(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                            const std::vector<WindowLadder>& ladders) {
  auto strength = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.protein_strength);
  const auto test_field = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch.test_field);
  for (const WindowLadder& ladder : ladders)
    for (std::size_t k = 0; k < ladder.lambdas.size(); ++k) {
      const int r = ladder.replica_of_window[k];
      if (test_field(r) < 0) throw std::invalid_argument("a ladder replica has no test field");
      strength(r, test_field(r)) = ladder.lambdas[k];
    }
  Kokkos::deep_copy(exec, batch.protein_strength, strength);
  compute_geometry(exec, batch);
}

#define MEMTUBE_INSTANTIATE_WINDOW_EXCHANGE(SPACE)                                                \
  template void exchange_windows<SPACE>(const SPACE&, const ReplicaBatch<SPACE>&,                 \
                                        std::vector<WindowLadder>&, std::uint64_t, std::int64_t); \
  template void apply_window_couplings<SPACE>(const SPACE&, const ReplicaBatch<SPACE>&,           \
                                              const std::vector<WindowLadder>&);
MEMTUBE_INSTANTIATE(MEMTUBE_INSTANTIATE_WINDOW_EXCHANGE)

}  // namespace memtube
