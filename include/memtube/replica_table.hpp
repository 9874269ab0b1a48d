#pragma once
// The replica table a config gives, without building a mesh: one row per sweep point x replica x
// staged-insertion window, in the order of the batch. A fresh run starts from it; a reader checks
// a stored table against the one its stored config gives. Pure C++.
#include <vector>

#include "memtube/run_config.hpp"
#include "memtube/run_record.hpp"

namespace memtube {

// Windows per ladder: insertion.windows with staged insertion, else 1.
int windows_per_ladder(const RunConfig& config);

// Row r: its point, replica and window, the id that keys its random numbers (r), the point's
// parameters and the box of its starting lattice.
std::vector<ReplicaInfo> replica_table(const RunConfig& config, const std::vector<SweepPoint>& points);

}  // namespace memtube
