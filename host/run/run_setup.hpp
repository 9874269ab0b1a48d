#pragma once
// How a run starts: the replica table and starting configurations of a fresh run, the chain a
// checkpoint left, the record of a fresh run, and the checks a continued run must pass.
#include <string>
#include <vector>

#include "memtube/record_partition.hpp"
#include "memtube/replica_table.hpp"
#include "memtube/run_config.hpp"
#include "memtube/run_driver.hpp"
#include "memtube/run_record.hpp"
#include "memtube/sampler_settings.hpp"
#include "memtube/window_exchange.hpp"

namespace memtube {

SamplerSettings sampler_settings(const RunConfig& config);

// kMoveCounterNames as the strings a results file lists (/checkpoint/move_counter_names).
const std::vector<std::string>& move_counter_names();

// The replica table (`infos`, every row) and the starting configurations of the rows in `rows`.
std::vector<ReplicaSetup> fresh_replicas(const RunConfig& config, const std::vector<SweepPoint>& points,
                                         std::vector<ReplicaInfo>& infos, RowRange rows);
// Replicas as the checkpoint left them.
std::vector<ReplicaSetup> checkpointed_replicas(const RunRecord& record);
// The record of every row of a fresh run.
RunRecord fresh_record(const RunConfig& config, const std::vector<ReplicaInfo>& infos);
// The record's window ladders. A ladder's random numbers are keyed by its number in the whole
// run, so a rank holding some ladders draws what one process holding all would.
std::vector<WindowLadder> ladders_of(const RunRecord& record);

// Refuses (ConfigError) an output file whose folder is missing or not writable, or whose history
// folder is not the file's own.
void check_destination_folder(const std::string& path);

// "4 ranks for 2 replicas: ..."
std::string too_many_ranks(const RunConfig& config, int ranks, int units);

}  // namespace memtube
