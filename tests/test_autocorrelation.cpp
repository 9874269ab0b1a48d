// Statistical inefficiency and equilibration detection (host/analysis/autocorrelation.cpp)
// against pymbar on a stored series, on AR(1) series of known correlation, and where discarding a
// fixed fraction fails.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include "memtube/autocorrelation.hpp"

namespace memtube {
namespace {

std::vector<double> ar1(double phi, std::size_t n, unsigned seed) {
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> x(n, 0.0);
  x[0] = normal(engine) / std::sqrt(1 - phi * phi);
  for (std::size_t i = 1; i < n; ++i) x[i] = phi * x[i - 1] + normal(engine);
  return x;
}

double mean_of(const std::vector<double>& x, std::size_t start) {
  double s = 0;
  for (std::size_t i = start; i < x.size(); ++i) s += x[i];
  return s / (x.size() - start);
}

TEST(Autocorrelation, EqualsPymbarOnAStoredSeries) {
  std::ifstream in(std::string(MEMTUBE_SOURCE_DIR) + "/tests/data/timeseries_ar1.txt");
  ASSERT_TRUE(in) << "tests/data/timeseries_ar1.txt (tests/data/make_pymbar_references.py writes it)";
  std::size_t n = 0;
  double g = 0, start = 0, g_rest = 0, effective = 0;
  in >> n >> g >> start >> g_rest >> effective;
  std::vector<double> x(n);
  for (double& v : x) in >> v;
  ASSERT_TRUE(in);
  EXPECT_NEAR(statistical_inefficiency(x), g, 1e-9 * g);
  const Equilibration e = detect_equilibration(x);
  EXPECT_EQ(e.start, static_cast<std::size_t>(start));
  // pymbar keeps these two in single precision.
  EXPECT_NEAR(e.inefficiency, g_rest, 1e-6 * g_rest);
  EXPECT_NEAR(e.effective_samples, effective, 1e-6 * effective);
}

TEST(Autocorrelation, ARSeriesHaveTheirKnownInefficiency) {
  for (double phi : {0.0, 0.5, 0.8}) {
    const double exact = (1 + phi) / (1 - phi);
    const double g = statistical_inefficiency(ar1(phi, 100000, 3));
    EXPECT_NEAR(g, exact, 0.1 * exact) << "phi " << phi;
  }
  EXPECT_EQ(statistical_inefficiency(std::vector<double>(50, 2.0)), 1.0);  // constant
}

// A transient over the first 30 % of the run: the usual fixed discard of 10 % leaves a mean many
// standard errors off the equilibrium value 0; the detected start does not.
TEST(Autocorrelation, DetectionFindsAnEquilibrationAFixedFractionMisses) {
  std::vector<double> x = ar1(0.8, 20000, 11);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] += 10.0 * std::exp(-static_cast<double>(i) / 3000.0);
  // The equilibrium standard error of a mean over the samples from `start`: AR(1) variance
  // 1 / (1 - phi^2) times g = (1 + phi) / (1 - phi) over the sample count.
  auto standard_error = [&](std::size_t start) {
    return std::sqrt(1.0 / (1 - 0.64) * 9.0 / (x.size() - start));
  };
  const std::size_t fixed = x.size() / 10;
  EXPECT_GT(std::abs(mean_of(x, fixed)), 5 * standard_error(fixed));
  const Equilibration e = detect_equilibration(x, 20);
  EXPECT_GT(e.start, fixed);
  EXPECT_LT(std::abs(mean_of(x, e.start)), 3 * standard_error(e.start));
  EXPECT_GT(e.effective_samples, 500);
}

}  // namespace
}  // namespace memtube
