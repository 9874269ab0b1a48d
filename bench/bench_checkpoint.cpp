// Checkpoint cost against run length: the staged C0 = 0.8 validation batch (2 ladders of 14
// windows of 30 x 30, a series sample every 500 steps, a staged sample every 10 steps) or 64 plain
// replicas of 30 x 30 (a sample every 100 steps) as a record at step 1e4 or 1e6, checkpointed every 2000
// steps. WholeFile rewrites every row (the format up to 2026-12-16); Segment writes the 2000 steps since the
// last checkpoint as a history segment and the fixed-size state (results_file.hpp). Seconds per checkpoint
// and bytes written per checkpoint.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "memtube/record_partition.hpp"
#include "memtube/results_file.hpp"
#include "memtube/run_config.hpp"
#include "memtube/run_driver.hpp"

namespace {

namespace fs = std::filesystem;
constexpr std::int64_t kCheckpointInterval = 2000, kSeriesInterval = 500, kStagedInterval = 10;

// The staged batch: 2 ladders of 14 windows. Without staged insertion: the issue's case, 64 plain
// replicas (their rows are spaced every 100 steps below).
std::string config_text(bool staged) {
  const std::string common = R"(
[membrane]
nx = 30
ny = 30
link_length = 1.292
[proteins]
c0 = 0.8
epsilon2 = 6.3
count = [0]
[output]
sample_interval = 10
checkpoint_interval = 0
[run]
steps = 20
equilibration_fraction = 0
seed = 3
)";
  const std::string staged_part = R"(replicas = 2
[insertion]
method = "staged"
windows = 14
interval = 10
exchange_interval = 10
)";
  return common + (staged ? staged_part : "replicas = 64\n");
}

fs::path bench_folder() {
  return fs::temp_directory_path() / ("memtube_bench_checkpoint_" + std::to_string(::getpid()));
}

// A real record of the batch, its rows repeated to cover steps (from, to].
memtube::RunRecord base_record(bool staged) {
  fs::create_directories(bench_folder());
  memtube::RunOptions options;
  options.output_file = (bench_folder() / (staged ? "base_staged.h5" : "base_plain.h5")).string();
  memtube::run_simulation(memtube::parse_run_config(config_text(staged)), options);
  return memtube::read_results_file(options.output_file);
}

memtube::RunRecord record_with_rows(bool staged, std::int64_t from, std::int64_t to) {
  static const memtube::RunRecord staged_base = base_record(true), plain_base = base_record(false);
  const memtube::RunRecord& base = staged ? staged_base : plain_base;
  const std::int64_t series_interval = staged ? kSeriesInterval : 100;
  memtube::RunRecord r = base;
  const std::size_t R = r.replicas.size();
  r.total_steps = 10 * to;
  r.chain.step = to;
  memtube::TimeSeries& s = r.series;
  const memtube::TimeSeries one = base.series;
  s = {};
  for (std::int64_t step = (from / series_interval + 1) * series_interval; step <= to;
       step += series_interval) {
    s.step.push_back(step);
    s.production.push_back(1);
    s.columns.resize(one.columns.size());
    for (std::size_t k = 0; k < one.columns.size(); ++k)
      if (!one.columns[k].empty())
        s.columns[k].insert(s.columns[k].end(), one.columns[k].begin(), one.columns[k].begin() + R);
  }
  memtube::StagedRecord& g = r.staged;
  if (!staged) return r;
  const memtube::StagedRecord first = base.staged;
  g.step.clear(), g.window.clear(), g.a.clear(), g.b.clear(), g.host_curvature.clear(),
      g.tubular_fraction.clear();
  for (std::int64_t step = (from / kStagedInterval + 1) * kStagedInterval; step <= to;
       step += kStagedInterval) {
    g.step.push_back(step);
    for (auto [to_column, from_column] : {std::pair{&g.a, &first.a},
                                          {&g.b, &first.b},
                                          {&g.host_curvature, &first.host_curvature},
                                          {&g.tubular_fraction, &first.tubular_fraction}})
      to_column->insert(to_column->end(), from_column->begin(), from_column->begin() + R);
    g.window.insert(g.window.end(), first.window.begin(), first.window.begin() + R);
  }
  return r;
}

