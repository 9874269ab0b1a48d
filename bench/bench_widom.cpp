// Batched Widom insertions (kernel memtube::widom) on R replicas of the 30 x 30 membrane with
// n_P = 14 fields, 20 insertions per replica per sample, exact field sums: insertions per second
// over all replicas (host copies of the results included, as in a run).
#include <benchmark/benchmark.h>

#include <chrono>

#include "bench_membranes.hpp"
#include "memtube/sampler.hpp"
#include "memtube/widom_insertion.hpp"

namespace {

using Exec = Kokkos::DefaultExecutionSpace;

void WidomInsertions(benchmark::State& state) {
  const int replicas = static_cast<int>(state.range(0));
  constexpr int insertions = 20;
  const auto setups = memtube::bench::benchmark_membranes(replicas, 14, 0.1);
  const Exec exec;
  memtube::SamplerSettings settings;
  memtube::Sampler<Exec> sampler(exec, memtube::make_replica_batch(exec, setups), settings);
  std::int64_t step = 0, done = 0;
  double seconds = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const auto sample = memtube::widom_sample(exec, sampler.batch(), 7, step++, 0, insertions);
    benchmark::DoNotOptimize(sample.energy.data());
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.SetIterationTime(elapsed);
    seconds += elapsed;
    done += static_cast<std::int64_t>(replicas) * insertions;
  }
  state.counters["insertions_per_s"] = done / seconds;
}

BENCHMARK(WidomInsertions)->Arg(1)->Arg(16)->Arg(64)->UseManualTime()->Unit(benchmark::kMillisecond);
#if defined(KOKKOS_ENABLE_CUDA)
BENCHMARK(WidomInsertions)->Arg(1024)->Arg(16384)->UseManualTime()->Unit(benchmark::kMillisecond);
#endif

}  // namespace
