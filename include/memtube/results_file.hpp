#pragma once
// The HDF5 results file of a run (layout in docs/output.md). Written whole and atomically at
// every checkpoint (temporary file, fsync, rename), so a kill at any moment leaves a readable file
// with everything up to the last checkpoint. Pure C++.
#include <string>

#include "memtube/run_record.hpp"

namespace memtube {

void write_results_file(const std::string& path, const RunRecord& record);

// Reads a file written by write_results_file; throws std::runtime_error naming what is missing.
RunRecord read_results_file(const std::string& path);

// Human-readable summary for `memtube info FILE`: provenance, status, sweep points, progress,
// Widom estimates per point.
std::string describe_results_file(const std::string& path);

// Per-replica Widom estimates derived from the accumulators (what the file's widom/ group holds).
struct WidomSummary {
  double mu = 0, block_error = 0, effective_sample_size = 0;
  std::int64_t insertions = 0;
};
enum class WidomKind { overall = 0, planar = 1, tubular = 2 };
WidomSummary summarize_widom(const WidomRecord& record, WidomKind kind);

}  // namespace memtube
