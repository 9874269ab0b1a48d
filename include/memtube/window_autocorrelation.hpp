#pragma once
// How long a window of a replica-exchange ladder remembers: the statistical inefficiency g of the
// window-labelled series of a quantity (at each sample time the value of whichever replica holds
// the window), the series MBAR sees for that state (as alchemlyb subsamples per state). A
// replica's own series is the wrong one here: as it walks the ladder it mixes the windows' means
// into a telegraph signal, and a replica that keeps a slow shape while windows swap around it
// shows up only in the window's series. Pure C++.
#include <functional>
#include <vector>

#include "memtube/staged_estimate.hpp"

namespace memtube {

// series: the analysed samples of every replica, ladder by ladder (K replicas each, equal
// lengths, window labels a permutation of 0 ... K - 1 at each sample time, as staged_series
// builds them). value(sample, lambda of its window). Returns per window the mean over the
// ladders of g (samples per independent sample; 1 for a series under 2 samples).
std::vector<double> window_inefficiencies(const std::vector<std::vector<StagedSample>>& series,
                                          const std::vector<double>& lambdas,
                                          const std::function<double(const StagedSample&, double)>& value);

}  // namespace memtube
