#include "memtube/ladder_spacing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "memtube/mbar.hpp"
#include "memtube/window_energy.hpp"

namespace memtube {

LadderSpacing space_by_thermodynamic_length(const std::vector<StagedSample>& samples,
                                            const std::vector<double>& pilot_lambdas, int windows) {
  if (windows < 2) throw std::invalid_argument("a ladder needs at least two windows");
  const int K = static_cast<int>(pilot_lambdas.size());
  const Eigen::Index N = static_cast<Eigen::Index>(samples.size());
  LadderSpacing out;
  std::vector<int> per_state(K, 0);
  for (const StagedSample& s : samples) {
    if (s.window < 0 || s.window >= K) throw std::invalid_argument("pilot sample window out of range");
    ++per_state[s.window];
  }
  // A grid fine enough that the spacing error is far below the window spacing.
  constexpr int grid = 401;
  std::vector<double> length(grid, 0.0);
  if (N > 0) {
    Eigen::MatrixXd u(K, N);
    for (int k = 0; k < K; ++k)
      for (Eigen::Index n = 0; n < N; ++n)
        u(k, n) = window_energy(samples[n].a, samples[n].b, pilot_lambdas[k]);
    const MbarResult mbar = solve_mbar(u, per_state, 1e-10);
    std::vector<double> sd(grid, 0.0);
    Eigen::VectorXd state(N);
    for (int j = 0; j < grid; ++j) {
      const double lambda = static_cast<double>(j) / (grid - 1);
      for (Eigen::Index n = 0; n < N; ++n) state(n) = window_energy(samples[n].a, samples[n].b, lambda);
      const Eigen::VectorXd w = mbar_weights(mbar, state);
      double mean = 0, square = 0;
      for (Eigen::Index n = 0; n < N; ++n) {
        const double slope = window_energy_slope(samples[n].a, samples[n].b, lambda);
        mean += w(n) * slope;
        square += w(n) * slope * slope;
      }
      sd[j] = std::sqrt(std::max(0.0, square - mean * mean));
    }
    for (int j = 1; j < grid; ++j) length[j] = length[j - 1] + 0.5 * (sd[j] + sd[j - 1]) / (grid - 1);
  }
  out.thermodynamic_length = length.back();
  out.length_per_gap = out.thermodynamic_length / (windows - 1);
  out.lambdas.assign(windows, 0.0);
  out.lambdas.back() = 1.0;
  for (int k = 1; k + 1 < windows; ++k) {
    if (!(out.thermodynamic_length > 0)) {
      out.lambdas[k] = static_cast<double>(k) / (windows - 1);
      continue;
    }
    // Invert L piecewise linearly.
    const double target = out.thermodynamic_length * k / (windows - 1);
    const auto it = std::lower_bound(length.begin(), length.end(), target);
    const int j = std::max<int>(1, static_cast<int>(it - length.begin()));
    const double span = length[j] - length[j - 1];
    const double t = span > 0 ? (target - length[j - 1]) / span : 0.0;
    out.lambdas[k] = (j - 1 + t) / (grid - 1);
  }
  // Strictly increasing even where L is flat (a degenerate pilot).
  for (int k = 1; k < windows; ++k) out.lambdas[k] = std::max(out.lambdas[k], out.lambdas[k - 1] + 1e-6);
  out.lambdas.back() = 1.0;
  return out;
}

}  // namespace memtube
