// Agreement of independent parts with a pooled error (host/analysis/estimate_agreement.cpp): the
// chi^2 quantiles, the false-alarm rate on parts drawn with the stated error, and the staged
// insertion case the block bootstrap cannot see: two ladders, each stationary and well mixed on
// its own, stuck in different populations (the C0 = 0.8 ladders of docs/validation.md).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "memtube/estimate_agreement.hpp"
#include "memtube/staged_results.hpp"
#include "staged_record_fixture.hpp"

namespace memtube {
namespace {

TEST(EstimateAgreement, ChiSquareQuantilesMatchTheTables) {
  // 99 % points of chi^2 (exact: one dof is a squared normal; two dof, -2 ln(0.01)).
  EXPECT_NEAR(chi_square_quantile(1, 0.99), 6.634897, 1e-5);
  EXPECT_NEAR(chi_square_quantile(2, 0.99), -2 * std::log(0.01), 0.01 * 9.21);
  EXPECT_NEAR(chi_square_quantile(4, 0.99), 13.2767, 0.01 * 13.28);
  EXPECT_NEAR(chi_square_quantile(10, 0.99), 23.2093, 0.01 * 23.21);
  EXPECT_NEAR(chi_square_quantile(30, 0.99), 50.8922, 0.01 * 50.89);
  EXPECT_NEAR(chi_square_quantile(1, 0.95), 3.841459, 1e-5);
  EXPECT_THROW(chi_square_quantile(0, 0.99), std::invalid_argument);
  EXPECT_THROW(chi_square_quantile(3, 1.0), std::invalid_argument);
}

// Parts drawn with the error the pooled estimate claims (each part sqrt(n) sigma): about 1 % of
// trials disagree. Parts three times as spread (the pooled error too small by 3) are caught as
// often as chi^2 says.
TEST(EstimateAgreement, FalseAlarmsAtTheLevelAndTooSmallErrorsCaught) {
  std::mt19937_64 engine(20261218);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int trials = 20000;
  for (const int n : {2, 5}) {
    int alarms = 0, caught = 0;
    const double sigma = 0.7;
    for (int t = 0; t < trials; ++t) {
      std::vector<double> right, spread;
      for (int i = 0; i < n; ++i) {
        const double z = normal(engine);
        right.push_back(-20 + std::sqrt(double(n)) * sigma * z);
        spread.push_back(-20 + 3 * std::sqrt(double(n)) * sigma * z);
      }
      alarms += !agreement_of_parts(right, sigma).agree;
      caught += !agreement_of_parts(spread, sigma).agree;
    }
    // Binomial(20000, 0.01): 200 +- 14; 5 standard deviations.
    EXPECT_NEAR(alarms, 0.01 * trials, 5 * std::sqrt(0.01 * 0.99 * trials)) << n << " parts";
    // Caught when 9 chi^2_{n-1} / (n - 1) exceeds the limit: the survival of chi^2_1 (a squared
    // normal) and of chi^2_4 (exp(-x / 2) (1 + x / 2)) at its quantile / 9.
    const double x = chi_square_quantile(n - 1, kAgreementLevel) / 9;
    const double power = n == 2 ? std::erfc(std::sqrt(x / 2)) : std::exp(-x / 2) * (1 + x / 2);
    EXPECT_NEAR(caught, power * trials, 5 * std::sqrt(power * (1 - power) * trials)) << n << " parts";
  }
  // One part, or no error: cannot be judged, so it does not flag.
  EXPECT_TRUE(agreement_of_parts({3.0}, 0.1).agree);
  EXPECT_TRUE(agreement_of_parts({3.0, 5.0}, std::nan("")).agree);
  EXPECT_FALSE(agreement_of_parts({3.0, std::nan("")}, 0.1).agree);  // a part without a value
}

// Four ladders of 3 windows that all rotate through their windows (a round trip every 300
// samples) with independent samples: overlap, blocks and round trips all pass. Ladders 2 and 3's
// membranes have b larger by `offset` in every window: a population ladders 0 and 1 never visit.
StagedPoint four_ladders(double offset, double drift = 0, int L = 4) {
  const int K = 3, S = 2000;
  std::mt19937_64 random(31);
  std::normal_distribution<double> b(1.0, 0.3);
  return staged_points(synthetic_staged_record(
                           K, L, S, {0, 0.5, 1}, [&](int r, int i) { return (r % K + i / 100) % K; },
                           [&](int r, int i) {
                             return b(random) + (r >= 2 * K ? offset : 0) + (i >= S / 2 ? drift : 0);
                           }))
      .at(0);
}

TEST(EstimateAgreement, LaddersStuckInDifferentPopulationsAreFlagged) {
  const StagedPoint mixed = four_ladders(0.0);
  EXPECT_TRUE(mixed.ladder_agreement.agree) << mixed.ladder_agreement.ratio;
  EXPECT_TRUE(mixed.halves_agreement.agree) << mixed.halves_agreement.ratio;
  EXPECT_TRUE(mixed.estimate.converged) << unconverged_reasons(mixed);
  EXPECT_EQ(unconverged_reasons(mixed), "");
  ASSERT_EQ(mixed.ladder_mu_ex.size(), 4u);

  const StagedPoint stuck = four_ladders(0.3);
  // The naive measures pass: many blocks, round trips, good overlap, and a bootstrap error far
  // below the difference of the two ladders (u_1 - u_0 = a - 2 b: 0.6 kT apart).
  EXPECT_GE(stuck.estimate.blocks_per_replica, kMinBlocksPerReplica);
  EXPECT_TRUE(stuck.ladders_crossed);
  EXPECT_GE(stuck.estimate.smallest_overlap, kMinConvergedOverlap);
  const double apart = std::abs(stuck.ladder_mu_ex[0] - stuck.ladder_mu_ex[2]);
  EXPECT_NEAR(apart, 0.6, 0.1);
  EXPECT_LT(stuck.estimate.mu_ex_err, 0.1 * apart);
  // Only the agreement of the ladders sees it.
  EXPECT_FALSE(stuck.ladder_agreement.agree);
  // Two ladders at +-0.3 around the mean: a standard error of the four of 0.6 / sqrt(12).
  EXPECT_NEAR(stuck.ladder_agreement.standard_error, 0.6 / std::sqrt(12.0), 0.03);
  EXPECT_FALSE(stuck.estimate.converged);
  EXPECT_FALSE(stuck.estimate.converged_p);
  EXPECT_TRUE(mixed.estimate.converged_p);  // flat membranes: mu_p is mu_ex, supported
  EXPECT_EQ(unconverged_reasons(stuck), "ladders disagree");

  // Every membrane shifts by 0.3 in b halfway through production: the halves disagree.
  const StagedPoint drifting = four_ladders(0.0, 0.3);
  EXPECT_TRUE(drifting.ladder_agreement.agree);
  EXPECT_FALSE(drifting.halves_agreement.agree);
  EXPECT_FALSE(drifting.estimate.converged);
  EXPECT_NE(unconverged_reasons(drifting).find("halves disagree"), std::string::npos);
  // ... and so does the last half of the forward/backward table.
  EXPECT_FALSE(drifting.forward_backward_settled);
  EXPECT_NE(unconverged_reasons(drifting).find("forward/backward drift"), std::string::npos);
  EXPECT_TRUE(mixed.forward_backward_settled);
  EXPECT_TRUE(mixed.estimators_agree);
  // The same mixing point from two ladders: everything passes but the count.
  const StagedPoint two = four_ladders(0.0, 0.0, 2);
  EXPECT_FALSE(two.estimate.converged);
  EXPECT_EQ(unconverged_reasons(two), "fewer than 4 ladders");
}

// Samples that are not from the windows' Boltzmann distributions: the middle window's b sits 2 sd
// above the others'. The estimators see different free energies, far beyond their errors,
// although overlap, blocks, round trips, ladders and halves all pass.
TEST(EstimateAgreement, SamplesOffTheirWindowsEquilibriumMakeTheEstimatorsDisagree) {
  const int K = 3, L = 4, S = 2000;
  const std::vector<double> lambdas{0, 0.5, 1};
  std::mt19937_64 random(7);
  std::normal_distribution<double> b(1.0, 0.3);
  auto window_of = [&](int r, int i) { return (r % K + i / 100) % K; };
  const StagedPoint p = staged_points(synthetic_staged_record(K, L, S, lambdas, window_of, [&](int r, int i) {
                          return b(random) + (window_of(r, i) == 1 ? 0.6 : 0.0);
                        })).at(0);
  EXPECT_TRUE(p.ladders_crossed);
  EXPECT_GE(p.estimate.smallest_overlap, kMinConvergedOverlap);
  EXPECT_GE(p.estimate.blocks_per_replica, kMinBlocksPerReplica);
  // MBAR pools every window's samples, BAR over neighbours pairs them: 1.61 +- 0.03 against
  // 1.40 +- 0.02 here (TI, 1.40, agrees with BAR; its quadrature error, 0.2, covers the bump).
  EXPECT_GT(std::abs(p.bar_mu_ex - p.estimate.mu_ex),
            kEstimatorAgreementSigmas * std::hypot(p.bar_mu_ex_err, p.estimate.mu_ex_err));
  EXPECT_FALSE(p.estimators_agree);
  EXPECT_FALSE(p.estimate.converged);
  EXPECT_NE(unconverged_reasons(p).find("estimators disagree"), std::string::npos);
}

}  // namespace
}  // namespace memtube
