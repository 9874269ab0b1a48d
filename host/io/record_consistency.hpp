#pragma once
// Rules between the parts of a results file that no single dataset's layout can state: the stored
// config is the source of truth for the replica table and every setting recorded beside it, and
// every count agrees with the samples it counts. Internal to host/io.
#include "memtube/run_record.hpp"

namespace memtube {

// Throws std::runtime_error "damaged results file: <dataset>: <what>" on the first disagreement.
// For a whole record (every row) of the current results format.
// The row order of the replica table (point, replica, window; id = row), which needs no config.
void check_replica_order(const RunRecord& record);
void check_record_against_config(const RunRecord& record);
void check_record_counts(const RunRecord& record);
// The checkpoint is a state the sampler can start from: every replica's mesh a valid periodic
// triangulation with its tethers within bounds, its fields on distinct vertices, as many as its
// row holds (plus the test field with staged insertion).
void check_checkpoint_state(const RunRecord& record);

}  // namespace memtube
