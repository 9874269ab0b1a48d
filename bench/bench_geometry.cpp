// Full geometry + field + energy recomputation (memtube::vertex_geometry) over R replicas of the
// 30 x 30 membrane with 14 fields: vertices per second.
#include <benchmark/benchmark.h>

#include <chrono>

#include "bench_membranes.hpp"
#include "memtube/geometry.hpp"

namespace {

using Exec = Kokkos::DefaultExecutionSpace;

void Geometry(benchmark::State& state) {
  const int replicas = static_cast<int>(state.range(0));
  const auto setups = memtube::bench::benchmark_membranes(replicas, 14, 0.1);
  const Exec exec;
  const auto batch = memtube::make_replica_batch(exec, setups);
  memtube::compute_geometry(exec, batch);  // warm-up
  exec.fence();
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    memtube::compute_geometry(exec, batch);
    exec.fence();
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const double vertices = static_cast<double>(replicas) * batch.vertex_count;
  state.counters["vertices_per_s"] =
      benchmark::Counter(vertices, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["replicas"] = replicas;
}

BENCHMARK(Geometry)->Arg(1)->Arg(16)->Arg(256)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace
