// Bump moves (kernels/bump_move.hpp) on R replicas of the 30 x 30 membrane (kappa 20, n_P = 14,
// C0 = 0.8, eps^2 = 6.3, exact field sums): what two bump moves add to a full MC step (N vertex
// moves, 3N flips, field moves), from two copies of the same membranes timed interleaved in the
// same run (bump_moves_per_step), and their acceptance at radius range(1) / 10 a0 and largest
// height change range(2) / 100 a0.
#include <benchmark/benchmark.h>

#include "bench_membranes.hpp"
#include "bench_timing.hpp"
#include "memtube/sampler.hpp"

namespace {

using Exec = Kokkos::DefaultExecutionSpace;
void BumpMoveCost(benchmark::State& state) {
  const int replicas = static_cast<int>(state.range(0));
  auto setups = memtube::bench::benchmark_membranes(replicas, 14, 0.05);
  for (auto& s : setups) s.parameters.c0 = 0.8;
  const Exec exec;
  memtube::SamplerSettings plain;
  plain.energy_check_interval = 0;
  memtube::SamplerSettings bumped = plain;
  bumped.bump_moves = 2;
  bumped.bump_radius = state.range(1) / 10.0;
  bumped.bump_amplitude = state.range(2) / 100.0;
  memtube::Sampler<Exec> without(exec, memtube::make_replica_batch(exec, setups), plain);
  memtube::Sampler<Exec> with(exec, memtube::make_replica_batch(exec, setups), bumped);
  const memtube::bench::PairedSeconds seconds = memtube::bench::time_interleaved(state, without, with, exec);
  const memtube::MoveStatistics stats = with.statistics();
  double attempts = 0, accepts = 0;
  for (int r = 0; r < replicas; ++r) {
    attempts += stats.count(r, memtube::bump_attempts);
    accepts += stats.count(r, memtube::bump_accepts);
  }
  state.counters["steps_per_s_per_replica"] = seconds.steps / seconds.with;
  // What two bump moves add to a full MC step, as a fraction of the step without them.
  state.counters["bump_moves_per_step"] = seconds.with / seconds.without - 1;
  state.counters["bump_acceptance"] = attempts > 0 ? accepts / attempts : 0;
}
}  // namespace

BENCHMARK(BumpMoveCost)
    ->Args({8, 40, 30})
    ->Args({8, 30, 60})
    ->Args({8, 30, 120})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
