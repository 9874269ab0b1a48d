// Box moves at constant frame tension (kernels/box_move.hpp) on R replicas of the 30 x 30
// membrane (kappa 20, n_P = 14, C0 = 0.8, eps^2 = 6.3, exact field sums): what one box move adds
// to a full MC step (N vertex moves, 3N flips, field moves), from two copies of the same
// membranes timed interleaved in the same run (box_move_per_step), and the acceptance at the
// frame tension tau = range(1) / 100 kT/a0^2 and the step box_log_area_step = range(2) / 1e4
// (the largest, 0.018, breaks some tether of a 30 x 30 membrane nearly every time).
#include <benchmark/benchmark.h>

#include "bench_membranes.hpp"
#include "bench_timing.hpp"
#include "memtube/sampler.hpp"

namespace {

using Exec = Kokkos::DefaultExecutionSpace;

void BoxMoveCost(benchmark::State& state) {
  const int replicas = static_cast<int>(state.range(0));
  const double tau = state.range(1) / 100.0;
  auto setups = memtube::bench::benchmark_membranes(replicas, 14, 0.05);
  for (auto& s : setups) s.parameters.frame_tension = tau;
  const Exec exec;
  memtube::SamplerSettings plain;
  plain.energy_check_interval = 0;
  memtube::SamplerSettings boxed = plain;
  boxed.box_moves = 1;
  boxed.box_log_area_step = state.range(2) / 1e4;
  // Two copies of the same membranes: full MC steps without and with one box move each (the
  // latter's decomposition sized for the box floor, a cost of box moves too).
  memtube::Sampler<Exec> without(exec, memtube::make_replica_batch(exec, setups), plain);
  memtube::Sampler<Exec> with(exec, memtube::make_replica_batch(exec, setups), boxed);
  const memtube::bench::PairedSeconds seconds = memtube::bench::time_interleaved(state, without, with, exec);
  const memtube::MoveStatistics stats = with.statistics();
  double attempts = 0, accepts = 0;
  for (int r = 0; r < replicas; ++r) {
    attempts += stats.count(r, memtube::box_attempts);
    accepts += stats.count(r, memtube::box_accepts);
  }
  state.counters["steps_per_s_per_replica"] = seconds.steps / seconds.with;
  // What one box move adds to a full MC step, as a fraction of the step without it.
  state.counters["box_move_per_step"] = seconds.with / seconds.without - 1;
  state.counters["box_acceptance"] = attempts > 0 ? accepts / attempts : 0;
}
}  // namespace

BENCHMARK(BoxMoveCost)
    ->Args({1, 0, 10})
    ->Args({16, 0, 180})
    ->Args({16, 0, 30})
    ->Args({16, 0, 10})
    ->Args({16, 0, 3})
    ->Args({16, 10, 10})
    ->Args({16, 50, 10})
    ->Args({16, 100, 10})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
