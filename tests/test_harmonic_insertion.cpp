#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "memtube/harmonic_insertion.hpp"

namespace memtube {
namespace {

constexpr double kPi = 3.14159265358979323846;

HarmonicInsertionInput paper_field(double box_x, double box_y, double sigma) {
  HarmonicInsertionInput in;
  in.kappa = 20;
  in.sigma = sigma;
  in.c0 = 0.8;
  in.epsilon2 = 6.3;
  in.box_x = box_x;
  in.box_y = box_y;
  return in;
}

// A large frame: the mode sum becomes the integral
//   (kappa / 2) int d^2q / (2 pi)^2 |g_q|^2 sigma / (kappa q^2 + sigma)
//   = (pi / 2) sigma eps^4 C0^2 e^x E1(x),  x = sigma eps^2 / kappa,
// an independent closed form (E1 by the standard library's exponential integral).
TEST(HarmonicInsertion, ALargeFrameGivesTheContinuumIntegral) {
  for (double sigma : {0.05, 0.5, 3.0}) {
    const HarmonicInsertion h = harmonic_insertion(paper_field(2000, 2000, sigma));
    const double x = sigma * 6.3 / 20, e1 = -std::expint(-x);
    const double integral = 0.5 * kPi * sigma * 6.3 * 6.3 * 0.64 * std::exp(x) * e1;
    EXPECT_NEAR(h.tension_term, integral, 2e-3 * integral) << "sigma " << sigma;
    EXPECT_LT(h.zero_mode, 3e-3);  // (kappa / 2A) |g_0|^2 = 2.5e-3 here: it vanishes with the area
    EXPECT_TRUE(h.stable);
  }
}

// The two routes agree: a - 2 var_0(b) (the Gaussian coupling's free energy) equals the mode sum
// (Parseval: (kappa / 2A) sum_q |g_q|^2 = a for a frame much wider than the field).
TEST(HarmonicInsertion, IsTheCouplingsGaussianFreeEnergy) {
  for (double sigma : {-0.1, 0.0, 0.7}) {
    const HarmonicInsertion h = harmonic_insertion(paper_field(38.76, 33.57, sigma));
    EXPECT_NEAR(h.coupling_a - 2 * h.variance_b, h.mu_ex, 1e-9 * h.coupling_a) << sigma;
    EXPECT_NEAR(h.coupling_a, 126.67, 0.01);
  }
}

// Limits: a stiff frame cannot bend under the field (mu -> a); a tensionless one keeps only the
// q = 0 term, (kappa / 2A) (2 pi eps^2 C0)^2 (7.71 kT on the paper's 30 x 30 frame at l = 1.292:
// the value the docs cite as the harmonic anchor at zero tension); a negative tension lowers mu,
// without bound as the lowest mode goes soft, and past that the frame buckles (no harmonic value).
TEST(HarmonicInsertion, LimitsAndTheBucklingInstability) {
  const double lx = 30 * 1.292, ly = 30 * 1.292 * std::sqrt(3.0) / 2;
  const HarmonicInsertion stiff = harmonic_insertion(paper_field(lx, ly, 1e7));
  EXPECT_NEAR(stiff.mu_ex, stiff.coupling_a, 1e-3 * stiff.coupling_a);
  const HarmonicInsertion flat = harmonic_insertion(paper_field(lx, ly, 0));
  const double g0 = 2 * kPi * 6.3 * 0.8;
  EXPECT_NEAR(flat.zero_mode, 20 / (2 * lx * ly) * g0 * g0, 1e-12);
  EXPECT_DOUBLE_EQ(flat.tension_term, 0);
  EXPECT_NEAR(flat.mu_ex, 7.71, 0.01);
  double previous = flat.mu_ex;
  const double q_min = 2 * kPi / lx, soft = -20 * q_min * q_min;
  for (double fraction : {0.3, 0.6, 0.9, 0.99}) {
    const HarmonicInsertion h = harmonic_insertion(paper_field(lx, ly, fraction * soft));
    ASSERT_TRUE(h.stable);
    EXPECT_LT(h.mu_ex, previous) << fraction;
    previous = h.mu_ex;
  }
  EXPECT_LT(previous, -100);  // near the instability
  const HarmonicInsertion buckled = harmonic_insertion(paper_field(lx, ly, 1.01 * soft));
  EXPECT_FALSE(buckled.stable);
  EXPECT_TRUE(std::isnan(buckled.mu_ex));
}

// Modes beyond the lattice cannot follow the field: they count in full (w = 1).
TEST(HarmonicInsertion, ModesBeyondTheLatticeCountInFull) {
  HarmonicInsertionInput in = paper_field(38.76, 33.57, 0.3);
  const HarmonicInsertion all = harmonic_insertion(in);
  in.q_lattice = 0.3;  // far inside the field's spectrum
  const HarmonicInsertion cut = harmonic_insertion(in);
  EXPECT_GT(cut.beyond_lattice, 0);
  EXPECT_GT(cut.mu_ex, all.mu_ex);
  EXPECT_NEAR(cut.coupling_a - 2 * cut.variance_b, cut.mu_ex, 1e-9 * cut.coupling_a);
}

// Synthetic couplings with a known answer: a fixed, b Gaussian of variance v, so
// mu = -ln <exp(-(a - 2b))> = a - 2 v exactly. With v = 15 the exponential average over 2e4
// samples misses the tail that carries the weight (it is biased by tens of kT: the naive method
// fails); the second cumulant recovers mu within its block error.
TEST(HarmonicInsertion, TheGaussianEstimateRecoversAKnownFreeEnergyWhereExponentialAveragingFails) {
  std::mt19937_64 rng(25);
  const double a = 126.67, v = 20;
  std::normal_distribution<double> normal(0, std::sqrt(v));
  std::vector<double> as(20000, a), bs;
  for (std::size_t i = 0; i < as.size(); ++i) bs.push_back(normal(rng));
  const GaussianInsertion g = gaussian_insertion(as, bs, 0.0);
  const double exact = a - 2 * v;
  ASSERT_GT(g.mu_ex_err, 0);
  EXPECT_NEAR(g.mu_ex, exact, 4 * g.mu_ex_err);
  EXPECT_LT(g.mu_ex_err, 1.0);
  EXPECT_NEAR(g.variance_b, v, 0.05 * v);
  double log_sum = -INFINITY;
  for (double b : bs) {
    const double x = -(a - 2 * b), hi = std::max(log_sum, x);
    log_sum = hi + std::log(std::exp(log_sum - hi) + std::exp(x - hi));
  }
  const double naive = -(log_sum - std::log(double(bs.size())));
  EXPECT_GT(naive - exact, 10);  // the naive estimate is off by more than 10 kT
  // The exclusion term is added as given.
  EXPECT_DOUBLE_EQ(gaussian_insertion(as, bs, 0.25).mu_ex, g.mu_ex + 0.25);
}

}  // namespace
}  // namespace memtube
