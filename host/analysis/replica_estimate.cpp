#include "memtube/replica_estimate.hpp"

namespace memtube {

Estimate over_replicas(const std::vector<double>& values, const std::vector<double>& errors) {
  Estimate e;
  std::vector<double> finite;
  double own_error = std::nan("");
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::isfinite(values[i])) {
      finite.push_back(values[i]);
      own_error = i < errors.size() ? errors[i] : std::nan("");
    }
  e.replicas = static_cast<int>(finite.size());
  if (finite.empty()) {
    if (!values.empty()) e.mean = values.front();
    return e;
  }
  double s = 0;
  for (double v : finite) s += v;
  e.mean = s / finite.size();
  if (finite.size() == 1) {
    e.error = own_error;
    return e;
  }
  double q = 0;
  for (double v : finite) q += (v - e.mean) * (v - e.mean);
  e.error = std::sqrt(q / (finite.size() - 1));
  return e;
}

Estimate over_replicas(const std::vector<double>& values, double single_error) {
  return over_replicas(values, std::vector<double>(values.size(), single_error));
}

}  // namespace memtube
