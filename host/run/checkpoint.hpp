#pragma once
// The run's record on disk: the chain state into the record, the energy check, and the atomic
// rewrite of the results file by rank 0 with every rank's rows.
#include <cstdint>
#include <string>

#include "host/run/run_state.hpp"

namespace memtube {

// The chain as it is now (configurations, steps, counters, ladders) into record.chain.
void capture_chain(RunState& run, StepContext& context);
// Checks the energy (a drift beyond the tolerance fails the run), records the chain with
// `status` and `message` and rewrites the results file; collective.
void checkpoint(RunState& run, StepContext& context, const std::string& status,
                const std::string& message = "");
// The rows of all ranks as one record on rank 0 (`storage` holds it; null on other ranks);
// collective.
RunRecord* gathered(RunState& run, RunRecord& storage);
// write_checkpoint of the whole run by rank 0; every rank then drops the rows that went out;
// collective.
void write_rows(RunState& run, bool keep_staged_samples);
// The window ladders into the record's staged section.
void store_ladders(const std::vector<WindowLadder>& ladders, StagedRecord& staged);

}  // namespace memtube
