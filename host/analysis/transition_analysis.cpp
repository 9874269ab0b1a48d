#include "memtube/transition_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "memtube/replica_estimate.hpp"

namespace memtube {

Transition find_transition(std::vector<ChemicalPotentialPoint> points) {
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.n_p < b.n_p; });
  Transition t;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const double split = p.mu_p - p.mu_t;
    if (std::isfinite(split) && std::isfinite(p.mu_ex) && split > p.mu_ex) {
      t.n_p_crit = p.n_p;
      t.dmu_pt_at_crit = split;
      t.dmu_pt_at_crit_err = std::hypot(p.mu_p_err, p.mu_t_err);
      if (i > 0) {
        t.mu_max = points[i - 1].mu_ex;
        t.mu_max_err = points[i - 1].mu_ex_err;
        t.n_p_crit_resolution = p.n_p - points[i - 1].n_p;
      } else {
        t.mu_max = std::nan("");
        t.mu_max_err = std::nan("");
      }
      std::vector<double> after;
      for (std::size_t j = i + 1; j < points.size(); ++j) {
        const double d = points[j].mu_p - points[j].mu_t;
        if (points[j].n_p > p.n_p && std::isfinite(d)) after.push_back(d);
      }
      // Mean and standard deviation over those points (one point: no deviation).
      const Estimate spread = over_replicas(after, kNaN);
      t.dmu_pt_after_points = spread.replicas;
      t.dmu_pt_after = spread.mean;
      t.dmu_pt_after_sd = spread.error;
      break;
    }
  }
  std::size_t peak = 0;
  for (std::size_t i = 1; i < points.size(); ++i)
    if (std::isfinite(points[i].mu_ex) && points[i].mu_ex > points[peak].mu_ex) peak = i;
  for (std::size_t i = peak + 1; i < points.size(); ++i) {
    const double margin = 2 * std::hypot(points[peak].mu_ex_err, points[i].mu_ex_err);
    if (points[i].mu_ex < points[peak].mu_ex - margin) {
      t.n_p_drop = points[i].n_p;
      break;
    }
  }
  return t;
}

}  // namespace memtube
