#include "memtube/window_autocorrelation.hpp"

#include <stdexcept>

#include "memtube/autocorrelation.hpp"

namespace memtube {

std::vector<double> window_inefficiencies(const std::vector<std::vector<StagedSample>>& series,
                                          const std::vector<double>& lambdas,
                                          const std::function<double(const StagedSample&, double)>& value) {
  const std::size_t K = lambdas.size();
  std::vector<double> mean(K, 1);
  if (K == 0 || series.empty()) return mean;
  if (series.size() % K != 0)
    throw std::invalid_argument("window_inefficiencies: series not ladder by ladder");
  const std::size_t ladders = series.size() / K, length = series.front().size();
  std::vector<double> sum(K, 0);
  for (std::size_t l = 0; l < ladders; ++l) {
    // held[k][i]: the value at sample time i of the replica in window k (in time order).
    std::vector<std::vector<double>> held(K, std::vector<double>(length, 0.0));
    std::vector<std::vector<char>> filled(K, std::vector<char>(length, 0));
    for (std::size_t j = 0; j < K; ++j) {
      const std::vector<StagedSample>& one = series[l * K + j];
      if (one.size() != length)
        throw std::invalid_argument("window_inefficiencies: series of unequal length");
      for (std::size_t i = 0; i < length; ++i) {
        const std::size_t k = static_cast<std::size_t>(one[i].window);
        if (k >= K || filled[k][i])
          throw std::invalid_argument("window_inefficiencies: labels not a permutation");
        held[k][i] = value(one[i], lambdas[k]);
        filled[k][i] = 1;
      }
    }
    // K labels at each time, none twice: a permutation, so every window's series is full.
    for (std::size_t k = 0; k < K; ++k) sum[k] += length >= 2 ? statistical_inefficiency(held[k]) : 1.0;
  }
  for (std::size_t k = 0; k < K; ++k) mean[k] = sum[k] / static_cast<double>(ladders);
  return mean;
}

}  // namespace memtube
