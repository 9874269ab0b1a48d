#pragma once
// P(H), the density of the vertices' mean curvature, from the binned counts: one definition for
// the results file's /curvature_histogram/density and analyze's curvature_hist.csv. Pure C++.
#include <cstdint>
#include <vector>

namespace memtube {

// counts / (all counts, including those below and above the edges, x bin width); 0 where
// nothing was counted.
inline std::vector<double> curvature_density(const std::vector<double>& counts, double outside,
                                             double width) {
  double total = outside;
  for (double c : counts) total += c;
  std::vector<double> density;
  for (double c : counts) density.push_back(total > 0 ? c / (total * width) : 0.0);
  return density;
}

}  // namespace memtube
