#include "memtube/harmonic_insertion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace memtube {

HarmonicInsertion harmonic_insertion(const HarmonicInsertionInput& in) {
  HarmonicInsertion out;
  const double pi = 3.14159265358979323846, area = in.box_x * in.box_y;
  const double dqx = 2 * pi / in.box_x, dqy = 2 * pi / in.box_y;
  const double g0 = 2 * pi * in.epsilon2 * in.c0;  // g_q at q = 0
  out.coupling_a = 0.5 * pi * in.kappa * in.c0 * in.c0 * in.epsilon2;
  const double q_min = std::min(dqx, dqy);
  out.stable = in.kappa * q_min * q_min + in.sigma > 0;
  // |g_q|^2 = g0^2 exp(-q^2 eps^2): modes with q^2 eps^2 > 60 add less than e^-60 of the rest.
  const double q_reach = std::sqrt(60 / in.epsilon2);
  const int n_max = static_cast<int>(q_reach / dqx) + 1, m_max = static_cast<int>(q_reach / dqy) + 1;
  const double prefactor = in.kappa / (2 * area);
  out.zero_mode = prefactor * g0 * g0;
  for (int m = -m_max; m <= m_max; ++m)
    for (int n = -n_max; n <= n_max; ++n) {
      if (n == 0 && m == 0) continue;
      const double q2 = (n * dqx) * (n * dqx) + (m * dqy) * (m * dqy);
      const double weight = g0 * g0 * std::exp(-q2 * in.epsilon2);
      if (in.q_lattice > 0 && q2 > in.q_lattice * in.q_lattice) {
        out.beyond_lattice += prefactor * weight;
      } else {
        out.tension_term += prefactor * weight * in.sigma / (in.kappa * q2 + in.sigma);
        out.variance_b += 0.5 * prefactor * weight * in.kappa * q2 / (in.kappa * q2 + in.sigma);
      }
    }
  out.mu_ex = out.stable ? out.zero_mode + out.beyond_lattice + out.tension_term
                         : std::numeric_limits<double>::quiet_NaN();
  if (!out.stable) out.variance_b = std::numeric_limits<double>::infinity();
  return out;
}

namespace {

// <dE> - var(dE) / 2 of dE = a - 2 b over samples [begin, end).
double second_cumulant(const std::vector<double>& a, const std::vector<double>& b, std::size_t begin,
                       std::size_t end) {
  double mean = 0, square = 0;
  const double n = static_cast<double>(end - begin);
  for (std::size_t i = begin; i < end; ++i) mean += a[i] - 2 * b[i];
  mean /= n;
  for (std::size_t i = begin; i < end; ++i) square += (a[i] - 2 * b[i] - mean) * (a[i] - 2 * b[i] - mean);
  return mean - 0.5 * square / (n - 1);
}

}  // namespace

GaussianInsertion gaussian_insertion(const std::vector<double>& a, const std::vector<double>& b,
                                     double exclusion) {
  GaussianInsertion g;
  const std::size_t n = std::min(a.size(), b.size());
  g.samples = static_cast<long>(n);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (n < 2) {
    g.mean_a = g.mean_b = g.variance_b = g.mu_ex = g.mu_ex_err = nan;
    return g;
  }
  for (std::size_t i = 0; i < n; ++i) {
    g.mean_a += a[i] / n;
    g.mean_b += b[i] / n;
  }
  for (std::size_t i = 0; i < n; ++i) g.variance_b += (b[i] - g.mean_b) * (b[i] - g.mean_b) / (n - 1);
  g.mu_ex = second_cumulant(a, b, 0, n) + exclusion;
  // Block error: the spread of the estimate over 10 consecutive blocks.
  const std::size_t blocks = 10, length = n / blocks;
  if (length < 2) {
    g.mu_ex_err = nan;
    return g;
  }
  double mean = 0, square = 0;
  std::vector<double> values;
  for (std::size_t k = 0; k < blocks; ++k)
    values.push_back(second_cumulant(a, b, k * length, (k + 1) * length));
  for (double v : values) mean += v / blocks;
  for (double v : values) square += (v - mean) * (v - mean);
  g.mu_ex_err = std::sqrt(square / (blocks - 1) / blocks);
  return g;
}

}  // namespace memtube
