#include "memtube/run_driver.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <exception>
#include <memory>

#include "host/run/checkpoint.hpp"
#include "host/run/continuation.hpp"
#include "host/run/operations.hpp"
#include "host/run/rank_group.hpp"
#include "host/run/run_log.hpp"
#include "host/run/run_setup.hpp"
#include "host/run/run_state.hpp"
#include "memtube/record_partition.hpp"
#include "memtube/results_file.hpp"
#include "memtube/run_communicator.hpp"
#include "memtube/runtime.hpp"

namespace memtube {

namespace {

volatile std::sig_atomic_t stop_requested = 0;

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// One run: setup (fresh or from the checkpoint), the loop of MC steps and operations, and the
// record written on every way out. The operations live in host/run/operations/, what they
// share in RunState, the ranks' error protocol in RankGroup.
class Run {
 public:
  Run(const RunConfig& config, const RunOptions& options)
      : own_communicator_(options.communicator ? nullptr : single_process_communicator()),
        ranks_(options.communicator ? *options.communicator : *own_communicator_),
        log_(options.log, options.progress, ranks_.root()),
        run_(config, options, options.output_file.empty() ? config.output.file : options.output_file, ranks_,
             log_) {}

  RunSummary execute();

 private:
  // Refuses an unwritable destination before any work (rank 0 owns the files).
  void check_destination();
  // The record and replicas of a fresh run (this rank's rows); removes what a replaced run left.
  std::vector<ReplicaSetup> start_fresh();
  void announce(int vertices) const;
  // The sampler of this rank's replicas; the decomposition is part of the trajectory: recorded,
  // and a resume must find the same.
  void build_sampler(const std::vector<ReplicaSetup>& setups);
  // The sampler continues the checkpointed chain (step, steps, counters); later snapshots go.
  void restore_chain();
  // MC steps and operations up to the run's end, a stop request or options.abort_after_step;
  // returns the last step.
  std::int64_t loop(std::vector<Operation>& operations, std::int64_t step);
  // The failed run's record (the last good chain state and every measurement) to the file.
  [[noreturn]] void fail(const std::exception& error);
  void finish_summary(const std::vector<Operation>& operations, std::int64_t step);

  RunConfig const& config() const { return run_.config; }
  const RunOptions& options() const { return run_.options; }

