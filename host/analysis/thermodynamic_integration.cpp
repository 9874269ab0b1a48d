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
    out.value = out.error = std::nan("");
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
  return out;
}

}  // namespace memtube
