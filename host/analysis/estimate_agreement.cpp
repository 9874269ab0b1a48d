#include "memtube/estimate_agreement.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace memtube {

namespace {

// The standard normal quantile, by bisection on the normal distribution function (to double
// precision: 200 halvings of [-40, 40]; called a few times per analysis).
double normal_quantile(double p) {
  double low = -40, high = 40;
  for (int i = 0; i < 200 && high - low > 1e-15; ++i) {
    const double middle = 0.5 * (low + high);
    (0.5 * std::erfc(-middle / std::sqrt(2.0)) < p ? low : high) = middle;
  }
  return 0.5 * (low + high);
}

}  // namespace

double chi_square_quantile(int dof, double probability) {
  if (dof < 1 || !(probability > 0 && probability < 1))
    throw std::invalid_argument("chi_square_quantile: dof >= 1 and 0 < probability < 1");
  const double z = normal_quantile(probability);
  // One degree of freedom is the square of a normal variable: exact.
  if (dof == 1) {
    const double two_sided = normal_quantile(0.5 + probability / 2);
    return two_sided * two_sided;
  }
  const double k = dof, h = 2.0 / (9.0 * k);
  const double cube = 1 - h + z * std::sqrt(h);
  return k * cube * cube * cube;
}

EstimateAgreement agreement_of_parts(const std::vector<double>& values, double pooled_error, double level) {
  EstimateAgreement result;
  result.parts = static_cast<int>(values.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  result.standard_error = result.ratio = result.limit = nan;
  if (result.parts < 2) return result;
  double mean = 0;
  for (double v : values) mean += v / result.parts;
  double square = 0;
  for (double v : values) square += (v - mean) * (v - mean);
  result.standard_error = std::sqrt(square / (result.parts - 1) / result.parts);
  result.limit = chi_square_quantile(result.parts - 1, level) / (result.parts - 1);
  if (!std::isfinite(result.standard_error)) {  // a part without an estimate: cannot agree
    result.agree = false;
    return result;
  }
  if (!(pooled_error > 0) || !std::isfinite(pooled_error)) return result;
  result.ratio = (result.standard_error / pooled_error) * (result.standard_error / pooled_error);
  result.agree = result.ratio <= result.limit;
  return result;
}

}  // namespace memtube
