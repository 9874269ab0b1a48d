#include "memtube/test_area_tension.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "memtube/replica_estimate.hpp"
#include "memtube/widom.hpp"

namespace memtube {

namespace {

// Over samples [begin, end) of every replica: -ln <exp(-dE)> of the samples with weight (+inf
// when none has) and the fraction without (dE = +inf: the scaled state breaks a constraint).
struct SignSummary {
  double free_energy = std::numeric_limits<double>::quiet_NaN(), zero_weight = 0;
};
SignSummary summarize(const std::vector<std::vector<double>>& changes, double begin, double end) {
  LogSumExp sum;
  long count = 0, zero = 0;
  for (const auto& replica : changes) {
    const auto first = static_cast<std::size_t>(begin * replica.size());
    const auto last = static_cast<std::size_t>(end * replica.size());
    for (std::size_t s = first; s < last; ++s, ++count) {
      if (std::isinf(replica[s]) && replica[s] > 0)
        ++zero;
      else
        sum.add(-replica[s]);
    }
  }
  SignSummary out;
  if (count == 0) return out;
  out.zero_weight = static_cast<double>(zero) / count;
  out.free_energy = zero < count ? -(sum.log_sum() - std::log(static_cast<double>(count - zero)))
                                 : std::numeric_limits<double>::infinity();
  return out;
}

}  // namespace

TestAreaTension test_area_tension(const std::vector<std::vector<double>>& plus,
                                  const std::vector<std::vector<double>>& minus, int vertices,
                                  double projected_area, double epsilon) {
  TestAreaTension t;
  for (const auto& r : minus) t.samples += static_cast<long>(r.size());
  if (t.samples == 0 || !(epsilon > 0)) return t;
  const SignSummary all_plus = summarize(plus, 0, 1), all_minus = summarize(minus, 0, 1);
  t.zero_weight_plus = all_plus.zero_weight;
  t.zero_weight_minus = all_minus.zero_weight;
  const double area_change = 2 * epsilon * projected_area;
  const double jacobian = -2.0 * vertices * (std::log1p(epsilon) - std::log1p(-epsilon));
  // F(A+-) - F(A) = -2N ln(1 +- eps) - ln <exp(-dE) valid(+-)>_A + ln P_{A+-}(valid back at A):
  // the last term counts the states of the scaled frame that are invalid at A (bonds that the
  // scaling brought inside their bounds), which the samples at A cannot see directly. To O(eps^2)
  // it is the fraction of A's states that break when scaled the other way, 1 - f(-+). So the
  // hard-constraint (contact) term enters twice: 2 [ln(1 - f-) - ln(1 - f+)] / (2 dA).
  auto estimate = [&](const SignSummary& p, const SignSummary& m, double& energy, double& contact,
                      double& gamma) {
    energy = (p.free_energy - m.free_energy) / (2 * area_change);
    contact = 2 * (std::log1p(-m.zero_weight) - std::log1p(-p.zero_weight)) / (2 * area_change);
    gamma = jacobian / (2 * area_change) + energy + contact;
  };
  estimate(all_plus, all_minus, t.energy, t.contact, t.gamma);
  if (!std::isfinite(t.gamma)) {
    t.gamma = t.energy = t.contact = TestAreaTension::nan;
    return t;
  }
  // Standard error over 5 blocks in time; a block without weight leaves the error undefined.
  constexpr int blocks = 5;
  std::vector<double> energies(blocks), contacts(blocks), gammas(blocks);
  for (int b = 0; b < blocks; ++b) {
    const double begin = static_cast<double>(b) / blocks, end = static_cast<double>(b + 1) / blocks;
    estimate(summarize(plus, begin, end), summarize(minus, begin, end), energies[b], contacts[b], gammas[b]);
  }
  const Estimate energy_blocks = over_replicas(energies, TestAreaTension::nan),
                 contact_blocks = over_replicas(contacts, TestAreaTension::nan),
                 gamma_blocks = over_replicas(gammas, TestAreaTension::nan);
  if (gamma_blocks.replicas == blocks) {
    t.energy_err = energy_blocks.error / std::sqrt(double(blocks));
    t.contact_err = contact_blocks.error / std::sqrt(double(blocks));
    t.gamma_err = gamma_blocks.error / std::sqrt(double(blocks));
  }
  return t;
}

}  // namespace memtube
