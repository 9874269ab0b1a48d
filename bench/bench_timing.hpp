#pragma once
// Wall seconds of `steps` MC steps of a sampler, fenced (the benchmarks' manual timing).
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

}  // namespace memtube::bench
