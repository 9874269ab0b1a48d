// Thermodynamic integration next to MBAR (host/analysis/thermodynamic_integration.cpp and the
// staged point's <du/dlambda>, forward/backward tables): on a Gaussian test-field toy whose free
// energy is known exactly, and the case where the trapezoid rule fails: a curved <du/dlambda> on a
// coarse ladder, biased far beyond its statistical error.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "memtube/staged_results.hpp"
#include "memtube/thermodynamic_integration.hpp"
#include "staged_record_fixture.hpp"

namespace memtube {
namespace {

// The toy: a coordinate x with energy x^2 / 2 and a test field coupled by b = c x, a fixed, so
// E(lambda) = x^2 / 2 + lambda^2 a - 2 lambda c x. Then x ~ N(2 lambda c, 1) at lambda,
// <du/dlambda> = 2 lambda (a - 2 c^2) and Delta F = a - 2 c^2 exactly.
constexpr double kA = 4.0, kC = 1.5;
constexpr double kExact = kA - 2 * kC * kC;

TEST(ThermodynamicIntegration, TrapezoidIsExactForALinearIntegrandAndItsErrorIsTheSpread) {
  const std::vector<double> lambdas{0, 0.25, 0.5, 0.75, 1};
  std::mt19937_64 engine(17);
  std::normal_distribution<double> unit(0, 1);
  const int samples = 400, trials = 400;
  std::vector<double> estimates;
  double stated = 0;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> mean, err;
    for (double l : lambdas) {
      double sum = 0, square = 0;
      for (int n = 0; n < samples; ++n) {
        const double x = 2 * l * kC + unit(engine);
        const double d = 2 * l * kA - 2 * kC * x;
        sum += d;
        square += d * d;
      }
      mean.push_back(sum / samples);
      err.push_back(std::sqrt((square / samples - mean.back() * mean.back()) / (samples - 1)));
    }
    const TrapezoidIntegral ti = trapezoid_integral(lambdas, mean, err);
    estimates.push_back(ti.value);
    stated += ti.error / trials;
  }
  double m = 0, v = 0;
  for (double e : estimates) m += e / trials;
  for (double e : estimates) v += (e - m) * (e - m) / (trials - 1);
  // The mean of 400 estimates is within 4 standard errors of the exact value.
  EXPECT_NEAR(m, kExact, 4 * std::sqrt(v / trials));
  // The stated error matches the spread: the sd of a sample sd of 400 values is about 3.5 %.
  EXPECT_NEAR(stated, std::sqrt(v), 0.15 * std::sqrt(v));
  // Without noise, a linear integrand integrates exactly.
  const TrapezoidIntegral exact = trapezoid_integral(lambdas, {0, 0.25, 0.5, 0.75, 1}, {0, 0, 0, 0, 0});
  EXPECT_DOUBLE_EQ(exact.value, 0.5);
  EXPECT_DOUBLE_EQ(exact.error, 0.0);
}

TEST(ThermodynamicIntegration, ACoarseLadderOnACurvedIntegrandIsBiasedBeyondItsError) {
  // <du/dlambda> = exp(5 lambda) (a strong field's shape: flat, then steep): exact integral
  // (e^5 - 1) / 5. Three windows and errors of 0.5 % of each value: the trapezoid misses by far
  // more than its error (the quadrature error is not in it), and shrinks as h^2 when refined.
  auto integrand = [](double l) { return std::exp(5 * l); };
  const double exact = (std::exp(5.0) - 1) / 5;
  auto ladder = [&](int K) {
    std::vector<double> x, y, e;
    for (int k = 0; k < K; ++k) {
      x.push_back(double(k) / (K - 1));
      y.push_back(integrand(x.back()));
      e.push_back(0.005 * y.back());
    }
    return trapezoid_integral(x, y, e);
  };
  const TrapezoidIntegral coarse = ladder(3), fine = ladder(5), finer = ladder(9);
  EXPECT_GT(std::abs(coarse.value - exact), 10 * coarse.error);
  // Second order: halving h divides the bias by about 4.
  EXPECT_NEAR((coarse.value - exact) / (fine.value - exact), 4, 0.6);
  EXPECT_NEAR((fine.value - exact) / (finer.value - exact), 4, 0.2);
  // The quadrature error estimate (trapezoid - Simpson) covers the bias where it matters.
  EXPECT_GT(coarse.quadrature_error, 0.5 * std::abs(coarse.value - exact));
  EXPECT_GT(fine.quadrature_error, 0.5 * std::abs(fine.value - exact));
  EXPECT_THROW(trapezoid_integral({0, 0}, {1, 1}, {0, 0}), std::invalid_argument);
  EXPECT_THROW(trapezoid_integral({0, 1}, {1}, {0, 0}), std::invalid_argument);
  EXPECT_TRUE(std::isnan(trapezoid_integral({0}, {1}, {0}).value));
}

TEST(ThermodynamicIntegration, StagedPointsGiveTheToysDerivativesAndForwardBackwardEnds) {
  // The toy on a synthetic record: 5 windows, 2 ladders, every replica staying in its window,
  // b = c x with x drawn at that window's coupling (a = 4 in the fixture).
  const std::vector<double> lambdas{0, 0.25, 0.5, 0.75, 1};
  std::mt19937_64 engine(5);
  std::normal_distribution<double> unit(0, 1);
  std::vector<std::vector<double>> b(10, std::vector<double>(2000));
  for (int r = 0; r < 10; ++r)
    for (double& value : b[r]) value = kC * (2 * lambdas[r % 5] * kC + unit(engine));
  const RunRecord record = synthetic_staged_record(
      5, 2, 2000, lambdas, [](int r, int) { return r % 5; }, [&](int r, int i) { return b[r][i]; });
  const std::vector<StagedPoint> points = staged_points(record);
  ASSERT_EQ(points.size(), 1u);
  const StagedPoint& p = points.front();
  ASSERT_EQ(p.du_dlambda_mean.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    // Each window holds 4000 samples of sd 2c = 3: the mean within 4 of its standard errors.
    EXPECT_NEAR(p.du_dlambda_mean[k], 2 * lambdas[k] * (kA - 2 * kC * kC), 4 * 3 / std::sqrt(4000.0));
    EXPECT_NEAR(p.du_dlambda_err[k], 3 / std::sqrt(4000.0), 0.3 * 3 / std::sqrt(4000.0));
    // White samples in fixed windows: about one sample interval between independent samples (the
    // estimator of g on 2,000 white samples, summed until C(t) first falls to 0, reaches 1.3).
    EXPECT_GE(p.b_correlation_steps[k] / record.staged.interval, 1.0) << k;
    EXPECT_LT(p.b_correlation_steps[k] / record.staged.interval, 1.5) << k;
  }
  const TrapezoidIntegral ti = trapezoid_integral(p.lambdas, p.du_dlambda_mean, p.du_dlambda_err);
  EXPECT_NEAR(ti.value, kExact, 4 * ti.error);
  // MBAR and TI agree within their errors, and the full forward and backward fractions are MBAR's.
  EXPECT_NEAR(p.estimate.mu_ex, ti.value + p.estimate.exclusion,
              4 * std::hypot(ti.error, p.estimate.mu_ex_err));
  // BAR over neighbouring windows agrees with MBAR and the exact value within their errors.
  EXPECT_NEAR(p.bar_mu_ex, kExact + p.estimate.exclusion, 4 * p.bar_mu_ex_err);
  EXPECT_NEAR(p.bar_mu_ex, p.estimate.mu_ex, 4 * std::hypot(p.bar_mu_ex_err, p.estimate.mu_ex_err));
  ASSERT_EQ(p.forward_mu_ex.size(), 10u);
  ASSERT_EQ(p.backward_mu_ex.size(), 10u);
  EXPECT_NEAR(p.forward_mu_ex.back(), p.estimate.mu_ex, 1e-9);
  EXPECT_NEAR(p.backward_mu_ex.back(), p.estimate.mu_ex, 1e-9);
  // A tenth of the samples is noisier than all of them, but on a stationary chain within 4 errors.
  EXPECT_NEAR(p.forward_mu_ex.front(), p.estimate.mu_ex, 4 * std::sqrt(10.0) * p.estimate.mu_ex_err);
  EXPECT_NE(p.forward_mu_ex.front(), p.backward_mu_ex.front());
}

// Simpson's rule on irregular spacing is exact for quadratics, with an even and with an odd
// number of intervals; the trapezoid is not (its quadrature error is the difference).
TEST(ThermodynamicIntegration, SimpsonOnIrregularPointsIsExactForQuadratics) {
  auto f = [](double x) { return 3 * x * x + 2 * x + 1; };  // integral over [0, 1]: 3
  for (const std::vector<double>& x :
       {std::vector<double>{0, 0.1, 0.45, 0.7, 1}, std::vector<double>{0, 0.2, 0.3, 0.75, 0.9, 1},
        std::vector<double>{0, 0.4, 1}}) {
    std::vector<double> y, e(x.size(), 0);
    for (double v : x) y.push_back(f(v));
    EXPECT_NEAR(simpson_integral(x, y), 3.0, 1e-12) << x.size() << " points";
    const TrapezoidIntegral t = trapezoid_integral(x, y, e);
    EXPECT_GT(std::abs(t.value - 3.0), 1e-3);
    EXPECT_NEAR(t.quadrature_error, std::abs(t.value - 3.0), 1e-12);
  }
  EXPECT_TRUE(std::isnan(simpson_integral({0, 1}, {1, 1})));
}

}  // namespace
}  // namespace memtube
