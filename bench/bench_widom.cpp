// Batched Widom insertions (kernel memtube::widom) on R replicas of the side x side membrane with
// 14 fields per 900 vertices, 20 insertions per replica per sample, exact field sums or the cutoff
// with field columns: insertions per second over all replicas (host copies of the results
// included, as in a run).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <utility>

#include "bench_membranes.hpp"
#include "memtube/sampler.hpp"
#include "memtube/widom_insertion.hpp"

namespace {

using Exec = Kokkos::DefaultExecutionSpace;

// Args: replicas, side (side x side vertices). `near`: the field cutoff r_c = 4.3 eps and the
// sampler's field columns (an insertion visits the vertices within r_c); otherwise exact sums
// over all N.
void run_insertions(benchmark::State& state, bool near) {
  const int replicas = static_cast<int>(state.range(0)), side = static_cast<int>(state.range(1));
  constexpr int insertions = 20;
  const int fields = 14 * side * side / 900;
  const auto setups =
      memtube::bench::benchmark_membranes(replicas, fields, 0.1, near ? 4.3 * std::sqrt(6.3) : 0.0, side);
  const Exec exec;
  memtube::SamplerSettings settings;
  memtube::Sampler<Exec> sampler(exec, memtube::make_replica_batch(exec, setups), settings);
  std::int64_t step = 0, done = 0;
  double seconds = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const auto sample = near ? memtube::widom_sample(sampler, 7, step++, 0, insertions)
                             : memtube::widom_sample(exec, sampler.batch(), 7, step++, 0, insertions);
    benchmark::DoNotOptimize(sample.energy.data());
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.SetIterationTime(elapsed);
    seconds += elapsed;
    done += static_cast<std::int64_t>(replicas) * insertions;
  }
  state.counters["insertions_per_s"] = done / seconds;
}

void WidomInsertions(benchmark::State& state) { run_insertions(state, false); }
void WidomInsertionsCutoff(benchmark::State& state) { run_insertions(state, true); }

// Batches of 30 x 30 and single membranes of 1e4 and 4e4 vertices.
void sizes(benchmark::internal::Benchmark* b) {
  for (const auto& [replicas, side] : {std::pair{1, 30}, {16, 30}, {64, 30}, {1, 100}, {1, 200}})
    b->Args({replicas, side});
}
BENCHMARK(WidomInsertions)->Apply(sizes)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(WidomInsertionsCutoff)->Apply(sizes)->UseManualTime()->Unit(benchmark::kMillisecond);
#if defined(KOKKOS_ENABLE_CUDA)
BENCHMARK(WidomInsertions)
    ->Args({1024, 30})
    ->Args({16384, 30})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(WidomInsertionsCutoff)
    ->Args({1024, 30})
    ->Args({16384, 30})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
#endif

}  // namespace
