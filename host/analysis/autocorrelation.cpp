#include "memtube/autocorrelation.hpp"

#include <stdexcept>

namespace memtube {

double statistical_inefficiency(const std::vector<double>& x, bool fast) {
  const std::size_t n = x.size();
  if (n < 2) return 1.0;
  double mean = 0;
  for (double v : x) mean += v;
  mean /= n;
  std::vector<double> d(n);
  double variance = 0;
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = x[i] - mean;
    variance += d[i] * d[i];
  }
  variance /= n;
  if (!(variance > 0)) return 1.0;
  constexpr std::size_t min_lag = 3;
  double g = 1.0;
  std::size_t t = 1, increment = 1;
  while (t < n - 1) {
    double c = 0;
    for (std::size_t i = 0; i + t < n; ++i) c += d[i] * d[i + t];
    c /= (n - t) * variance;
    if (c <= 0 && t > min_lag) break;
    g += 2.0 * c * (1.0 - static_cast<double>(t) / n) * increment;
    t += increment;
    if (fast) ++increment;  // the next lag is further away, and counts for as many
  }
  return g < 1.0 ? 1.0 : g;
}

Equilibration detect_equilibration(const std::vector<double>& x, std::size_t skip, bool fast) {
  if (skip < 1) throw std::invalid_argument("detect_equilibration: skip must be >= 1");
  Equilibration best;
  const std::size_t n = x.size();
  if (n < 3) {
    best.effective_samples = static_cast<double>(n);
    return best;
  }
  bool first = true;
  for (std::size_t start = 0; start + 1 < n; start += skip) {
    const std::vector<double> rest(x.begin() + static_cast<std::ptrdiff_t>(start), x.end());
    double mean = 0, spread = 0;
    for (double v : rest) mean += v / rest.size();
    for (double v : rest) spread += (v - mean) * (v - mean);
    // A constant remainder: pymbar takes g = N - start + 1 (one effective sample).
    const double g = spread > 0 ? statistical_inefficiency(rest, fast) : static_cast<double>(n - start + 1);
    const double effective = static_cast<double>(n - start + 1) / g;
    if (first || effective > best.effective_samples) {
      best = {start, g, effective};
      first = false;
    }
  }
  return best;
}

}  // namespace memtube
