#pragma once
// Runs a whole config: every sweep point times its replicas in one batch on the default Kokkos
// backend, equilibration (with delta tuning), production with Widom insertions, time series,
// P(H) and the undulation spectrum, snapshots and checkpoints, into one results file.
// Pure C++ interface (the implementation is a Kokkos translation unit).
#include <cstdint>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "memtube/run_config.hpp"

namespace memtube {

class RunCommunicator;

struct RunOptions {
  std::string output_file;  // empty: the config's output.file
  bool resume = false;      // continue from the checkpoint in output_file
  // With resume: run this many steps beyond the stored total (a completed run continues too).
  // A changed run.steps in the config does the same; other config changes are refused.
  std::int64_t extend_steps = 0;
  bool progress = false;  // rewrite a progress line on `log` (for terminals)
  std::ostream* log = nullptr;
  // Tests: return right after this step as if the process had been killed there (no final write).
  std::int64_t abort_after_step = -1;
  // Tests: a RunFailure of this process's first replica at this step, if the run stops there anyway
  // (a sample or checkpoint step), before the step's measurements (MPI tests fail one rank while
  // the others go on measuring). It never changes where the run stops, so ranks stay in step.
  std::int64_t fail_at_step = -1;
  // The ranks of an MPI run (run_communicator.hpp): each runs its share of the replicas and rank 0
  // writes the one results file. Null: this process runs everything.
  RunCommunicator* communicator = nullptr;
  // Ranks sharing this node's memory (the host-memory check of a resumed or extended run).
  int ranks_on_node = 1;
};

struct RunSummary {
  std::string output_file;
  std::int64_t first_step = 0, last_step = 0;
  bool completed = false, interrupted = false;
  int replicas = 0, vertices = 0;
  // Wall time and its parts (seconds): MC steps, and each operation of the run (host/run/
  // operations.hpp: "series", "widom", "checkpointer", ...; "final_write" for the last checkpoint
  // and the consolidation), in the order they apply.
  double wall_seconds = 0, sampling_seconds = 0;
  std::vector<std::pair<std::string, double>> operation_seconds;
};

// A run that stopped on a physical or numerical failure (NaN energy, broken mesh, drift); its
// results file was written with status "failed" and the message.
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

RunSummary run_simulation(const RunConfig& config, const RunOptions& options);

// Async-signal-safe: the running simulation writes a checkpoint at the next step boundary and
// returns with interrupted = true. The CLI calls it from its SIGINT/SIGTERM handler.
void request_stop() noexcept;

// Where the snapshots of a results file go: <stem>.snapshots/ and the sidecar <stem>.xdmf.
std::string snapshot_folder(const std::string& results_file);
// step_<12 digits>.h5 (or its .tmp): the name of a snapshot file in that folder.
bool is_snapshot_file_name(const std::string& name);
// Removes the snapshot files of the run that wrote `results_file` (names as above, regular files
// only), and the folder when that leaves it empty; never any other file.
void remove_own_snapshots(const std::string& results_file);
std::string xdmf_file(const std::string& results_file);
// The plain-text log next to the results: <stem>.log, one line per sample.
std::string text_log_file(const std::string& results_file);

}  // namespace memtube
