// Ladder spacing by thermodynamic length (host/analysis/ladder_spacing.cpp) on a synthetic system
// whose window distributions are known exactly: a table of configurations with couplings (a, b),
// sampled exactly at the pilot's evenly spaced windows. The pilot's ladder must match the ladder
// computed from the exact distributions, and equalise the neighbour overlaps where even spacing
// (the naive choice) leaves one pair nearly disjoint.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "memtube/ladder_spacing.hpp"
#include "memtube/window_energy.hpp"

namespace memtube {
namespace {

// Configurations whose du/dlambda spreads much more at large lambda than at small: a_i grows
// with t^2 and b_i is strongly favourable for a few configurations.
struct Table {
  std::vector<double> a, b;
  Table() {
    for (int i = 0; i < 400; ++i) {
      const double t = -1 + 2.0 * i / 399;
      a.push_back(30 + 25 * t * t);
      b.push_back(6 * t + 20 * std::max(0.0, t - 0.5));
    }
  }
  std::vector<double> weights(double lambda) const {
    std::vector<double> w(a.size());
    double lowest = 1e300;
    for (std::size_t i = 0; i < a.size(); ++i) lowest = std::min(lowest, window_energy(a[i], b[i], lambda));
    double sum = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      sum += w[i] = std::exp(-(window_energy(a[i], b[i], lambda) - lowest));
    for (double& x : w) x /= sum;
    return w;
  }
  double slope_sd(double lambda) const {
    const auto w = weights(lambda);
    double m = 0, q = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double s = 2 * lambda * a[i] - 2 * b[i];
      m += w[i] * s;
      q += w[i] * s * s;
    }
    return std::sqrt(std::max(0.0, q - m * m));
  }
  // Overlap of two windows' distributions: sum_i min(p_i, q_i).
  double overlap(double l1, double l2) const {
    const auto p = weights(l1), q = weights(l2);
    double o = 0;
    for (std::size_t i = 0; i < p.size(); ++i) o += std::min(p[i], q[i]);
    return o;
  }
};

double smallest_overlap(const Table& t, const std::vector<double>& lambdas) {
  double o = 1;
  for (std::size_t k = 0; k + 1 < lambdas.size(); ++k) o = std::min(o, t.overlap(lambdas[k], lambdas[k + 1]));
  return o;
}

TEST(LadderSpacing, PilotSamplesGiveTheExactThermodynamicLengthLadder) {
  const Table table;
  const std::vector<double> pilot{0, 0.2, 0.4, 0.6, 0.8, 1.0};
  std::mt19937_64 random(11);
  std::vector<StagedSample> samples;
  for (std::size_t k = 0; k < pilot.size(); ++k) {
    const auto w = table.weights(pilot[k]);
    std::discrete_distribution<int> draw(w.begin(), w.end());
    for (int n = 0; n < 3000; ++n) {
      const int i = draw(random);
      samples.push_back({static_cast<int>(k), table.a[i], table.b[i], 0, 0});
    }
  }
  const int windows = 8;
  const LadderSpacing spacing = space_by_thermodynamic_length(samples, pilot, windows);
  // Exact: the same construction on the exact sd(du/dlambda).
  const int grid = 2001;
  std::vector<double> length(grid, 0.0);
  for (int j = 1; j < grid; ++j)
    length[j] = length[j - 1] +
                0.5 * (table.slope_sd(double(j) / (grid - 1)) + table.slope_sd(double(j - 1) / (grid - 1))) /
                    (grid - 1);
  EXPECT_NEAR(spacing.thermodynamic_length, length.back(), 0.03 * length.back());
  ASSERT_EQ(spacing.lambdas.size(), static_cast<std::size_t>(windows));
  EXPECT_EQ(spacing.lambdas.front(), 0.0);
  EXPECT_EQ(spacing.lambdas.back(), 1.0);
  for (int k = 1; k + 1 < windows; ++k) {
    const double target = length.back() * k / (windows - 1);
    const int j = static_cast<int>(std::lower_bound(length.begin(), length.end(), target) - length.begin());
    EXPECT_NEAR(spacing.lambdas[k], double(j) / (grid - 1), 0.02) << "window " << k;
  }
  // Even spacing leaves a poor pair; thermodynamic length spacing lifts the worst overlap.
  std::vector<double> even;
  for (int k = 0; k < windows; ++k) even.push_back(double(k) / (windows - 1));
  const double naive = smallest_overlap(table, even), spaced = smallest_overlap(table, spacing.lambdas);
  EXPECT_GT(spaced, naive + 0.05) << "even " << naive << ", spaced " << spaced;
}

TEST(LadderSpacing, NoSpreadFallsBackToEvenSpacing) {
  std::vector<StagedSample> samples;
  for (int k = 0; k < 3; ++k) samples.push_back({k, 0.0, 0.0, 0, 0});
  const LadderSpacing spacing = space_by_thermodynamic_length(samples, {0, 0.5, 1}, 5);
  EXPECT_EQ(spacing.lambdas, (std::vector<double>{0, 0.25, 0.5, 0.75, 1}));
  EXPECT_EQ(spacing.thermodynamic_length, 0.0);
}

}  // namespace
}  // namespace memtube
