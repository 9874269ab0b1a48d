#pragma once
// Continuing a run from its results file (--resume, --extend): what may change, and each rank's
// rows of the stored record.
#include <string>

#include "host/run/run_log.hpp"
#include "host/run/run_state.hpp"

namespace memtube {

// The results file `path` as the continuation of the run `config` describes: refuses (ConfigError)
// a config that differs in more than run.steps, a failed run, another results format, a length
// out of range, more ranks than units; sets the new length and widens old move counters. True
// when the file holds a completed run that is not extended (nothing to do).
bool prepare_continuation(RunRecord& stored, const RunConfig& config, const RunOptions& options,
                          const std::string& path, int ranks, const RunLog& log);

// Rank 0 reads the results file and checks it (prepare_continuation); every rank gets its rows
// into run.record, and run.rows and run.total_rows are set. False when the file holds a completed
// run (nothing to do); collective.
bool read_continuation(RunState& run);

}  // namespace memtube
