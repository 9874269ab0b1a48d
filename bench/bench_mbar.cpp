// MBAR (host/analysis/mbar.cpp) on a synthetic staged-insertion ladder shaped like the C0 = 0.8
// runs: K windows lambda_k = k / (K - 1), reduced energies lambda^2 a - 2 lambda b with a = 125
// and b ~ N(60 lambda, 8) in window k, `per_window` samples each; solved from f = 0, as
// `memtube analyze` does for a point estimate. Samples per second of one solve.
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>

#include "memtube/mbar.hpp"

namespace {

void solve_ladder(benchmark::State& state) {
  const int windows = static_cast<int>(state.range(0)), per_window = static_cast<int>(state.range(1));
  std::mt19937_64 engine(1);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd u(windows, windows * per_window);
  for (int k = 0; k < windows; ++k)
    for (int i = 0; i < per_window; ++i) {
      const double b = 60.0 * k / (windows - 1) + 8 * normal(engine);
      for (int j = 0; j < windows; ++j) {
        const double lambda = double(j) / (windows - 1);
        u(j, k * per_window + i) = lambda * lambda * 125 - 2 * lambda * b;
      }
    }
  const std::vector<int> counts(windows, per_window);
  double seconds = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const memtube::MbarResult result = memtube::solve_mbar(u, counts, 1e-12, 100000);
    benchmark::DoNotOptimize(result.free_energies.data());
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.SetIterationTime(elapsed);
    seconds += elapsed;
  }
  state.counters["samples_per_s"] = benchmark::Counter(double(u.cols()) * state.iterations() / seconds);
}

}  // namespace

BENCHMARK(solve_ladder)
    ->Name("MbarLadder")
    ->Args({14, 20000})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
