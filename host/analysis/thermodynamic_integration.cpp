#include "memtube/thermodynamic_integration.hpp"

#include <cmath>
#include <stdexcept>

namespace memtube {

TrapezoidIntegral trapezoid_integral(const std::vector<double>& x, const std::vector<double>& y,
                                     const std::vector<double>& y_err) {
  if (y.size() != x.size() || y_err.size() != x.size())
    throw std::invalid_argument("trapezoid_integral: x, y and their errors differ in length");
  TrapezoidIntegral out;
  if (x.size() < 2) {
    out.value = out.error = out.quadrature_error = std::nan("");
    return out;
  }
  double variance = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (k > 0 && !(x[k] > x[k - 1])) throw std::invalid_argument("trapezoid_integral: x must increase");
    // Each point carries half of the intervals on either side.
    const double left = k > 0 ? x[k] - x[k - 1] : 0, right = k + 1 < x.size() ? x[k + 1] - x[k] : 0;
    const double weight = 0.5 * (left + right);
    out.value += weight * y[k];
    variance += weight * weight * y_err[k] * y_err[k];
  }
  out.error = std::sqrt(variance);
  out.quadrature_error = std::abs(out.value - simpson_integral(x, y));
  return out;
}

double simpson_integral(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size() < 3 ? 0 : x.size() - 1;  // intervals
  if (n == 0 || y.size() != x.size()) return std::nan("");
  double sum = 0;
  // Pairs of intervals (h0, h1): the integral of the parabola through their three points.
  for (std::size_t i = 0; i + 1 < n; i += 2) {
    const double h0 = x[i + 1] - x[i], h1 = x[i + 2] - x[i + 1];
    sum += (h0 + h1) / 6 *
           ((2 - h1 / h0) * y[i] + (h0 + h1) * (h0 + h1) / (h0 * h1) * y[i + 1] + (2 - h0 / h1) * y[i + 2]);
  }
  if (n % 2 == 1) {  // the last interval alone, on the parabola through the last three points
    const double h0 = x[n - 1] - x[n - 2], h1 = x[n] - x[n - 1];
    sum += (2 * h1 * h1 + 3 * h1 * h0) / (6 * (h0 + h1)) * y[n] +
           (h1 * h1 + 3 * h1 * h0) / (6 * h0) * y[n - 1] - h1 * h1 * h1 / (6 * h0 * (h0 + h1)) * y[n - 2];
  }
  return sum;
}

}  // namespace memtube
