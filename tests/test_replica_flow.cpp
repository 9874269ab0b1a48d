// Replica flow through a window ladder on synthetic window trajectories with a known answer: a
// ladder that mixes (f falls linearly) and one split into two populations that never cross, where
// the naive check, the neighbour exchange acceptance, looks the same as in the mixing ladder.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "memtube/replica_flow.hpp"
#include "memtube/staged_results.hpp"
#include "staged_record_fixture.hpp"

namespace memtube {
namespace {

constexpr int kWindows = 8;

struct Walk {
  std::vector<int> windows;
  std::vector<std::int64_t> tried, moved;  // per neighbour pair (k, k + 1), both directions
};

// A replica stepping to a neighbouring window with probability 1/4 each way, kept in [low, high].
void walk(Walk& out, int low, int high, int steps, std::mt19937_64& random) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  int k = low + (high - low) / 2;
  for (int i = 0; i < steps; ++i) {
    const int to = k + (uniform(random) < 0.5 ? -1 : 1);
    if (to >= 0 && to < kWindows) {
      const int pair = to < k ? to : k;
      ++out.tried[pair];
      if (to >= low && to <= high && uniform(random) < 0.5) {
        ++out.moved[pair];
        k = to;
      }
    }
    out.windows.push_back(k);
  }
}

std::vector<std::vector<int>> walks(int replicas, int low_a, int high_a, int low_b, int high_b,
                                    std::vector<double>& acceptance) {
  std::mt19937_64 random(20261217);
  std::vector<std::vector<int>> series;
  Walk all{{}, std::vector<std::int64_t>(kWindows - 1, 0), std::vector<std::int64_t>(kWindows - 1, 0)};
  for (int r = 0; r < replicas; ++r) {
    all.windows.clear();
    if (r % 2 == 0)
      walk(all, low_a, high_a, 200000, random);
    else
      walk(all, low_b, high_b, 200000, random);
    series.push_back(all.windows);
  }
  acceptance.clear();
  for (int k = 0; k + 1 < kWindows; ++k) acceptance.push_back(double(all.moved[k]) / all.tried[k]);
  return series;
}

TEST(ReplicaFlow, AMixingLadderFallsLinearlyFromTheBottomToTheTop) {
  std::vector<double> acceptance;
  const ReplicaFlow flow = replica_flow(walks(4, 0, kWindows - 1, 0, kWindows - 1, acceptance), kWindows);
  // A symmetric walk last left the bottom with the probability that it reaches it first
  // backwards in time: f(k) = 1 - k / (K - 1). Tolerance: a label changes about once per
  // crossing of the ladder (~K^2 / (1/4) = 256 steps), so 8e5 samples hold ~3000 independent
  // labels and the standard error of f is about 0.01; 0.05 is five of them.
  for (int k = 0; k < kWindows; ++k) EXPECT_NEAR(flow.up_fraction[k], 1.0 - k / (kWindows - 1.0), 0.05) << k;
  EXPECT_LT(flow.largest_fall, 0.25);
  for (double a : acceptance) EXPECT_GT(a, 0.45);
  EXPECT_GT(flow.labelled[kWindows / 2], 50000);
}

TEST(ReplicaFlow, ASplitLadderShowsAStepWhereTheNeighbourAcceptanceLooksFine) {
  std::vector<double> acceptance;
  // Half the replicas stay in windows 0 ... 5, half in 2 ... 7: none makes a round trip.
  const ReplicaFlow flow = replica_flow(walks(4, 0, 5, 2, kWindows - 1, acceptance), kWindows);
  // The naive check passes: every neighbour pair accepts a third or more of its exchanges (the
  // usual rule of thumb asks for 0.2), the pairs at the populations' edges included.
  for (double a : acceptance) EXPECT_GT(a, 0.3);
  // f = 1 below window 2, 0 above 5, and 1/2 between (both populations, equal time there).
  EXPECT_DOUBLE_EQ(flow.up_fraction[0], 1.0);
  EXPECT_DOUBLE_EQ(flow.up_fraction[1], 1.0);
  EXPECT_DOUBLE_EQ(flow.up_fraction[6], 0.0);
  EXPECT_DOUBLE_EQ(flow.up_fraction[7], 0.0);
  for (int k = 2; k <= 5; ++k) EXPECT_NEAR(flow.up_fraction[k], 0.5, 0.05) << k;
  EXPECT_GT(flow.largest_fall, 0.4);
  EXPECT_TRUE(flow.step_from == 1 || flow.step_from == 5) << flow.step_from;
  EXPECT_EQ(flow.step_to, flow.step_from + 1);
  for (std::int64_t trips : flow.round_trips) EXPECT_EQ(trips, 0);
}

TEST(ReplicaFlow, VisitsBeforeTheFirstEndAreNotLabelled) {
  const ReplicaFlow flow = replica_flow({{1, 2, 1, 0, 1}, {2, 2}}, 4);
  EXPECT_EQ(flow.labelled, (std::vector<std::int64_t>{1, 1, 0, 0}));  // only after window 0
  EXPECT_DOUBLE_EQ(flow.up_fraction[1], 1.0);
  EXPECT_TRUE(std::isnan(flow.up_fraction[2]));
  EXPECT_EQ(flow.step_from, 0);  // the only pair with f on both sides
  EXPECT_EQ(flow.step_to, 1);
  // Arrivals at window 0 after window K - 1 (the record's definition): a series that starts at the
  // top counts its first descent; {1, 2} never reaches an end.
  EXPECT_EQ(replica_flow({{3, 2, 1, 0, 1, 2, 3, 2, 1, 0}, {1, 0, 1, 2, 3}, {1, 2}}, 4).round_trips,
            (std::vector<std::int64_t>{2, 0, 0}));
  EXPECT_TRUE(std::isnan(replica_flow({{1, 2}}, 4).largest_fall));  // nothing labelled
  EXPECT_THROW(replica_flow({{0, 4}}, 4), std::invalid_argument);
  EXPECT_THROW(replica_flow({{0}}, 1), std::invalid_argument);
}

// The failure the flow is for, in its plainest form: the replicas of the middle never reach an
// end, so windows 3 and 4 have no f; the step is measured across them.
TEST(ReplicaFlow, AStepAcrossWindowsNoLabelledReplicaVisitsIsFound) {
  std::mt19937_64 random(5);
  Walk bottom{{}, std::vector<std::int64_t>(kWindows - 1, 0), std::vector<std::int64_t>(kWindows - 1, 0)};
  Walk middle = bottom, top = bottom;
  walk(bottom, 0, 2, 20000, random);
  walk(middle, 2, 5, 20000, random);
  walk(top, 5, kWindows - 1, 20000, random);
  const ReplicaFlow flow = replica_flow({bottom.windows, middle.windows, top.windows}, kWindows);
  EXPECT_EQ(flow.labelled[3], 0);
  EXPECT_EQ(flow.labelled[4], 0);
  EXPECT_EQ(flow.step_from, 2);
  EXPECT_EQ(flow.step_to, 5);
  EXPECT_DOUBLE_EQ(flow.largest_fall, 1.0);
}

// A point whose ladders are not all travelled through is flagged unconverged even when MBAR, the
// overlap and the blocks pass: 4 ladders of 3 windows, independent samples with good overlap;
// the replicas of a ladder either keep their windows or rotate through them (a round trip every
// 300 samples).
TEST(ReplicaFlow, APointWithoutARoundTripInEveryLadderIsUnconverged) {
  const int K = 3, L = 4, S = 2000;  // four ladders: the convergence standard's fewest
  auto point = [&](bool rotate_first, bool rotate_second) {
    std::mt19937_64 random(17);
    std::normal_distribution<double> b(1.0, 0.3);
    auto window_of = [&](int r, int i) {
      const bool rotate = r < K ? rotate_first : rotate_second;  // ladder 0, and the others
      return rotate ? (r % K + i / 100) % K : r % K;
    };
    return staged_points(
               synthetic_staged_record(K, L, S, {0, 0.5, 1}, window_of, [&](int, int) { return b(random); }))
        .at(0);
  };
  const StagedPoint stuck = point(false, false);
  EXPECT_FALSE(stuck.ladders_crossed);
  EXPECT_EQ(stuck.analysed_round_trips, 0);
  EXPECT_FALSE(stuck.estimate.converged);
  EXPECT_GE(stuck.estimate.smallest_overlap, kMinConvergedOverlap);
  EXPECT_GE(stuck.estimate.blocks_per_replica, kMinBlocksPerReplica);
  const StagedPoint one_ladder = point(true, false);  // trips in one ladder only
  EXPECT_GT(one_ladder.analysed_round_trips, 2 * L);
  EXPECT_FALSE(one_ladder.ladders_crossed);
  EXPECT_FALSE(one_ladder.estimate.converged);
  const StagedPoint crossed = point(true, true);
  EXPECT_TRUE(crossed.ladders_crossed);
  EXPECT_TRUE(crossed.estimate.converged);
}

}  // namespace
}  // namespace memtube
