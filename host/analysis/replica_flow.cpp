#include "memtube/replica_flow.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace memtube {

ReplicaFlow replica_flow(const std::vector<std::vector<int>>& window_series, int windows) {
  if (windows < 2) throw std::invalid_argument("replica_flow: a ladder needs at least two windows");
  ReplicaFlow flow;
  std::vector<std::int64_t> up(windows, 0), down(windows, 0);
  for (const std::vector<int>& series : window_series) {
    int last_end = -1;  // 0: came from the bottom, windows - 1: from the top
    std::int64_t trips = 0;
    for (const int k : series) {
      if (k < 0 || k >= windows)
        throw std::invalid_argument("replica_flow: window " + std::to_string(k) + " outside the ladder");
      if (k == 0 && last_end == windows - 1) ++trips;
      if (k == 0 || k == windows - 1) last_end = k;
      if (last_end == 0) ++up[k];
      if (last_end == windows - 1) ++down[k];
    }
    flow.round_trips.push_back(trips);
  }
  flow.up_fraction.assign(windows, std::nan(""));
  flow.labelled.assign(windows, 0);
  for (int k = 0; k < windows; ++k) {
    flow.labelled[k] = up[k] + down[k];
    if (flow.labelled[k] > 0) flow.up_fraction[k] = double(up[k]) / flow.labelled[k];
  }
  int previous = -1;
  for (int k = 0; k < windows; ++k) {
    if (flow.labelled[k] == 0) continue;
    if (previous >= 0) {
      const double fall = flow.up_fraction[previous] - flow.up_fraction[k];
      if (flow.step_from < 0 || fall > flow.largest_fall) {
        flow.step_from = previous;
        flow.step_to = k;
        flow.largest_fall = fall;
      }
    }
    previous = k;
  }
  return flow;
}

}  // namespace memtube
