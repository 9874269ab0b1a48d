// Staged insertion against plain Widom where Widom converges (label `validate`, not part of CI):
// a fluctuating membrane, weak fields (C0 = 0.3, n_P = 0), 6 windows x 2 ladders with teleports
// and replica exchange; staged mu_ex (MBAR, block bootstrap) against the pooled Widom estimate of
// the lambda = 0 windows. Sizes from MEMTUBE_STAGED_NX (default 20), _EQUILIBRATION (5000),
// _PRODUCTION (30000) steps, C0 from MEMTUBE_STAGED_C0_PERCENT (30 = 0.3). Prints a line for
// docs/validation.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "memtube/geometry.hpp"
#include "memtube/lattice.hpp"
#include "memtube/results_file.hpp"
#include "memtube/sampler.hpp"
#include "memtube/staged_estimate.hpp"
#include "memtube/staged_insertion.hpp"
#include "memtube/widom_insertion.hpp"
#include "memtube/window_exchange.hpp"

namespace memtube {
namespace {

using Exec = Kokkos::DefaultExecutionSpace;

long from_environment(const char* name, long fallback) {
  return std::getenv(name) ? std::atol(std::getenv(name)) : fallback;
}

TEST(Validate, StagedInsertionAgreesWithConvergedWidom) {
  const int nx = static_cast<int>(from_environment("MEMTUBE_STAGED_NX", 20));
  const long equilibration = from_environment("MEMTUBE_STAGED_EQUILIBRATION", 5000);
  const long production = from_environment("MEMTUBE_STAGED_PRODUCTION", 30000);
  const std::vector<double> lambdas{0.0, 0.2, 0.4, 0.6, 0.8, 1.0};
  const int windows = static_cast<int>(lambdas.size()), ladders = 2, interval = 10;
  std::vector<ReplicaSetup> setups;
  std::vector<WindowLadder> ladder_state;
  for (int l = 0; l < ladders; ++l) {
    std::vector<int> members;
    for (int k = 0; k < windows; ++k) {
      LatticeSpec spec;
      spec.nx = spec.ny = nx;
      spec.link_length = 1.35;
      spec.z_noise = 0.05;
      spec.seed = 500 + l * windows + k;
      ReplicaSetup s{build_hexagonal_lattice(spec), MembraneParameters{}, {}};
      s.parameters.kappa = 20;
      s.parameters.c0 = static_cast<Real>(from_environment("MEMTUBE_STAGED_C0_PERCENT", 30)) / 100;
      s.parameters.epsilon2 = 6.3;
      s.parameters.link_length = spec.link_length;
      s.protein_vertices = {(97 * (l * windows + k)) % s.mesh.vertex_count()};
      s.protein_strengths = {lambdas[k]};
      s.test_field = 0;
      members.push_back(static_cast<int>(setups.size()));
      setups.push_back(s);
    }
    ladder_state.emplace_back(lambdas, members, static_cast<std::uint32_t>(l));
  }
  const Exec exec;
  SamplerSettings settings;
  settings.seed = 20261216;
  settings.test_field_teleports = 5;
  Sampler<Exec> sampler(exec, make_replica_batch(exec, setups), settings);
  const int R = static_cast<int>(setups.size()), n = setups[0].mesh.vertex_count();
  sampler.tune_vertex_step(equilibration / 2);
  std::int64_t event = 0;
  for (long s = 0; s < equilibration / 2; s += interval) {
    sampler.run(interval);
    exchange_windows(exec, sampler.batch(), ladder_state, settings.seed, event++);
  }
  for (auto& l : ladder_state) {
    std::fill(l.attempts.begin(), l.attempts.end(), 0);
    std::fill(l.accepts.begin(), l.accepts.end(), 0);
    std::fill(l.round_trips.begin(), l.round_trips.end(), 0);
  }
  const WidomSettings widom_settings;
  std::vector<WidomRecord> widom(
      R, WidomRecord{WidomAccumulator(widom_settings), {}, WidomAccumulator(widom_settings)});
  std::vector<int> widom_samples(R, 0);
  std::vector<std::vector<StagedSample>> series(R);
  int sample = 0;
  for (long s = 0; s < production; s += interval, ++sample) {
    sampler.run(interval);
    const TestFieldSample couplings = test_field_sample(exec, sampler.batch());
    const HostGeometry g = download_geometry(exec, sampler.batch());
    std::vector<int> window_of(R, -1);
    for (const auto& l : ladder_state)
      for (int k = 0; k < windows; ++k) window_of[l.replica_of_window[k]] = k;
    for (int r = 0; r < R; ++r) {
      int tubular = 0;
      for (int v = 0; v < n; ++v) tubular += g.mean_curvature[r * n + v] >= 0.5;
      series[r].push_back(
          {window_of[r], couplings.a[r], couplings.b[r], couplings.host_curvature[r], double(tubular) / n});
    }
    // Plain Widom on the replicas at lambda = 0 (their test field adds nothing to H0).
    const WidomSample w = widom_sample(exec, sampler.batch(), settings.seed, sampler.step(), sample, 20);
    for (int r = 0; r < R; ++r) {
      if (window_of[r] != 0) continue;
      for (int i = 0; i < w.insertions; ++i) {
        const std::size_t j = static_cast<std::size_t>(r) * w.insertions + i;
        widom[r].total.add(widom_settings, w.energy[j], w.site_curvature[j], w.occupied[j] != 0);
        widom[r].current_block.add(widom_settings, w.energy[j], w.site_curvature[j], w.occupied[j] != 0);
      }
      if (++widom_samples[r] % widom_settings.block_samples == 0) {
        widom[r].blocks.push_back(widom[r].current_block);
        widom[r].current_block = WidomAccumulator(widom_settings);
      }
    }
    exchange_windows(exec, sampler.batch(), ladder_state, settings.seed, event++);
  }
  const StagedEstimate staged = staged_insertion_estimate(series, lambdas, n, 0);
  std::vector<const WidomRecord*> pointers;
  for (const auto& w : widom) pointers.push_back(&w);
  const PooledWidom plain = pool_widom(pointers, WidomKind::overall);
  // The lambda = 0 test field occupies one vertex: Widom there sees N - 1 free sites.
  const double widom_mu = plain.mu - std::log(double(n) / (n - 1));
  std::int64_t trips = 0;
  for (const auto& l : ladder_state)
    for (auto t : l.round_trips) trips += t;
  std::printf(
      "STAGED nx %d steps %ld+%ld: staged mu_ex %.3f +- %.3f (block %d, overlap %.3f, %s), "
      "Widom %.3f +- %.3f (ESS %.0f, %lld insertions), round trips %lld, exchange acceptance",
      nx, equilibration, production, staged.mu_ex, staged.mu_ex_err, staged.block_length,
      staged.smallest_overlap, staged.converged ? "converged" : "UNCONVERGED", widom_mu,
      plain.bootstrap_error, plain.effective_sample_size, static_cast<long long>(plain.insertions),
      static_cast<long long>(trips));
  for (int k = 0; k + 1 < windows; ++k)
    std::printf(" %.2f", 0.5 * (ladder_state[0].acceptance(k) + ladder_state[1].acceptance(k)));
  std::printf("\n");
  EXPECT_TRUE(staged.converged);
  EXPECT_GE(plain.effective_sample_size, 200);
  EXPECT_NEAR(staged.mu_ex, widom_mu, 2 * std::hypot(staged.mu_ex_err, plain.bootstrap_error));
  EXPECT_LT(staged.mu_ex_err, 2.0);
}

}  // namespace
}  // namespace memtube
