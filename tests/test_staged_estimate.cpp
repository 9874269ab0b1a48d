// Staged-insertion estimates (host/analysis/staged_estimate.cpp) on synthetic windows drawn exactly
// from a table of sites with known energies: mu_ex, mu_p, mu_t equal the Widom values computed
// over every site, with bootstrap errors that account for correlated samples.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "memtube/staged_estimate.hpp"

namespace memtube {
namespace {

// N sites, the first `occupied` of them hold other fields (weight 0 for Widom, never visited by
// the test field); a tenth of the sites are tubular (H = 0.9) with favourable b, and so are all
// the occupied sites (the fields prefer tubules).
struct SiteTable {
  int n = 300, occupied = 30;
  std::vector<double> a, b, h;
  explicit SiteTable(unsigned seed) {
    std::mt19937_64 engine(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    for (int s = 0; s < n; ++s) {
      const bool tubular = s % 10 == 0 || s < occupied;
      a.push_back(120 + 5 * std::abs(normal(engine)));
      b.push_back(tubular ? 45 + 3 * normal(engine) : 3 * normal(engine));
      h.push_back(tubular ? 0.9 : 0.0);
    }
  }
  double tubular_fraction() const {
    int t = 0;
    for (double x : h) t += x >= 0.5;
    return double(t) / n;
  }
  // Widom over all N sites (occupied: weight 0), tagged by H: mu_ex, mu_p, mu_t.
  void widom(double& ex, double& p, double& t) const {
    double top = -1e300;
    for (int s = occupied; s < n; ++s) top = std::max(top, -(a[s] - 2 * b[s]));
    double all = 0, planar = 0, tubular = 0;
    int n_planar = 0, n_tubular = 0;
    for (int s = 0; s < n; ++s) {
      const double w = s < occupied ? 0.0 : std::exp(-(a[s] - 2 * b[s]) - top);
      all += w;
      (h[s] >= 0.5 ? tubular : planar) += w;
      ++(h[s] >= 0.5 ? n_tubular : n_planar);
    }
    ex = -top - std::log(all / n);
    p = -top - std::log(planar / n_planar);
    t = -top - std::log(tubular / n_tubular);
  }
};

// Replica series: each replica holds window k for `per_window` draws, every draw repeated
// `repeat` times (correlated samples), sites drawn exactly from P_lambda(s) ~ exp(-u_lambda(s)).
std::vector<std::vector<StagedSample>> draw(const SiteTable& t, const std::vector<double>& lambdas,
                                            int replicas_per_window, int draws, int repeat, unsigned seed) {
  std::mt19937_64 engine(seed);
  std::vector<std::vector<StagedSample>> series;
  for (std::size_t k = 0; k < lambdas.size(); ++k) {
    std::vector<double> weight;
    double top = -1e300;
    for (int s = t.occupied; s < t.n; ++s) top = std::max(top, -window_energy(t.a[s], t.b[s], lambdas[k]));
    for (int s = t.occupied; s < t.n; ++s)
      weight.push_back(std::exp(-window_energy(t.a[s], t.b[s], lambdas[k]) - top));
    std::discrete_distribution<int> pick(weight.begin(), weight.end());
    for (int r = 0; r < replicas_per_window; ++r) {
      std::vector<StagedSample> one;
      for (int d = 0; d < draws; ++d) {
        const int s = t.occupied + pick(engine);
        for (int i = 0; i < repeat; ++i)
          one.push_back({static_cast<int>(k), t.a[s], t.b[s], t.h[s], t.tubular_fraction()});
      }
      series.push_back(one);
    }
  }
  return series;
}

TEST(StagedEstimate, EqualsWidomOverEverySite) {
  const SiteTable table(4);
  double ex = 0, p = 0, t = 0;
  table.widom(ex, p, t);
  std::vector<double> lambdas;
  for (int k = 0; k <= 10; ++k) lambdas.push_back(0.1 * k);
  const auto series = draw(table, lambdas, 2, 200, 1, 5);
  const StagedEstimate e = staged_insertion_estimate(series, lambdas, table.n, table.occupied);
  EXPECT_TRUE(e.converged) << "overlap " << e.smallest_overlap;
  EXPECT_NEAR(e.exclusion, std::log(300.0 / 270.0), 1e-12);
  EXPECT_NEAR(e.mu_ex, ex, 4 * e.mu_ex_err);
  EXPECT_NEAR(e.mu_p, p, 4 * e.mu_p_err);
  EXPECT_NEAR(e.mu_t, t, 4 * e.mu_t_err);
  EXPECT_LT(e.mu_ex_err, 0.5);
  EXPECT_GT(std::abs(e.mu_p - e.mu_t), 20 * e.mu_t_err);  // a real split, well resolved
  // With <1_t>_0 (tubular share of the free sites) in place of <F_t>_0 the tubular value would
  // be off by ln(<1_t>_0 / F_t), over 3 error bars here (the fields sit on tubules).
  int free_tubular = 0;
  for (int s = table.occupied; s < table.n; ++s) free_tubular += table.h[s] >= 0.5;
  const double share = double(free_tubular) / (table.n - table.occupied);
  EXPECT_GT(std::abs(std::log(share / table.tubular_fraction())), 3 * e.mu_t_err);
}

TEST(StagedEstimate, BlockErrorsFollowCorrelatedSamples) {
  const SiteTable table(6);
  double ex = 0, p = 0, t = 0;
  table.widom(ex, p, t);
  std::vector<double> lambdas;
  for (int k = 0; k <= 10; ++k) lambdas.push_back(0.1 * k);
  // Each draw repeated 10 times: 10x the samples, the same information.
  const auto correlated = draw(table, lambdas, 2, 60, 10, 8);
  const StagedEstimate blocks = staged_insertion_estimate(correlated, lambdas, table.n, table.occupied);
  StagedSettings naive_settings;
  naive_settings.block_length = 1;  // the naive bootstrap: samples taken as independent
  const StagedEstimate naive =
      staged_insertion_estimate(correlated, lambdas, table.n, table.occupied, naive_settings);
  EXPECT_GE(blocks.block_length, 10);
  EXPECT_GT(blocks.mu_ex_err, 2 * naive.mu_ex_err);
  EXPECT_NEAR(blocks.mu_ex, ex, 4 * blocks.mu_ex_err);
  EXPECT_DOUBLE_EQ(blocks.mu_ex, naive.mu_ex);  // the point estimate does not depend on the blocks
  // The bootstrap gives the same bits on any number of threads.
  for (const int threads : {1, 3}) {
    StagedSettings threaded;
    threaded.threads = threads;
    const StagedEstimate again =
        staged_insertion_estimate(correlated, lambdas, table.n, table.occupied, threaded);
    EXPECT_EQ(again.mu_ex_err, blocks.mu_ex_err) << threads << " threads";
    EXPECT_EQ(again.mu_t_err, blocks.mu_t_err) << threads << " threads";
  }
  // Series of fewer than 10 blocks cannot give an error: flagged.
  StagedSettings long_blocks;
  long_blocks.block_length = 200;
  EXPECT_FALSE(
      staged_insertion_estimate(correlated, lambdas, table.n, table.occupied, long_blocks).converged);
}

// mu_t resting on one reweighted sample (the reviewer's case): the tubular fraction F_t is 0 in
// every sample but one, drawn in the lambda = 1 window, so <F_t>_0 is carried by a single sample
// exp(-lots) away. mu_ex still converges; mu_t is finite but must not count as converged.
TEST(StagedEstimate, EndStateAveragesCarriedByFewSamplesAreFlagged) {
  const SiteTable table(4);
  std::vector<double> lambdas;
  for (int k = 0; k <= 10; ++k) lambdas.push_back(0.1 * k);
  auto series = draw(table, lambdas, 2, 200, 1, 5);
  const StagedEstimate full = staged_insertion_estimate(series, lambdas, table.n, table.occupied);
  EXPECT_TRUE(full.converged_t) << "support " << full.support_t;  // the table's tubular sites are sampled
  for (auto& one : series)
    for (auto& x : one) x.tubular_fraction = 0;
  series.back().back().tubular_fraction = 0.1;  // one sample, in the lambda = 1 window
  const StagedEstimate thin = staged_insertion_estimate(series, lambdas, table.n, table.occupied);
  EXPECT_TRUE(thin.converged);
  EXPECT_TRUE(std::isfinite(thin.mu_t));
  EXPECT_LT(thin.support_t, 2.0);
  EXPECT_FALSE(thin.converged_t);
}

TEST(StagedEstimate, RefusesInconsistentInput) {
  const std::vector<double> lambdas{0.0, 1.0};
  std::vector<std::vector<StagedSample>> bad{{{2, 1.0, 0.0, 0.0, 0.0}}};
  EXPECT_THROW(staged_insertion_estimate(bad, lambdas, 10, 0), std::invalid_argument);
  EXPECT_THROW(staged_insertion_estimate({}, {1.0}, 10, 0), std::invalid_argument);
  EXPECT_THROW(staged_insertion_estimate({}, lambdas, 10, 10), std::invalid_argument);
}

}  // namespace
}  // namespace memtube
