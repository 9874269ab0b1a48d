#pragma once
// Replica flow through a window ladder (Katzgraber, Trebst, Huse and Troyer, J. Stat. Mech.
// P03018 (2006)): each replica is labelled by the end of the ladder it visited last (window 0:
// moving up, window K - 1: moving down), and f(k) = up / (up + down) over the labelled visits
// of window k. In a ladder that mixes, f falls steadily from 1 to 0; populations of replicas that
// stay on either side of some window (each holding a state the other does not reach) show as a
// step of f there, even where every neighbour pair exchanges often and the window index alone
// looks well mixed. Windows that only never-labelled replicas visit have no f; the step is then
// measured across them. Labels and round trips come from the given samples only (an end visited
// between two samples is missed). Pure C++.
#include <cstdint>
#include <limits>
#include <vector>

namespace memtube {

struct ReplicaFlow {
  std::vector<double> up_fraction;        // (K) f(k); NaN where no visit is labelled
  std::vector<std::int64_t> labelled;     // (K) visits of window k after the replica's first end
  std::vector<std::int64_t> round_trips;  // per series: arrivals at window 0 after window K - 1
  // The largest fall of f, from window step_from to step_to: consecutive labelled windows (none
  // labelled between). -1 and NaN when fewer than two windows are labelled.
  int step_from = -1, step_to = -1;
  double largest_fall = std::numeric_limits<double>::quiet_NaN();
};

// window_series: per replica its window at each sample, in time order (0 ... windows - 1);
// labels start unknown at the first sample.
ReplicaFlow replica_flow(const std::vector<std::vector<int>>& window_series, int windows);

}  // namespace memtube
