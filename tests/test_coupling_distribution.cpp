// staged_b.csv's distributions of b per window (host/analysis/tables/coupling_distribution_table.cpp)
// and staged_replicas.csv's windows per replica (replica_windows_table.cpp)
// on a synthetic record with a known answer: window 0 samples one Gaussian, window 1 two far
// apart, and the two replicas of the ladder swap windows at every sample.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "host/analysis/analysis_point.hpp"

namespace memtube {
namespace {

RunRecord swapping_ladder(int samples, std::uint64_t seed) {
  RunRecord record;
  record.point_count = 1;
  record.equilibration_steps = 10;
  for (int k = 0; k < 2; ++k) {
    ReplicaInfo info;
    info.point = 0;
    info.ladder = 0;
    info.window = k;
    record.replicas.push_back(info);
  }
  StagedRecord& s = record.staged;
  s.windows = 2;
  s.lambdas = {0.0, 1.0};
  s.members = {0, 1};
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  // Equilibration samples (steps <= 10) sit far away: they must be left out.
  for (int i = 0; i < samples + 5; ++i) {
    s.step.push_back(i < 5 ? 2 * i : 10 + i);
    const int first = i % 2;  // the window replica 0 holds
    for (int r = 0; r < 2; ++r) {
      const int w = r == 0 ? first : 1 - first;
      const double b = i < 5 ? 100.0 : (w == 0 ? normal(engine) : (i % 4 < 2 ? -6 : 6) + normal(engine));
      s.window.push_back(w);
      s.b.push_back(b);
      s.a.push_back(0);
      s.host_curvature.push_back(0);
      s.tubular_fraction.push_back(0);
    }
  }
  return record;
}

TEST(CouplingDistribution, EachWindowGetsTheSamplesItHeldAndTwoShapesShowTwoPeaks) {
  const int samples = 4000;
  const RunRecord record = swapping_ladder(samples, 3);
  const std::vector<CouplingDistribution> d = coupling_distributions(record, 0, 0, 40);
  ASSERT_EQ(d.size(), 2u);
  for (const CouplingDistribution& w : d) {
    EXPECT_EQ(w.samples, samples);  // the 5 equilibration samples are out
    double integral = 0;
    for (std::size_t b = 0; b < w.density.size(); ++b)
      integral += w.density[b] * (w.edges[b + 1] - w.edges[b]);
    EXPECT_NEAR(integral, 1.0, 1e-12);
    EXPECT_LT(w.edges.back(), 20.0);  // the range of production samples only
  }
  EXPECT_EQ(d[1].lambda, 1.0);
  // Window 0: N(0, 1); its mean within 4 standard errors, its sd within 4 of its own errors.
  const double se = 1.0 / std::sqrt(samples);
  EXPECT_NEAR(d[0].mean, 0.0, 4 * se);
  EXPECT_NEAR(d[0].sd, 1.0, 4 * se / std::sqrt(2.0));
  EXPECT_FALSE(d[0].modes.bimodal);
  // Window 1: N(-6, 1) and N(6, 1) in equal parts: sd sqrt(37), peaks at -6 and 6 within a bin.
  EXPECT_NEAR(d[1].mean, 0.0, 4 * std::sqrt(37.0) * se);
  EXPECT_NEAR(d[1].sd, std::sqrt(37.0), 0.2);
  ASSERT_TRUE(d[1].modes.bimodal);
  const double bin = d[1].edges[1] - d[1].edges[0];
  EXPECT_NEAR(std::min(d[1].modes.main_mode, d[1].modes.second_mode), -6.0, bin);
  EXPECT_NEAR(std::max(d[1].modes.main_mode, d[1].modes.second_mode), 6.0, bin);
}

// The naive grouping, by the replica's row (its starting window), would mix the two windows here:
// both would be bimodal. Shown by the record itself, so the test above can fail.
TEST(CouplingDistribution, GroupingByRowWouldMixTheWindows) {
  RunRecord record = swapping_ladder(4000, 3);
  // The same samples with every replica labelled by its row: what a by-row histogram sees.
  for (std::size_t i = 0; i < record.staged.samples(); ++i)
    for (int r = 0; r < 2; ++r) record.staged.window[i * 2 + r] = r;
  const std::vector<CouplingDistribution> mixed = coupling_distributions(record, 0, 0, 40);
  ASSERT_EQ(mixed.size(), 2u);
  EXPECT_TRUE(mixed[0].modes.bimodal);
  EXPECT_TRUE(mixed[1].modes.bimodal);
}

// One ladder of four replicas over 400 samples (steps 1 ... 400, no equilibration): the window,
// b and host curvature of replica r at sample i from the caller.
RunRecord four_replica_ladder(const std::function<int(int r, int i)>& window_of,
                              const std::function<double(int r, int window)>& b_of,
                              const std::function<double(int r, int window)>& curvature_of) {
  RunRecord record;
  record.point_count = 1;
  record.equilibration_steps = 0;
  StagedRecord& s = record.staged;
  s.windows = 4;
  for (int k = 0; k < 4; ++k) {
    ReplicaInfo info;
    info.point = 0;
    info.ladder = 0;
    info.window = k;
    record.replicas.push_back(info);
  }
  for (int i = 0; i < 400; ++i) {
    s.step.push_back(i + 1);
    for (int r = 0; r < 4; ++r) {
      const int window = window_of(r, i);
      s.window.push_back(window);
      s.b.push_back(b_of(r, window));
      s.host_curvature.push_back(curvature_of(r, window));
    }
  }
  return record;
}

// staged_replicas.csv: a ladder of four replicas, two stuck in windows 0-1 and two in 2-3 (they
// swap only within their half), against one where the same replicas visit every window in turn.
TEST(ReplicaWindows, ReplicasStuckInHalvesOfTheLadderShowAsTwoPopulations) {
  for (const bool mixing : {false, true}) {
    const RunRecord record = four_replica_ladder(
        [&](int r, int i) { return mixing ? (r + i) % 4 : (r < 2 ? (r + i) % 2 : 2 + (r + i) % 2); },
        [](int, int) { return 1.0; }, [](int, int) { return 0.0; });
    const std::vector<ReplicaWindows> w = replica_windows(record, 0);
    ASSERT_EQ(w.size(), 4u);
    for (const ReplicaWindows& one : w) {
      EXPECT_EQ(one.samples, 400);
      EXPECT_NEAR(one.b_offset, 0.0, 1e-12);  // every sample at its window's level
      if (mixing) {
        EXPECT_DOUBLE_EQ(one.mean_window, 1.5);
        EXPECT_DOUBLE_EQ(one.upper_fraction, 0.5);
      } else {
        EXPECT_DOUBLE_EQ(one.mean_window, one.replica < 2 ? 0.5 : 2.5);
        EXPECT_DOUBLE_EQ(one.upper_fraction, one.replica < 2 ? 0.0 : 1.0);
      }
    }
    // Samples up to max(equilibration, first_step) are left out.
    EXPECT_EQ(replica_windows(record, 300)[0].samples, 100);
    // ... and after `until` (steps 1 ... 400 here).
    EXPECT_EQ(replica_windows(record, {100, 250})[0].samples, 150);
  }
}

// What a replica carries: replicas 0 and 1 keep b 3 kT above, 2 and 3 3 kT below their window's
// level (which rises by 10 kT per window) while all four visit every window in turn. b_offset
// gives +-3 exactly. A replica's own mean b (15 +- 3 here) sweeps in the levels of the windows it
// visited: one stuck in windows 2-3 without any offset would read 25, above every replica here.
TEST(ReplicaWindows, TheOffsetOfBFromTheWindowsMeanIsWhatAReplicaCarries) {
  const RunRecord record =
      four_replica_ladder([](int r, int i) { return (r + i) % 4; },
                          [](int r, int window) { return 10.0 * window + (r < 2 ? 3.0 : -3.0); },
                          [](int r, int window) { return 0.1 * window + (r < 2 ? 0.02 : -0.02); });
  const std::vector<ReplicaWindows> w = replica_windows(record, 0);
  ASSERT_EQ(w.size(), 4u);
  for (const ReplicaWindows& one : w) {
    EXPECT_NEAR(one.b_offset, one.replica < 2 ? 3.0 : -3.0, 1e-9) << one.replica;
    EXPECT_NEAR(one.host_curvature_offset, one.replica < 2 ? 0.02 : -0.02, 1e-12) << one.replica;
    EXPECT_NEAR(one.mean_window, 1.5, 1e-12);
  }
}

TEST(CouplingDistribution, APointWithoutSamplesHasNoDistribution) {
  RunRecord record = swapping_ladder(10, 3);
  EXPECT_TRUE(coupling_distributions(record, 0, 1000000, 40).empty());
  EXPECT_TRUE(coupling_distributions(record, 1, 0, 40).empty());
}

}  // namespace
}  // namespace memtube
