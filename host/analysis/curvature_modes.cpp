#include "memtube/curvature_modes.hpp"

#include <algorithm>

namespace memtube {

CurvatureModes find_curvature_modes(const std::vector<double>& edges, const std::vector<double>& density) {
  CurvatureModes modes;
  const int bins = static_cast<int>(density.size());
  if (bins < 3 || edges.size() != density.size() + 1) return modes;
  std::vector<double> smooth(bins, 0.0);
  for (int b = 0; b < bins; ++b) {
    int n = 0;
    for (int k = std::max(0, b - 2); k <= std::min(bins - 1, b + 2); ++k, ++n) smooth[b] += density[k];
    smooth[b] /= n;
  }
  auto centre = [&](int b) { return 0.5 * (edges[b] + edges[b + 1]); };
  const int top = static_cast<int>(std::max_element(smooth.begin(), smooth.end()) - smooth.begin());
  modes.main_mode = centre(top);
  // Second peak: the highest local maximum whose valley towards the main peak is deeper than half
  // its height (a shallow shoulder is not a mode).
  double best_height = 0;
  for (int b = 1; b + 1 < bins; ++b) {
    if (b == top || smooth[b] < smooth[b - 1] || smooth[b] < smooth[b + 1]) continue;
    if (smooth[b] < 0.002 * smooth[top]) continue;
    const int lo = std::min(b, top), hi = std::max(b, top);
    const int valley =
        static_cast<int>(std::min_element(smooth.begin() + lo, smooth.begin() + hi + 1) - smooth.begin());
    const double depth = 1.0 - smooth[valley] / smooth[b];
    if (depth > 0.5 && smooth[b] > best_height) {
      best_height = smooth[b];
      modes.bimodal = true;
      modes.second_mode = centre(b);
      modes.cut = centre(valley);
    }
  }
  return modes;
}

}  // namespace memtube
