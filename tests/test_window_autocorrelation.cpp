// The window-labelled statistical inefficiency (window_autocorrelation.hpp) on synthetic ladders
// with a known answer: an AR(1) window (g = (1 + rho) / (1 - rho)) beside a white one, and two
// replicas that keep their own offset in b (a slow shape) while they swap windows now and then,
// where each replica's own series (the naive choice) is white and says g = 1.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "memtube/autocorrelation.hpp"
#include "memtube/window_autocorrelation.hpp"

namespace memtube {
namespace {

double coupling(const StagedSample& s, double) { return s.b; }

TEST(WindowAutocorrelation, AnAutoregressiveWindowHasItsKnownInefficiency) {
  std::mt19937_64 random(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double rho = 0.8;
  const int n = 40000;
  std::vector<std::vector<StagedSample>> series(2);
  double x = 0;
  for (int i = 0; i < n; ++i) {
    x = rho * x + std::sqrt(1 - rho * rho) * noise(random);
    series[0].push_back({0, 1.0, x, 0, 0});
    series[1].push_back({1, 1.0, noise(random), 0, 0});
  }
  const std::vector<double> g = window_inefficiencies(series, {0.0, 1.0}, coupling);
  ASSERT_EQ(g.size(), 2u);
  const double exact = (1 + rho) / (1 - rho);  // 9
  EXPECT_NEAR(g[0], exact, 0.15 * exact);
  EXPECT_NEAR(g[1], 1.0, 0.15);
}

TEST(WindowAutocorrelation, ReplicasThatKeepTheirShapeMakeTheWindowSlowAndThemselvesLookWhite) {
  std::mt19937_64 random(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int n = 40000;
  const double swap = 0.01, offset = 3.0;  // each replica's own b offset, +-3
  std::vector<std::vector<StagedSample>> series(2);
  int window_of_first = 0;
  for (int i = 0; i < n; ++i) {
    if (uniform(random) < swap) window_of_first = 1 - window_of_first;
    series[0].push_back({window_of_first, 1.0, offset + noise(random), 0, 0});
    series[1].push_back({1 - window_of_first, 1.0, -offset + noise(random), 0, 0});
  }
  const std::vector<double> g = window_inefficiencies(series, {0.0, 1.0}, coupling);
  // A window's series is a telegraph of +-3 with switching rate 0.01 plus white noise of variance
  // 1: g = 1 + (9 / 10) 2 (1 - 2 swap) / (2 swap) ~ 89.
  const double exact = 1 + offset * offset / (offset * offset + 1) * (1 - 2 * swap) / swap;
  for (double one : g) EXPECT_NEAR(one, exact, 0.3 * exact);
  // The naive per-replica series: white.
  std::vector<double> own;
  for (const StagedSample& s : series[0]) own.push_back(s.b);
  EXPECT_LT(statistical_inefficiency(own), 1.2);
}

TEST(WindowAutocorrelation, LabelsThatAreNoPermutationAreRefused) {
  std::vector<std::vector<StagedSample>> series(
      2, std::vector<StagedSample>(3, StagedSample{0, 1.0, 0.0, 0, 0}));
  EXPECT_THROW(window_inefficiencies(series, {0.0, 1.0}, coupling), std::invalid_argument);
  series[1].pop_back();
  EXPECT_THROW(window_inefficiencies(series, {0.0, 1.0}, coupling), std::invalid_argument);
}

}  // namespace
}  // namespace memtube
