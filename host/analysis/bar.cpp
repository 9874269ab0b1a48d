#include "memtube/bar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace memtube {

namespace {

// ln(1 / (1 + e^x)) without overflow.
double log_fermi(double x) { return x > 0 ? -x - std::log1p(std::exp(-x)) : -std::log1p(std::exp(x)); }

// ln sum_i exp(v_i).
double log_sum_exp(const std::vector<double>& v) {
  const double top = *std::max_element(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += std::exp(x - top);
  return top + std::log(sum);
}

// ln sum_F f(M + w_F - dF) - ln sum_R f(-M + w_R + dF): increasing in dF, zero at the estimate.
double imbalance(const std::vector<double>& forward, const std::vector<double>& reverse, double shift,
                 double delta_f) {
  std::vector<double> f(forward.size()), r(reverse.size());
  for (std::size_t i = 0; i < forward.size(); ++i) f[i] = log_fermi(shift + forward[i] - delta_f);
  for (std::size_t i = 0; i < reverse.size(); ++i) r[i] = log_fermi(-shift + reverse[i] + delta_f);
  return log_sum_exp(f) - log_sum_exp(r);
}

}  // namespace

BarEstimate bar_free_energy(const std::vector<double>& forward_work,
                            const std::vector<double>& reverse_work) {
  if (forward_work.empty() || reverse_work.empty())
    throw std::invalid_argument("BAR needs forward and reverse work values");
  for (const auto* side : {&forward_work, &reverse_work})
    for (double w : *side)
      if (!std::isfinite(w)) throw std::invalid_argument("BAR: a work value is not finite");
  const double n_f = static_cast<double>(forward_work.size()), n_r = static_cast<double>(reverse_work.size());
  const double shift = std::log(n_f / n_r);
  // Bracket from the ranges of the work values (the root lies between -max w_R and max w_F, widened).
  const auto [f_low, f_high] = std::minmax_element(forward_work.begin(), forward_work.end());
  const auto [r_low, r_high] = std::minmax_element(reverse_work.begin(), reverse_work.end());
  double low = std::min(*f_low, -*r_high) - 1, high = std::max(*f_high, -*r_low) + 1;
  for (int widen = 0; imbalance(forward_work, reverse_work, shift, low) > 0 && widen < 60; ++widen)
    low -= (high - low);
  for (int widen = 0; imbalance(forward_work, reverse_work, shift, high) < 0 && widen < 60; ++widen)
    high += (high - low);
  for (int i = 0; i < 200 && high - low > 4 * std::numeric_limits<double>::epsilon() * (1 + std::abs(low));
       ++i) {
    const double middle = 0.5 * (low + high);
    (imbalance(forward_work, reverse_work, shift, middle) > 0 ? high : low) = middle;
  }
  BarEstimate out;
  out.delta_f = 0.5 * (low + high);
  // Asymptotic variance (pymbar's "BAR" method): <f^2>/(n <f>^2) on each side minus 1/n_F + 1/n_R.
  const double c = shift - out.delta_f;
  double mf = 0, mf2 = 0, mr = 0, mr2 = 0;
  for (double w : forward_work) {
    const double f = std::exp(log_fermi(w + c));
    mf += f / n_f;
    mf2 += f * f / n_f;
  }
  for (double w : reverse_work) {
    const double f = std::exp(log_fermi(w - c));
    mr += f / n_r;
    mr2 += f * f / n_r;
  }
  const double variance = mf2 / (mf * mf) / n_f + mr2 / (mr * mr) / n_r - (n_f + n_r) / (n_f * n_r);
  out.error = variance >= 0 ? std::sqrt(variance) : std::numeric_limits<double>::quiet_NaN();
  return out;
}

}  // namespace memtube
