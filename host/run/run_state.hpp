#pragma once
// What the operations of a run share: the config, this rank's record and sampler, the window
// ladders, the rank group and the log. Run (run_driver.cpp) owns it and the loop; the operations
// (operations.cpp) and the checkpoint (checkpoint.hpp) read and change it.
#include <Kokkos_Core.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "host/run/rank_group.hpp"
#include "host/run/run_log.hpp"
#include "memtube/record_partition.hpp"
#include "memtube/run_config.hpp"
#include "memtube/run_driver.hpp"
#include "memtube/run_record.hpp"
#include "memtube/sampler.hpp"
#include "memtube/window_exchange.hpp"

namespace memtube {

using RunExec = Kokkos::DefaultExecutionSpace;

struct RunState {
  RunState(const RunConfig& run_config, const RunOptions& run_options, std::string results_path,
           RankGroup& rank_group, RunLog& run_log)
      : config(run_config),
        options(run_options),
        path(std::move(results_path)),
        ranks(rank_group),
        log(run_log) {}

  const RunConfig& config;
  const RunOptions& options;
  const std::string path;  // the results file
  RankGroup& ranks;
  RunLog& log;
  RunExec exec;
  RunRecord record;  // this rank's rows
  std::unique_ptr<Sampler<RunExec>> sampler;
  std::vector<WindowLadder> ladders;    // this rank's ladders (staged insertion)
  RowRange rows;                        // this rank's rows of the replica table
  int total_rows = 0;                   // rows of the whole run
  std::vector<HistorySegment> history;  // rank 0 of several: the results file's segments
  RunRecord last_written;               // ranks: this rank's record as the last checkpoint wrote it
  std::vector<double> log_sums;         // this rank's sums for the text log line of a sample
  std::int64_t tune_end = 0;            // the tuner's last step

  // The batch replica holding the window of results row `row` (the row itself without staged
  // insertion).
  int holder(int row) const {
    if (ladders.empty()) return row;
    const int K = record.staged.windows;
    return ladders[row / K].replica_of_window[row % K];
  }
  bool staged() const { return !ladders.empty(); }
  bool production(std::int64_t step) const { return step > record.equilibration_steps; }
  // The pilot's samples stay in the record until the pilot has used them.
  bool pilot_running(std::int64_t step) const { return staged() && step < record.staged.pilot_steps; }
  std::vector<std::int64_t> counts() const { return sampler->statistics().counts; }
};

// One step boundary as the operations see it: the step, and host copies of the batch's geometry
// and configurations downloaded once for every operation that asks (not once per operation).
class StepContext {
 public:
  StepContext(RunState& run_state, std::int64_t at_step) : run(run_state), step(at_step) {}
  RunState& run;
  const std::int64_t step;

  const HostGeometry& geometry();
  const HostConfigurations& configurations();
  // Refreshes the replicas' total energies from their vertex energies (the geometry's copy then
  // holds them).
  void sum_energies();
  // An energy check recomputed the geometry (the configurations stay): it is downloaded again.
  void geometry_recomputed();
  // A controller changed the batch (couplings, fields): both are downloaded again.
  void batch_changed();

 private:
  std::unique_ptr<HostGeometry> geometry_;
  std::unique_ptr<HostConfigurations> configurations_;
};

}  // namespace memtube
