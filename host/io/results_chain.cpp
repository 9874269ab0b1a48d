// /curvature_histogram, /snapshots and /checkpoint: P(H) counts, the snapshot list and the chain
// state a resume continues.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <utility>

#include "memtube/autocorrelation.hpp"
#include "memtube/curvature_histogram.hpp"
#include "memtube/run_config.hpp"
#include "memtube/sampler_settings.hpp"
#include "memtube/series_observables.hpp"
#include "memtube/undulation_spectrum.hpp"
#include "record_consistency.hpp"
#include "results_groups.hpp"
#include "results_layout.hpp"

namespace memtube {

void write_histogram(const Location& file, const RunRecord& record) {
  const Location g = file.create_group("curvature_histogram");
  std::vector<double> edges, density;
  for (int b = 0; b <= record.curvature_bins; ++b)
    edges.push_back(record.curvature_min +
                    (record.curvature_max - record.curvature_min) * b / record.curvature_bins);
  const double width = (record.curvature_max - record.curvature_min) / record.curvature_bins;
  for (std::size_t r = 0; r < record.replicas.size(); ++r) {
    const auto first = record.curvature_counts.begin() + r * record.curvature_bins;
    const std::vector<double> counts(first, first + record.curvature_bins);
    const double outside =
        static_cast<double>(record.curvature_outside[2 * r] + record.curvature_outside[2 * r + 1]);
    for (double d : curvature_density(counts, outside, width)) density.push_back(d);
  }
  const std::vector<hsize_t> dims{record.replicas.size(), hsize_t(record.curvature_bins)};
  g.write("edges", edges);
  g.write("counts", record.curvature_counts, dims);
  g.write("outside", record.curvature_outside, {record.replicas.size(), 2});
  g.write("density", density, dims);
}

void read_histogram(const Location& file, RunRecord& record) {
  const Location g = file.open_group("curvature_histogram");
  const auto edges = g.read<double>("edges");
  require(edges.size() >= 2 && edges.size() <= 100001 && edges.back() > edges.front(),
          "curvature_histogram/edges", "fewer than two increasing edges");
  record.curvature_bins = static_cast<int>(edges.size()) - 1;
  record.curvature_min = edges.front();
  record.curvature_max = edges.back();
  record.curvature_counts = g.read<std::int64_t>("counts");
  record.curvature_outside = g.read<std::int64_t>("outside");
}

void write_snapshot_list(const Location& file, const RunRecord& record) {
  const Location g = file.create_group("snapshots");
  g.write("step", record.snapshot_steps);
  g.write_string("files", join_lines(record.snapshot_files));
  if (record.format_version >= 3) {
    std::vector<std::int64_t> hashes(record.snapshot_hashes.begin(), record.snapshot_hashes.end());
    g.write("content_fnv1a64", hashes);
  }
}

void read_snapshot_list(const Location& file, RunRecord& record) {
  const Location g = file.open_group("snapshots");
  record.snapshot_steps = g.read<std::int64_t>("step");
  record.snapshot_files = split_lines(g.read_string("files"));
  require(record.snapshot_files.size() == record.snapshot_steps.size(), "snapshots/files",
          count_text(record.snapshot_files.size()) + " files for " +
              count_text(record.snapshot_steps.size()) + " steps");
  // Format 3 lists each snapshot file's hash; older files have none (and may not hold one: a
  // relabelled format 3 file would switch the check off).
  const bool hashed = g.has("content_fnv1a64");
  require(hashed == (record.format_version >= 3), "snapshots/content_fnv1a64",
          record.format_version >= 3 ? "missing (format 3 lists a hash per snapshot file)"
                                     : "present in a format " + std::to_string(record.format_version) +
                                           " file, which has no snapshot hashes");
  record.snapshot_hashes.clear();
  if (hashed) {
    const auto hashes = g.read<std::int64_t>("content_fnv1a64");
    require(hashes.size() == record.snapshot_steps.size(), "snapshots/content_fnv1a64",
            count_text(hashes.size()) + " hashes for " + count_text(record.snapshot_steps.size()) + " steps");
    record.snapshot_hashes.assign(hashes.begin(), hashes.end());
  }
  for (std::size_t i = 0; i < record.snapshot_steps.size(); ++i) {
    require(record.snapshot_steps[i] <= record.total_steps &&
                (i == 0 || record.snapshot_steps[i] > record.snapshot_steps[i - 1]),
            "snapshots/step", "steps must increase within [0, total_steps]");
    require(is_local_name(record.snapshot_files[i]), "snapshots/files",
            "\"" + record.snapshot_files[i] + "\" is not a snapshot name next to the results file");
  }
}

void write_checkpoint_state(const Location& file, const RunRecord& record) {
  const Location g = file.create_group("checkpoint");
  const ChainState& c = record.chain;
  const hsize_t R = c.replica_count, N = c.vertex_count;
  g.set_attribute("step", c.step);
  // Every row of the run, in segments and inline: a lost /history is noticed.
  std::int64_t series_rows = static_cast<std::int64_t>(record.series.samples()),
               staged_rows = static_cast<std::int64_t>(record.staged.samples());
  for (const HistorySegment& h : record.history) series_rows += h.series_rows, staged_rows += h.staged_rows;
  g.set_attribute("series_rows", series_rows);
  g.set_attribute("staged_rows", staged_rows);
  g.write_string("move_counter_names", join_lines(record.move_counter_names));
  const hsize_t counters = record.move_counter_names.size();
  g.write("positions", c.positions, {R, N, 3});
  g.write("neighbors", c.neighbors, {R, N, hsize_t(kMaxDegree)});
  g.write("protein_vertex", c.protein_vertex, {R, hsize_t(c.max_proteins)});
  g.write("protein_count", c.protein_count);
  g.write("vertex_step", c.vertex_step);
  if (record.format_version >= 4) {
    g.write("box", c.box, {R, 2});
    g.write("box_step", c.box_step);
  }
  g.write("move_counts", c.move_counts, {R, counters});
  g.write("window_counts", c.window_counts, {R, counters});
  g.write("sample_counts", c.sample_counts, {R, counters});
}

// The chain state (types, shapes and index ranges already checked by the layout).
void read_checkpoint_state(const Location& file, RunRecord& record) {
  const Location g = file.open_group("checkpoint");
  ChainState& c = record.chain;
  c.step = g.integer_attribute("step");
  record.move_counter_names = split_lines(g.read_string("move_counter_names"));
  const auto dims = g.dims("positions");
  require(dims.size() == 3 && g.dims("protein_vertex").size() == 2, "checkpoint/positions",
          "not (replicas, vertices, 3)");
  c.replica_count = static_cast<int>(dims[0]);
  c.vertex_count = static_cast<int>(dims[1]);
  c.max_proteins = static_cast<int>(g.dims("protein_vertex")[1]);
  c.positions = g.read<double>("positions");
  c.neighbors = g.read<int>("neighbors");
  c.protein_vertex = g.read<int>("protein_vertex");
  c.protein_count = g.read<int>("protein_count");
  c.vertex_step = g.read<double>("vertex_step");
  require(g.has("box") == (record.format_version >= 4) && g.has("box_step") == (record.format_version >= 4),
          "checkpoint/box, box_step",
          record.format_version >= 4 ? "missing (format 4 records them)"
                                     : "present in a format " + std::to_string(record.format_version) +
                                           " file, which does not record them");
  if (record.format_version >= 4) {
    c.box = g.read<double>("box");
    c.box_step = g.read<double>("box_step");
  }
  c.move_counts = g.read<std::int64_t>("move_counts");
  c.window_counts = g.read<std::int64_t>("window_counts");
  c.sample_counts = g.read<std::int64_t>("sample_counts");
  const std::size_t R = c.replica_count, N = c.vertex_count, P = c.max_proteins,
                    C = record.move_counter_names.size();
  require(R == record.replicas.size(), "checkpoint/positions",
          count_text(R) + " replicas, the replica table has " + count_text(record.replicas.size()));
  require(N >= 3, "checkpoint/positions", "fewer than 3 vertices");
  for (std::size_t r = 0; r < R; ++r) {
    require(record.replicas[r].protein_count < static_cast<int>(N), "replicas/n_p",
            "replica " + count_text(r) + ": more fields than vertices");
    for (int k = 0; k < c.protein_count[r]; ++k)
      require(c.protein_vertex[r * P + k] >= 0, "checkpoint/protein_vertex", "a counted field has no vertex");
  }
  require(C >= 1 && c.move_counts.size() == R * C, "checkpoint/move_counts", "not (replicas, counters)");
  require(c.step <= record.total_steps, "checkpoint", "step outside [0, total_steps]");
}

}  // namespace memtube
