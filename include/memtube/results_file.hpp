#pragma once
// The HDF5 results file of a run (layout in docs/output.md). Every write is atomic (temporary
// file, fsync, rename), so a kill at any moment leaves a readable file with everything up to the
// last checkpoint. While a run goes on, the rows it measured (series, staged samples) go at each
// checkpoint into a new immutable segment file in <stem>.history/ and the results file itself
// holds only the state of fixed size, so a checkpoint costs the same at step 1e4 and 1e6; the
// completed run is consolidated into one self-contained file. Pure C++.
#include <cmath>
#include <string>

#include "memtube/run_record.hpp"

namespace memtube {

// The format this memtube writes: 3 since snapshot hashes (2026-12-22; 2 since history segments,
// 2026-12-17), or the since_format of
// the newest series observable; files of older formats are read (their series lack the later
// observables), not resumed.
int results_format_version();

void write_results_file(const std::string& path, const RunRecord& record);

// At a checkpoint: the record's rows go into a new segment file (written atomically), then the
// results file is rewritten listing it; the record keeps no rows afterwards. Staged-insertion
// samples stay in the record while `keep_staged_samples` (the pilot still needs them). Segment files
// the results file does not list (left by a crash between the two writes) are removed.
void write_checkpoint(const std::string& path, RunRecord& record, bool keep_staged_samples = false);

// Rewrites a results file with every row inline and the given status (segments read, then
// removed): the form of a completed run.
void consolidate_results_file(const std::string& path, const std::string& status);

// The folder of a results file's history segments: <file name>.history next to it (one per
// results file, whatever its extension).
std::string history_folder(const std::string& results_file);

// Whether the results file lists history segments (reads only that).
bool lists_history_segments(const std::string& path);

// Refuses (std::invalid_argument naming it) a history-folder path that is a symlink or not a
// directory; removes the segment files there that `keep` does not list (other files stay), and the
// folder when it is left empty.
void check_history_folder(const std::string& results_file);
void remove_unlisted_segments(const std::string& results_file, const std::vector<HistorySegment>& keep);

// The record as an HDF5 file image in memory, and back (MPI ranks send their rows this way; a
// partial record may lack sweep points and lists no history segments).
std::vector<unsigned char> results_image(const RunRecord& record);
RunRecord read_results_image(const std::vector<unsigned char>& image);

// Reads a file written by write_results_file or write_checkpoint, its history segments assembled
// (the returned record lists no segments); throws std::runtime_error naming what is missing.
RunRecord read_results_file(const std::string& path);

// A stored text as one printable line: control characters (a newline in a status, a message or a
// config name) written as \n, \t or \xHH, so nothing read from a file breaks a line of output.
std::string printable(const std::string& text);

// The snapshot files a results file lists (/snapshots/files, relative to its folder), read alone.
std::vector<std::string> listed_snapshot_files(const std::string& path);

// Whether the file starts with the HDF5 signature (an image, whole or cut short by a kill mid-write).
bool starts_with_hdf5_signature(const std::string& path);

// True when `path` is a regular HDF5 file with the memtube results format attribute (reads only
// the root attributes).
bool is_results_file(const std::string& path);

// Per-replica Widom estimates derived from the accumulators (what the file's widom/ group holds).
struct WidomSummary {
  double mu = 0, block_error = 0, effective_sample_size = 0;
  std::int64_t insertions = 0;
};
enum class WidomKind { overall = 0, planar = 1, tubular = 2 };
WidomSummary summarize_widom(const WidomRecord& record, WidomKind kind);

// Below this effective sample size a Widom estimate is unconverged (one or a few insertions carry
// the average).
constexpr double kMinConvergedWidomEss = 50;

// Widom estimate of one sweep point from all its replicas: mu from the pooled log-sum-exp over
// every replica's insertions (the mean of per-replica -ln<w> is biased upward when the ESS is
// small), with the standard deviation of the per-replica mu (as [S] reports its replicas), a
// bootstrap error over the completed blocks of all replicas (resampled with replacement, fixed
// seed), and the pooled effective sample size (sum w)^2 / sum w^2.
struct PooledWidom {
  double mu = 0, replica_spread = 0, bootstrap_error = 0, effective_sample_size = 0;
  std::int64_t insertions = 0;
  int replicas = 0;        // replicas with a finite mu of their own
  bool converged = false;  // effective_sample_size >= kMinConvergedWidomEss
  // The error to quote: the replica spread, or the bootstrap error with a single replica.
  double error() const { return std::isfinite(replica_spread) ? replica_spread : bootstrap_error; }
};
PooledWidom pool_widom(const std::vector<const WidomRecord*>& replicas, WidomKind kind,
                       int bootstrap_samples = 200);

}  // namespace memtube