void run_checkpoints(benchmark::State& state, bool segments) {
  const std::int64_t step = state.range(0);
  const bool staged_batch = state.range(1) == 28;
  const std::string path = (bench_folder() / (segments ? "segment.h5" : "whole.h5")).string();
  // Segment: the history so far as listed segments, the record's rows the last interval's.
  memtube::RunRecord record = record_with_rows(staged_batch, segments ? step - kCheckpointInterval : 0, step);
  if (segments)
    for (std::int64_t end = kCheckpointInterval; end < step; end += kCheckpointInterval)
      record.history.push_back(
          {"listed_" + std::to_string(end) + ".h5", 4, 200, end - kCheckpointInterval, end});
  const memtube::TimeSeries rows = record.series;
  const memtube::StagedRecord staged = record.staged;
  const auto history = record.history;
  double seconds = 0, bytes = 0;
  for (auto _ : state) {
    record.series = rows;
    record.staged = staged;
    record.history = history;
    const auto start = std::chrono::steady_clock::now();
    if (segments)
      memtube::write_checkpoint(path, record);
    else
      memtube::write_results_file(path, record);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.SetIterationTime(elapsed);
    seconds += elapsed;
    bytes += fs::file_size(path);
    if (segments)
      bytes += fs::file_size(fs::path(memtube::history_folder(path)) / record.history.back().file);
  }
  state.counters["bytes_per_checkpoint"] = bytes / state.iterations();
  state.counters["checkpoints_per_s"] = state.iterations() / seconds;
}

void CheckpointWholeFile(benchmark::State& state) { run_checkpoints(state, false); }
void CheckpointSegment(benchmark::State& state) { run_checkpoints(state, true); }

// Args: step, replicas (28: the staged batch, 64: plain replicas).
BENCHMARK(CheckpointWholeFile)
    ->ArgsProduct({{10000, 1000000}, {28, 64}})
    ->Iterations(3)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(CheckpointSegment)
    ->ArgsProduct({{10000, 1000000}, {28, 64}})
    ->Iterations(5)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// What rank 0 of an MPI run does per checkpoint (docs/mpi.md), without the network: encode its own
// share as an HDF5 image, decode the images of all ranks, merge them, write the checkpoint. The
// other ranks' encodes run at the same time on their own cores, so they are not counted. The 64
// plain replicas at step 1e4 (the rows of the last 2000 steps); ranks = 1 is the single-process
// write_checkpoint.
void CheckpointMergedRanks(benchmark::State& state) {
  const int ranks = static_cast<int>(state.range(0));
  const std::string path = (bench_folder() / "merged.h5").string();
  const memtube::RunRecord whole = record_with_rows(false, 10000 - kCheckpointInterval, 10000);
  const int rows = static_cast<int>(whole.replicas.size());
  std::vector<memtube::RunRecord> shares;
  std::vector<std::vector<unsigned char>> images;
  for (int k = 0; k < ranks; ++k) {
    shares.push_back(memtube::select_rows(whole, memtube::rank_rows(rows, 1, k, ranks)));
    images.push_back(memtube::results_image(shares.back()));
  }
  double bytes = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    if (ranks == 1) {
      memtube::RunRecord record = whole;
      memtube::write_checkpoint(path, record);
    } else {
      images[0] = memtube::results_image(shares[0]);
      std::vector<memtube::RunRecord> parts;
      for (const auto& image : images) parts.push_back(memtube::read_results_image(image));
      memtube::RunRecord merged = memtube::merge_rows(parts);
      memtube::write_checkpoint(path, merged);
    }
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    for (const auto& image : images) bytes += image.size();
    memtube::remove_unlisted_segments(path, {});
  }
  state.counters["image_bytes_per_checkpoint"] = ranks > 1 ? bytes / state.iterations() : 0.0;
}

BENCHMARK(CheckpointMergedRanks)
    ->Arg(1)
    ->Arg(2)
    ->Arg(8)
    ->Iterations(5)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
