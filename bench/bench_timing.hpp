#pragma once
// The benchmarks' manual timing: wall seconds of MC steps, fenced, and two samplers timed in turn.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>

#include "memtube/sampler.hpp"

namespace memtube::bench {

template <class Exec>
double seconds_of(Sampler<Exec>& sampler, const Exec& exec, std::int64_t steps) {
  const auto start = std::chrono::steady_clock::now();
  sampler.run(steps);
  exec.fence();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Two samplers of the same membranes, one with the move under test, stepped `chunk` steps each
// in turn for every benchmark iteration (so both see the same machine load); the iteration's time
// is the second one's. Both first leave the perfect lattice behind (200 steps), and the second's
// move statistics count from there.
struct PairedSeconds {
  double without = 0, with = 0;
  std::int64_t steps = 0;
};

template <class Exec>
PairedSeconds time_interleaved(benchmark::State& state, Sampler<Exec>& without, Sampler<Exec>& with,
                               const Exec& exec, int chunk = 10) {
  without.run(200);
  with.run(200);
  with.reset_statistics();
  PairedSeconds out;
  for (auto _ : state) {
    out.without += seconds_of(without, exec, chunk);
    const double elapsed = seconds_of(with, exec, chunk);
    out.with += elapsed;
    out.steps += chunk;
    state.SetIterationTime(elapsed);
  }
  return out;
}

}  // namespace memtube::bench
