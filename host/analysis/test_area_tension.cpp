#include "memtube/test_area_tension.hpp"

#include <cmath>
#include <vector>

#include "memtube/replica_estimate.hpp"
#include "memtube/widom.hpp"

namespace memtube {

namespace {

// -ln <exp(-dE)> over samples [begin, end) of every replica; +inf when no sample has weight.
double free_energy_change(const std::vector<std::vector<double>>& changes, double begin, double end) {
  LogSumExp sum;
  long count = 0;
  for (const auto& replica : changes) {
    const auto first = static_cast<std::size_t>(begin * replica.size());
    const auto last = static_cast<std::size_t>(end * replica.size());
    for (std::size_t s = first; s < last; ++s) {
      sum.add(-replica[s]);  // +inf energy adds weight 0
      ++count;
    }
  }
  if (count == 0) return std::numeric_limits<double>::quiet_NaN();
  return -(sum.log_sum() - std::log(static_cast<double>(count)));
}

}  // namespace

TestAreaTension test_area_tension(const std::vector<std::vector<double>>& plus,
                                  const std::vector<std::vector<double>>& minus, int vertices,
                                  double projected_area, double epsilon) {
  TestAreaTension t;
  long zero_plus = 0, zero_minus = 0;
  for (const auto& r : plus)
    for (double e : r) zero_plus += std::isinf(e) && e > 0;
  for (const auto& r : minus) {
    for (double e : r) zero_minus += std::isinf(e) && e > 0;
    t.samples += static_cast<long>(r.size());
  }
  if (t.samples == 0 || !(epsilon > 0)) return t;
  t.zero_weight_plus = static_cast<double>(zero_plus) / t.samples;
  t.zero_weight_minus = static_cast<double>(zero_minus) / t.samples;
  const double area_change = 2 * epsilon * projected_area;
  const double jacobian = -2.0 * vertices * (std::log1p(epsilon) - std::log1p(-epsilon));
  auto estimate = [&](double begin, double end, double& energy, double& gamma) {
    const double difference = free_energy_change(plus, begin, end) - free_energy_change(minus, begin, end);
    energy = difference / (2 * area_change);
    gamma = (jacobian + difference) / (2 * area_change);
  };
  estimate(0, 1, t.energy, t.gamma);
  if (!std::isfinite(t.gamma)) {
    t.gamma = t.energy = TestAreaTension::nan;
    return t;
  }
  // Standard error over 5 blocks in time; a block without weight leaves the error undefined.
  constexpr int blocks = 5;
  std::vector<double> energies(blocks), gammas(blocks);
  for (int b = 0; b < blocks; ++b)
    estimate(static_cast<double>(b) / blocks, static_cast<double>(b + 1) / blocks, energies[b], gammas[b]);
  const Estimate energy_blocks = over_replicas(energies, TestAreaTension::nan),
                 gamma_blocks = over_replicas(gammas, TestAreaTension::nan);
  if (gamma_blocks.replicas == blocks) {
    t.energy_err = energy_blocks.error / std::sqrt(double(blocks));
    t.gamma_err = gamma_blocks.error / std::sqrt(double(blocks));
  }
  return t;
}

}  // namespace memtube
