#pragma once
// Widom insertion of protein fields (docs/method.md section 5): accumulation of the weights
// w = exp(-dH) in log-sum-exp form, overall and split by the mean curvature at the insertion site
// (planar H < cut, tubular H >= cut), with effective sample sizes. Pure C++.
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "memtube/types.hpp"

namespace memtube {

// Sum of weights exp(log_w) kept as (max, sum exp(log_w - max)): no overflow or underflow for
// weights from e^-40 to e^-130 (and beyond).
class LogSumExp {
 public:
  void add(double log_weight);
  void merge(const LogSumExp& other);
  double log_sum() const;  // -inf when empty
  bool empty() const { return max_ == -std::numeric_limits<double>::infinity(); }
  double max() const { return max_; }
  double scaled_sum() const { return scaled_sum_; }
  static LogSumExp from_parts(double max, double scaled_sum);

 private:
  double max_ = -std::numeric_limits<double>::infinity();
  double scaled_sum_ = 0;
};

// One estimate: weights of K insertions (occupied sites count in K with weight 0).
struct WidomEstimate {
  LogSumExp weights, squared_weights;
  std::int64_t insertions = 0;

  void add(double insertion_energy, bool occupied);
  void merge(const WidomEstimate& other);
  // mu = -ln <exp(-dH)>; +inf when no weight was collected.
  double excess_chemical_potential() const;
  // (sum w)^2 / sum w^2: ~K for uniform weights, ~1 when one insertion dominates.
  double effective_sample_size() const;
};

struct WidomSettings {
  int interval = 100;         // steps between samples (production only)
  int insertions = 20;        // distinct random sites per sample and replica
  Real curvature_cut = 0.5;   // H at the site: planar below, tubular at or above (1/a0)
  int histogram_bins = 40;    // fine histogram of H at the insertion site ...
  Real histogram_min = -1.0;  // ... over [min, max)
  Real histogram_max = 1.5;
  int block_samples = 100;  // samples per block of the within-run error (block averages)
};

// Per-replica accumulators of a run.
struct WidomAccumulator {
  WidomEstimate overall, planar, tubular;
  std::vector<WidomEstimate> by_curvature;  // histogram_bins bins over [histogram_min, histogram_max)

  explicit WidomAccumulator(const WidomSettings& settings = {});
  // Adds one insertion with its energy, site curvature (H before insertion) and occupancy.
  void add(const WidomSettings& settings, double insertion_energy, double site_curvature, bool occupied);
};

// In a staged run the lambda = 0 window's test field takes one of the N - n_P free sites from the
// Widom insertions there, which puts plain Widom's estimate ln((N - n_P) / (N - n_P - 1)) above
// the n_P-field value: the shift that corrects it (docs/analysis.md).
inline double staged_test_site_shift(int vertices, int n_p) {
  const double free_sites = vertices - n_p;
  return std::log((free_sites - 1) / free_sites);
}

}  // namespace memtube