  std::unique_ptr<RunCommunicator> own_communicator_;
  RankGroup ranks_;
  RunLog log_;
  RunState run_;
  RunSummary summary_;
  Clock::time_point started_ = Clock::now();
  bool aborted_ = false;
  double final_write_seconds_ = 0;
};

void Run::check_destination() {
  if (ranks_.root()) ranks_.attempt([&] { check_destination_folder(run_.path); });
  ranks_.agree();
}

std::vector<ReplicaSetup> Run::start_fresh() {
  const auto points = sweep_points(config());
  const int per_unit = windows_per_ladder(config());
  run_.total_rows = static_cast<int>(points.size()) * config().run.replicas * per_unit;
  if (run_.total_rows / per_unit < ranks_.size())
    throw ConfigError(too_many_ranks(config(), ranks_.size(), run_.total_rows / per_unit));
  run_.rows = rank_rows(run_.total_rows, per_unit, ranks_.rank(), ranks_.size());
  std::vector<ReplicaSetup> setups;
  ranks_.attempt([&] {
    std::vector<ReplicaInfo> infos;
    setups = fresh_replicas(config(), points, infos, run_.rows);
    RunRecord all = fresh_record(config(), infos);
    all.point_count = static_cast<int>(points.size());
    run_.record = ranks_.alone() ? std::move(all) : select_rows(all, run_.rows);
    if (config().insertion.staged()) run_.ladders = ladders_of(run_.record);
  });
  ranks_.agree();
  if (ranks_.root())
    ranks_.attempt([&] {
      remove_own_snapshots(run_.path);          // of the run this one replaces, never another file
      remove_unlisted_segments(run_.path, {});  // segments of a run this one replaces (--force)
    });
  ranks_.agree();
  return setups;
}

void Run::announce(int vertices) const {
  const RunRecord& record = run_.record;
  log_.line("memtube run: " + std::to_string(record.point_count) + " sweep points, " +
            std::to_string(run_.total_rows) + " replicas of " + std::to_string(vertices) + " vertices on " +
            default_backend_name() +
            (ranks_.size() > 1 ? " x " + std::to_string(ranks_.size()) + " MPI ranks" : std::string()) +
            ", " + std::to_string(record.total_steps) + " steps -> " + run_.path);
  if (run_.staged())
    log_.line("staged insertion: " + std::to_string(run_.total_rows / record.staged.windows) +
              " ladders of " + std::to_string(record.staged.windows) + " windows, exchange every " +
              std::to_string(record.staged.exchange_interval) + " steps" +
              (record.staged.pilot_steps > 0
                   ? ", pilot over the first " + std::to_string(record.staged.pilot_steps) + " steps"
                   : ""));
}

void Run::build_sampler(const std::vector<ReplicaSetup>& setups) {
  SamplerSettings settings = sampler_settings(config());
  settings.first_replica = run_.rows.first;
  // The per-field cache is decided by the whole run's largest field count (replica_batch.hpp).
  int run_fields = 0;
  for (const SweepPoint& point : sweep_points(config()))
    run_fields = std::max(run_fields, point.protein_count);
  if (config().insertion.staged()) ++run_fields;
  ranks_.attempt([&] {
    run_.sampler = std::make_unique<Sampler<RunExec>>(
        run_.exec, make_replica_batch(run_.exec, setups, run_fields), settings);
    const auto decomposition = run_.sampler->decomposition();
    for (std::size_t r = 0; r < decomposition.size(); ++r) {
      ReplicaInfo& info = run_.record.replicas[r];
      const auto& d = decomposition[r];
      if (options().resume && info.cells_x > 0 &&
          (info.cells_x != d.cells_x || info.cells_y != d.cells_y ||
           info.protein_checkerboard != d.protein_checkerboard))
        throw ConfigError("--resume: replica " + std::to_string(run_.rows.first + r) + " ran on a " +
                          std::to_string(info.cells_x) + " x " + std::to_string(info.cells_y) +
                          " checkerboard, this build would use " + std::to_string(d.cells_x) + " x " +
                          std::to_string(d.cells_y) + ", so it cannot continue the same chain");
      info.cells_x = d.cells_x;
      info.cells_y = d.cells_y;
      info.protein_checkerboard = d.protein_checkerboard;
    }
  });
  ranks_.agree();
}

void Run::restore_chain() {
  ranks_.attempt([&] {
    RunRecord& record = run_.record;
    Sampler<RunExec>& sampler = *run_.sampler;
    if (!options().resume) {
      StepContext start(run_, 0);
      capture_chain(run_, start);  // the starting state, so that even a failure at step 0 leaves a full file
      record.chain.window_counts = record.chain.sample_counts = run_.counts();
      return;
    }
    const std::int64_t step = record.chain.step;
    sampler.set_step(step);
    sampler.set_vertex_steps(record.chain.vertex_step);
    if (config().run.box_moves > 0) sampler.set_box_steps(record.chain.box_step);
    sampler.restore_statistics(MoveStatistics{record.chain.move_counts});
    // Snapshots after the checkpoint belong to the lost part of the run; they are written again.
    while (!record.snapshot_steps.empty() && record.snapshot_steps.back() > step) {
      record.snapshot_steps.pop_back();
      record.snapshot_files.pop_back();
      record.snapshot_hashes.pop_back();
    }
  });
  ranks_.agree();
  // Ranks: what a failure writes (every rank at the same state; see fail()).
  if (!ranks_.alone()) run_.last_written = run_.record;
}

std::int64_t Run::loop(std::vector<Operation>& operations, std::int64_t step) {
  const std::int64_t total = run_.record.total_steps;
  while (step < total) {
    // Every rank stops at the same step boundary, whichever got the signal.
    if (ranks_.agree(stop_requested != 0)) {
      StepContext context(run_, step);
      checkpoint(run_, context, "interrupted", "stopped by a signal at step " + std::to_string(step));
      summary_.interrupted = true;
      return step;
    }
    // Chunks of at most 100 steps keep signals answered quickly.
    std::int64_t next = std::min<std::int64_t>(total, step + 100);
    for (const Operation& op : operations) next = std::min(next, op.trigger.next_after(step));
    if (options().abort_after_step > step) next = std::min(next, options().abort_after_step);
    auto t = Clock::now();
    ranks_.attempt([&] { run_.sampler->run(next - step); });
    summary_.sampling_seconds += seconds_since(t);
    step = next;
    if (step == options().fail_at_step)
      ranks_.attempt([&] {
        throw RunFailure("replica " + std::to_string(run_.rows.first) + ": failure injected at step " +
                         std::to_string(step));
      });
    StepContext context(run_, step);
    for (Operation& op : operations) {
      if (!op.trigger.fires(step)) continue;
      t = Clock::now();
      if (op.collective)
        op.apply(context);
      else
        ranks_.attempt([&] { op.apply(context); });
      if (op.kind == OperationKind::controller) context.batch_changed();
      op.seconds += seconds_since(t);
    }
    log_.progress(step, false);
    if (step == options().abort_after_step) {
      aborted_ = true;
      return step;
    }
  }
  return step;
}

void Run::fail(const std::exception& error) {
  RunRecord& record = run_.record;
  // Ranks may have measured different steps when one failed: they go back to what the last
  // checkpoint wrote (the same state on every rank). The snapshot files written since stay
  // listed (rank 0 keeps the list).
  if (!ranks_.alone()) {
    std::vector<std::int64_t> snapshot_steps = std::move(record.snapshot_steps);
    std::vector<std::string> snapshot_files = std::move(record.snapshot_files);
    std::vector<std::uint64_t> snapshot_hashes = std::move(record.snapshot_hashes);
    record = run_.last_written;
    record.snapshot_steps = std::move(snapshot_steps);
    record.snapshot_files = std::move(snapshot_files);
    record.snapshot_hashes = std::move(snapshot_hashes);
  }
  record.status = "failed";
  record.message = error.what();
  try {
    write_rows(run_, run_.pilot_running(record.chain.step));
  } catch (const std::exception& write_error) {
    throw RunFailure(std::string(error.what()) +
                     "; the results file could not be written either: " + write_error.what());
  }
  throw RunFailure(std::string(error.what()) + " (results up to the last checkpoint are in " + run_.path +
                   ")");
}

void Run::finish_summary(const std::vector<Operation>& operations, std::int64_t step) {
  for (const Operation& op : operations)
    if (op.seconds > 0) summary_.operation_seconds.push_back({op.name, op.seconds});
  if (final_write_seconds_ > 0) summary_.operation_seconds.push_back({"final_write", final_write_seconds_});
  summary_.last_step = step;
  summary_.wall_seconds = seconds_since(started_);
}

RunSummary Run::execute() {
  summary_.output_file = run_.path;
  check_destination();
  std::vector<ReplicaSetup> setups;
  if (options().resume) {
    if (!read_continuation(run_)) {
      log_.end_startup();
      summary_.completed = true;
      summary_.first_step = summary_.last_step = run_.record.chain.step;
      return summary_;
    }
    ranks_.attempt([&] {
      setups = checkpointed_replicas(run_.record);
      if (run_.record.staged.windows > 0) run_.ladders = ladders_of(run_.record);
    });
    ranks_.agree();
    log_.line("resuming " + run_.path + " at step " + std::to_string(run_.record.chain.step));
  } else {
    setups = start_fresh();
  }
  run_.record.mpi_ranks = ranks_.size();
  summary_.replicas = run_.total_rows;
  summary_.vertices = setups.front().mesh.vertex_count();
  announce(summary_.vertices);
  build_sampler(setups);
  log_.end_startup();
  const std::int64_t first = options().resume ? run_.record.chain.step : 0;
  // The text log (rank 0), opened once the run has passed every check, so that a refused run
  // leaves it as it was.
  if (ranks_.root())
    log_.open_text_log(text_log_file(run_.path), options().resume, first, run_.record.total_steps,
                       "# memtube run " + config().source_name + " -> " + run_.path +
                           "; per sample: step, mean energy (kT), mean A/A_p, vertex and flip acceptance, "
                           "steps/s (means over the batch)");
  restore_chain();
  summary_.first_step = first;
  log_.start_progress(first, run_.record.total_steps,
                      static_cast<double>(summary_.replicas) * summary_.vertices);
  const bool tunes =
      config().run.tune_vertex_step || (config().run.box_moves > 0 && config().run.tune_box_step);
  run_.tune_end = tunes ? run_.record.equilibration_steps / 2 : 0;
  std::vector<Operation> operations = run_operations(run_);
  std::int64_t step = first;
  try {
    if (!options().resume) {
      StepContext start(run_, 0);
      checkpoint(run_, start, "running");
    }
    step = loop(operations, step);
    if (aborted_) {
      finish_summary(operations, step);
      return summary_;
    }
    if (!summary_.interrupted) {
      const auto t = Clock::now();
      // The file says completed only once it is one self-contained file (a kill before leaves a
      // running file at the last step, which a resume completes).
      StepContext last(run_, step);
      checkpoint(run_, last, "running");
      if (ranks_.root()) ranks_.attempt([&] { consolidate_results_file(run_.path, "completed"); });
      ranks_.agree();
      final_write_seconds_ = seconds_since(t);
      summary_.completed = true;
    }
  } catch (const std::exception& error) {
    fail(error);
  }
  log_.progress(step, true);
  log_.end_progress();
  finish_summary(operations, step);
  return summary_;
}

}  // namespace

// A stop requested before the run starts (a signal during setup) is honoured at its first step
// boundary; the request is cleared once the run returns.
RunSummary run_simulation(const RunConfig& config, const RunOptions& options) {
  Run run(config, options);
  try {
    const RunSummary summary = run.execute();
    stop_requested = 0;
    return summary;
  } catch (...) {
    stop_requested = 0;
    throw;
  }
}

void request_stop() noexcept { stop_requested = 1; }

}  // namespace memtube
