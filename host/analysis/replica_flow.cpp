#include "memtube/replica_flow.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace memtube {

ReplicaFlow replica_flow(const std::vector<std::vector<int>>& window_series, int windows) {
  if (windows < 2) throw std::invalid_argument("replica_flow: a ladder needs at least two windows");
  std::vector<std::int64_t> up(windows, 0), down(windows, 0);
  for (const std::vector<int>& series : window_series) {
    int last_end = -1;  // 0: came from the bottom, windows - 1: from the top
    for (const int k : series) {
      if (k < 0 || k >= windows)
        throw std::invalid_argument("replica_flow: window " + std::to_string(k) + " outside the ladder");
      if (k == 0 || k == windows - 1) last_end = k;
      if (last_end == 0) ++up[k];
      if (last_end == windows - 1) ++down[k];
    }
  }
  ReplicaFlow flow;
  flow.up_fraction.assign(windows, std::nan(""));
  flow.labelled.assign(windows, 0);
  for (int k = 0; k < windows; ++k) {
    flow.labelled[k] = up[k] + down[k];
    if (flow.labelled[k] > 0) flow.up_fraction[k] = double(up[k]) / flow.labelled[k];
  }
  for (int k = 0; k + 1 < windows; ++k) {
    const double fall = flow.up_fraction[k] - flow.up_fraction[k + 1];
    if (std::isfinite(fall) && (flow.bottleneck < 0 || fall > flow.largest_fall)) {
      flow.bottleneck = k;
      flow.largest_fall = fall;
    }
  }
  return flow;
}

}  // namespace memtube
