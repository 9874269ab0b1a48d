// MBAR (host/analysis/mbar.cpp) against pymbar on stored samples, against exact free energies of
// harmonic states, and where one-sided exponential averaging fails.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "memtube/mbar.hpp"

namespace memtube {
namespace {

// Harmonic states u_k(x) = (k_k / 2)(x - c_k)^2 sampled exactly: f_k - f_0 = ln(k_k / k_0) / 2.
struct HarmonicLadder {
  std::vector<double> springs, centres;
  std::vector<int> counts;

  Eigen::MatrixXd sample(std::mt19937_64& engine, std::vector<double>* positions = nullptr) const {
    std::normal_distribution<double> normal(0.0, 1.0);
    std::vector<double> x;
    for (std::size_t k = 0; k < counts.size(); ++k)
      for (int n = 0; n < counts[k]; ++n) x.push_back(centres[k] + normal(engine) / std::sqrt(springs[k]));
    Eigen::MatrixXd u(counts.size(), x.size());
    for (std::size_t k = 0; k < counts.size(); ++k)
      for (std::size_t n = 0; n < x.size(); ++n)
        u(k, n) = 0.5 * springs[k] * (x[n] - centres[k]) * (x[n] - centres[k]);
    if (positions) *positions = x;
    return u;
  }
};

TEST(Mbar, EqualsPymbarOnStoredSamples) {
  std::ifstream in(std::string(MEMTUBE_SOURCE_DIR) + "/tests/data/mbar_harmonic.txt");
  ASSERT_TRUE(in) << "tests/data/mbar_harmonic.txt (tests/data/make_pymbar_references.py writes it)";
  int states = 0, samples = 0;
  in >> states >> samples;
  std::vector<int> counts(states);
  for (int& c : counts) in >> c;
  std::vector<double> reference(states);
  for (double& f : reference) in >> f;
  Eigen::MatrixXd u(states, samples);
  for (int k = 0; k < states; ++k)
    for (int n = 0; n < samples; ++n) in >> u(k, n);
  ASSERT_TRUE(in) << "truncated reference file";
  const MbarResult result = solve_mbar(u, counts);
  EXPECT_TRUE(result.converged) << "gradient " << result.max_gradient;
  // docs/analysis.md states the agreement (7e-12 measured); the test holds it to 1e-10.
  for (int k = 0; k < states; ++k) EXPECT_NEAR(result.free_energies(k), reference[k], 1e-10) << "state " << k;
  for (int k = 0; k < states; ++k) EXPECT_NEAR(result.overlap.row(k).sum(), 1.0, 1e-10);
  // The unsampled state (N_1 = 0) has a free energy but, as in pymbar, no overlap with the others
  // (O_ij carries N_j); the sampled neighbours overlap well.
  EXPECT_EQ(result.overlap(0, 1), 0.0);
  EXPECT_GT(result.overlap(2, 3), 0.03);
  EXPECT_EQ(smallest_neighbour_overlap(result), 0.0);
}

TEST(Mbar, RecoversExactFreeEnergiesOfHarmonicStates) {
  const HarmonicLadder ladder{{1.0, 2.0, 4.0, 8.0}, {0.0, 0.2, 0.4, 0.6}, {400, 400, 400, 400}};
  std::vector<double> last;
  std::mt19937_64 engine(42);
  for (int repeat = 0; repeat < 20; ++repeat) {
    const MbarResult r = solve_mbar(ladder.sample(engine), ladder.counts);
    ASSERT_TRUE(r.converged);
    last.push_back(r.free_energies(3));
  }
  double mean = 0, square = 0;
  for (double f : last) mean += f / last.size();
  for (double f : last) square += (f - mean) * (f - mean);
  const double spread = std::sqrt(square / (last.size() - 1));
  const double exact = 0.5 * std::log(8.0);
  EXPECT_NEAR(mean, exact, 3 * spread / std::sqrt(double(last.size())));
  EXPECT_LT(spread, 0.05);  // and the estimates are precise
}

// From state 0 alone, exponential averaging exp(-(u_1 - u_0)) over a shift of 6 standard
// deviations is dominated by the few samples in the far tail and misses the exact 0 by several
// kT; MBAR over a ladder of overlapping states gets it, and its overlap matrix tells the two apart.
TEST(Mbar, ALadderConvergesWhereOneSidedAveragingFails) {
  std::mt19937_64 engine(7);
  const HarmonicLadder two{{1.0, 1.0}, {0.0, 6.0}, {2000, 0}};
  const Eigen::MatrixXd u = two.sample(engine);
  double naive = 0;
  {
    Eigen::VectorXd work = -(u.row(1) - u.row(0)).transpose();
    const double top = work.maxCoeff();
    naive = -(top + std::log((work.array() - top).exp().mean()));
  }
  EXPECT_GT(std::abs(naive), 2.0) << "one-sided averaging should fail here, got " << naive;
  EXPECT_LT(smallest_neighbour_overlap(solve_mbar(u, two.counts)), 1e-3);  // and says so

  HarmonicLadder ladder;
  for (int k = 0; k <= 12; ++k) {
    ladder.springs.push_back(1.0);
    ladder.centres.push_back(0.5 * k);
    ladder.counts.push_back(300);
  }
  // f_12 = 0 exactly (equal springs). One ladder's estimate scatters by about 0.09 kT, so a fixed
  // tolerance of 0.1 would be one standard deviation: the tolerance comes from 20 independent
  // ladders instead (their mean within 4 standard errors of 0, and each within 5 of their sd).
  std::vector<double> f12;
  for (int repeat = 0; repeat < 20; ++repeat) {
    const MbarResult r = solve_mbar(ladder.sample(engine), ladder.counts);
    ASSERT_TRUE(r.converged);
    EXPECT_GT(smallest_neighbour_overlap(r), 0.03);
    f12.push_back(r.free_energies(12));
  }
  double mean = 0, variance = 0;
  for (double f : f12) mean += f / f12.size();
  for (double f : f12) variance += (f - mean) * (f - mean) / (f12.size() - 1);
  const double sd = std::sqrt(variance);
  EXPECT_NEAR(mean, 0.0, 4 * sd / std::sqrt(20.0));
  for (double f : f12) EXPECT_NEAR(f, 0.0, 5 * sd);
  EXPECT_LT(sd, 0.3);  // 300 samples per state resolve f_12 to a fraction of a kT
}

TEST(Mbar, WeightsOfAStateGiveItsAverages) {
  std::mt19937_64 engine(3);
  const HarmonicLadder ladder{{1.0, 1.0, 1.0}, {0.0, 0.5, 1.0}, {1000, 1000, 1000}};
  std::vector<double> x;
  const Eigen::MatrixXd u = ladder.sample(engine, &x);
  const MbarResult r = solve_mbar(u, ladder.counts);
  // A state between the sampled ones (centre 0.75): f = 0 (same spring), <x> = 0.75.
  Eigen::VectorXd between(x.size());
  for (std::size_t n = 0; n < x.size(); ++n) between(n) = 0.5 * (x[n] - 0.75) * (x[n] - 0.75);
  double f = 1;
  const Eigen::VectorXd w = mbar_weights(r, between, &f);
  EXPECT_NEAR(w.sum(), 1.0, 1e-12);
  EXPECT_NEAR(f, 0.0, 0.05);
  double mean_x = 0;
  for (std::size_t n = 0; n < x.size(); ++n) mean_x += w(n) * x[n];
  EXPECT_NEAR(mean_x, 0.75, 0.05);
  // The weights of a sampled state reproduce its free energy.
  double f2 = 0;
  mbar_weights(r, u.row(2).transpose(), &f2);
  EXPECT_NEAR(f2, r.free_energies(2), 1e-10);
}

TEST(Mbar, RefusesInconsistentInput) {
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(2, 4);
  EXPECT_THROW(solve_mbar(u, {2, 1}), std::invalid_argument);     // counts do not add up
  EXPECT_THROW(solve_mbar(u, {2, 2, 0}), std::invalid_argument);  // counts for 3 states
  u(0, 1) = INFINITY;  // a sample of state 0 with no weight in state 0
  EXPECT_THROW(solve_mbar(u, {2, 2}), std::invalid_argument);
  u(0, 1) = NAN;
  EXPECT_THROW(solve_mbar(u, {2, 2}), std::invalid_argument);
  u(0, 1) = 0;
  EXPECT_THROW(mbar_weights(solve_mbar(u, {2, 2}), Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

}  // namespace
}  // namespace memtube
