// Full MC steps (N vertex moves, 3N link flips, protein moves) on R replicas of the 30 x 30
// membrane, kappa = 20, C0 = 0.8, eps^2 = 6.3, n_P = 14 (Sweep/R), and without proteins
// (SweepNoProteins/R), and with the field cut off at 4.3 eps (SweepCutoff/R). Counters are totals
// over all replicas.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "bench_membranes.hpp"
#include "memtube/sampler.hpp"

namespace {

using Exec = Kokkos::DefaultExecutionSpace;

void run_sweeps(benchmark::State& state, int proteins, double field_cutoff, int side = 30, int warm_up = 0) {
  const int replicas = static_cast<int>(state.range(0));
  const auto setups = memtube::bench::benchmark_membranes(replicas, proteins, 0.05, field_cutoff, side);
  // About 18000 vertex attempts per replica per iteration, at least 2 steps.
  const int chunk = std::max(2, 20 * 900 / (side * side));
  const Exec exec;
  memtube::SamplerSettings settings;
  settings.energy_check_interval = 0;
  memtube::Sampler<Exec> sampler(exec, memtube::make_replica_batch(exec, setups), settings);
  // Leave the perfect lattice behind (warm_up 0: 200 steps at 30 x 30, fewer on larger membranes).
  sampler.run(warm_up > 0 ? warm_up : std::max(20, 200 * 900 / (side * side)));
  sampler.reset_statistics();
  std::int64_t steps = 0;
  double seconds = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    sampler.run(chunk);
    exec.fence();
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.SetIterationTime(elapsed);
    seconds += elapsed;
    steps += chunk;
  }
  const memtube::MoveStatistics stats = sampler.statistics();
  double vertex_exits = 0, flip_exits = 0, vertex_tries = 0, vertex_taken = 0, flip_tries = 0, flip_taken = 0,
         exchange_tries = 0, exchange_taken = 0;
  for (int r = 0; r < replicas; ++r) {
    vertex_tries += stats.count(r, memtube::vertex_attempts) + stats.count(r, memtube::host_move_attempts);
    vertex_taken += stats.count(r, memtube::vertex_accepts) + stats.count(r, memtube::host_move_accepts);
    flip_tries += stats.count(r, memtube::flip_attempts);
    vertex_exits += stats.count(r, memtube::vertex_cell_exits);
    flip_exits += stats.count(r, memtube::flip_cell_exits);
    flip_taken += stats.count(r, memtube::flip_accepts);
    exchange_tries += stats.count(r, memtube::exchange_attempts);
    exchange_taken += stats.count(r, memtube::exchange_accepts);
  }
  state.counters["vertex_attempts_per_s"] = vertex_tries / seconds;
  state.counters["flip_attempts_per_s"] = flip_tries / seconds;
  state.counters["steps_per_s_per_replica"] = steps / seconds;
  state.counters["vertex_acceptance"] = vertex_taken / vertex_tries;
  state.counters["flip_acceptance"] = flip_taken / flip_tries;
  state.counters["vertex_cell_exit_fraction"] = vertex_exits / vertex_tries;
  state.counters["flip_cell_exit_fraction"] = flip_exits / flip_tries;
  state.counters["exchange_acceptance"] = exchange_tries > 0 ? exchange_taken / exchange_tries : 0;
  state.counters["bytes_per_replica"] = static_cast<double>(sampler.memory_bytes()) / replicas;
}

// Exact field sums (the default) and the r_c = 4.3 eps cutoff docs/method.md allows.
void Sweep(benchmark::State& state) { run_sweeps(state, 14, 0.0); }
void SweepCutoff(benchmark::State& state) { run_sweeps(state, 14, 4.3 * std::sqrt(6.3)); }
void SweepNoProteins(benchmark::State& state) { run_sweeps(state, 0, 0.0); }
// One large membrane (issue "large membranes"): side x side vertices, 600 fields per 4e4
// vertices (C0 0.8, eps^2 6.3, r_c = 4.3 eps), the automatic checkerboard (8 x 8 cells at 200 x
// 200, protein phase on it) and a team of all threads; per-attempt cost against the 30 x 30
// batch and bytes per vertex. SweepLargeNoProteins: the same membrane without fields (16 x 14
// cells at 200 x 200). Arguments: replicas, side, warm-up steps. The cost of an attempt depends
// on the state (a membrane 20 steps from the lattice accepts 12x more field exchanges than one
// that had 200), so the per-attempt comparison uses the batch's 200 (bench/per_attempt.sh);
// SweepLarge/1/100/20 keeps the short warm-up for contrast. bench/thread_scaling.sh gives the
// 2-thread / 1-thread ratio.
void SweepLarge(benchmark::State& state) {
  const int side = static_cast<int>(state.range(1));
  run_sweeps(state, static_cast<int>(600LL * side * side / 40000), 4.3 * std::sqrt(6.3), side,
             static_cast<int>(state.range(2)));
  state.counters["bytes_per_vertex"] = state.counters["bytes_per_replica"] / (double(side) * side);
}
void SweepLargeNoProteins(benchmark::State& state) {
  const int side = static_cast<int>(state.range(1));
  run_sweeps(state, 0, 0.0, side, static_cast<int>(state.range(2)));
  state.counters["bytes_per_vertex"] = state.counters["bytes_per_replica"] / (double(side) * side);
}

BENCHMARK(Sweep)->Arg(1)->Arg(4)->Arg(16)->Arg(64)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(SweepCutoff)->Arg(1)->Arg(16)->Arg(64)->UseManualTime()->Unit(benchmark::kMillisecond);
#if defined(KOKKOS_ENABLE_CUDA)
// A GPU fills only with thousands of replicas (bench/gpu_check.sh).
BENCHMARK(Sweep)->Arg(256)->Arg(1024)->Arg(4096)->Arg(16384)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(SweepCutoff)
    ->Arg(256)
    ->Arg(1024)
    ->Arg(4096)
    ->Arg(16384)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
#endif
BENCHMARK(SweepNoProteins)->Arg(1)->Arg(16)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(SweepLarge)
    ->Args({1, 30, 200})
    ->Args({1, 100, 20})
    ->Args({1, 100, 200})
    ->Args({1, 200, 200})
    ->Args({1, 400, 200})
    ->Iterations(5)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(SweepLargeNoProteins)
    ->Args({1, 30, 200})
    ->Args({1, 200, 200})
    ->Iterations(5)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
