// Bennett's acceptance ratio (host/analysis/bar.cpp): pymbar's BAR on stored work values
// (tests/data/bar_gaussian.txt, made and checked by make_pymbar_references.py), Gaussian work that
// obeys Crooks' theorem exactly, the case where the naive one-sided exponential average fails, and
// nonequilibrium switching of a harmonic trap whose stiffness is changed at finite speed.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "memtube/bar.hpp"

namespace memtube {
namespace {

std::vector<double> numbers_of(const std::string& line) {
  std::istringstream in(line);
  std::vector<double> out;
  for (double v; in >> v;) out.push_back(v);
  return out;
}

TEST(Bar, EqualsPymbarOnStoredWorkValues) {
  std::ifstream in(std::string(MEMTUBE_SOURCE_DIR) + "/tests/data/bar_gaussian.txt");
  ASSERT_TRUE(in) << "tests/data/bar_gaussian.txt";
  std::string counts, reference, forward, reverse;
  std::getline(in, counts);
  std::getline(in, reference);
  std::getline(in, forward);
  std::getline(in, reverse);
  const std::vector<double> pymbar = numbers_of(reference), w_f = numbers_of(forward),
                            w_r = numbers_of(reverse);
  ASSERT_EQ(w_f.size(), 300u);
  ASSERT_EQ(w_r.size(), 200u);
  const BarEstimate e = bar_free_energy(w_f, w_r);
  EXPECT_NEAR(e.delta_f, pymbar[0], 1e-9);
  EXPECT_NEAR(e.error, pymbar[1], 1e-9);
  EXPECT_THROW(bar_free_energy({}, w_r), std::invalid_argument);
  EXPECT_THROW(bar_free_energy(w_f, {1.0, std::nan("")}), std::invalid_argument);
}

// Crooks-consistent Gaussian work: w_F ~ N(dF + s^2/2, s^2), w_R ~ N(-dF + s^2/2, s^2).
struct GaussianWork {
  double delta_f, spread;
  std::vector<double> forward(std::mt19937_64& engine, int n) const {
    std::normal_distribution<double> w(delta_f + spread * spread / 2, spread);
    std::vector<double> out(n);
    for (double& x : out) x = w(engine);
    return out;
  }
  std::vector<double> reverse(std::mt19937_64& engine, int n) const {
    std::normal_distribution<double> w(-delta_f + spread * spread / 2, spread);
    std::vector<double> out(n);
    for (double& x : out) x = w(engine);
    return out;
  }
};

TEST(Bar, IsUnbiasedOnCrooksWorkAndItsErrorIsTheSpread) {
  const GaussianWork work{2.5, 2.0};
  std::mt19937_64 engine(31);
  const int trials = 400;
  std::vector<double> estimates;
  double stated = 0;
  for (int t = 0; t < trials; ++t) {
    const BarEstimate e = bar_free_energy(work.forward(engine, 400), work.reverse(engine, 300));
    estimates.push_back(e.delta_f);
    stated += e.error / trials;
  }
  double m = 0, v = 0;
  for (double e : estimates) m += e / trials;
  for (double e : estimates) v += (e - m) * (e - m) / (trials - 1);
  EXPECT_NEAR(m, work.delta_f, 4 * std::sqrt(v / trials));
  EXPECT_NEAR(stated, std::sqrt(v), 0.15 * std::sqrt(v));
}

TEST(Bar, StaysUnbiasedWhereTheOneSidedExponentialAverageFails) {
  // Broad work (s = 4 kT): exp(-w) is carried by rare low-w samples that 500 draws miss, so
  // Zwanzig's -ln <exp(-w_F)> lies kT above dF; BAR, using both directions, does not.
  const GaussianWork work{1.0, 4.0};
  std::mt19937_64 engine(7);
  double bar = 0, zwanzig = 0, bar_error = 0;
  const int trials = 50;
  for (int t = 0; t < trials; ++t) {
    const std::vector<double> w_f = work.forward(engine, 500), w_r = work.reverse(engine, 500);
    const BarEstimate e = bar_free_energy(w_f, w_r);
    bar += e.delta_f / trials;
    bar_error += e.error / trials;
    double top = -1e300;
    for (double w : w_f) top = std::max(top, -w);
    double sum = 0;
    for (double w : w_f) sum += std::exp(-w - top);
    zwanzig += -(top + std::log(sum / w_f.size())) / trials;
  }
  const double error_of_mean = bar_error / std::sqrt(double(trials));
  EXPECT_NEAR(bar, work.delta_f, 4 * error_of_mean);
  EXPECT_GT(zwanzig - work.delta_f, 1.0);  // the naive estimate is biased by more than 1 kT
}

// One switch of a particle in the trap u(x; lambda) = k(lambda) x^2 / 2, k = k0 + lambda (k1 - k0):
// lambda moves in `increments` equal steps (the work is the energy change at fixed x), with
// `sweeps` Metropolis moves of x between them. Delta F = ln(k1 / k0) / 2 exactly.
double switching_work(std::mt19937_64& engine, double k_from, double k_to, int increments, int sweeps) {
  std::normal_distribution<double> start(0, 1 / std::sqrt(k_from));
  std::uniform_real_distribution<double> uniform(0, 1);
  double x = start(engine), work = 0;
  for (int i = 0; i < increments; ++i) {
    const double k_old = k_from + (k_to - k_from) * i / increments;
    const double k_new = k_from + (k_to - k_from) * (i + 1) / increments;
    work += 0.5 * (k_new - k_old) * x * x;
    for (int s = 0; s < sweeps; ++s) {
      const double trial = x + (uniform(engine) - 0.5) * 1.5 / std::sqrt(k_new);
      if (uniform(engine) < std::exp(-0.5 * k_new * (trial * trial - x * x))) x = trial;
    }
  }
  return work;
}

TEST(Bar, NonequilibriumSwitchingOfAStiffenedTrapGivesItsExactFreeEnergy) {
  const double k0 = 1, k1 = 9, exact = 0.5 * std::log(k1 / k0);
  std::mt19937_64 engine(2015);
  for (int increments : {2, 10, 50}) {  // fast (far from equilibrium) to slow switches
    std::vector<double> w_f, w_r;
    for (int n = 0; n < 2000; ++n) {
      w_f.push_back(switching_work(engine, k0, k1, increments, 1));
      w_r.push_back(switching_work(engine, k1, k0, increments, 1));
    }
    const BarEstimate e = bar_free_energy(w_f, w_r);
    EXPECT_NEAR(e.delta_f, exact, 4 * e.error) << increments << " increments";
    // Dissipation: the mean forward work exceeds Delta F, more for faster switches.
    double mean = 0;
    for (double w : w_f) mean += w / w_f.size();
    EXPECT_GT(mean, exact) << increments << " increments";
  }
}

}  // namespace
}  // namespace memtube
