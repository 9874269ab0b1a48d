#pragma once
// Everything a run has measured and needs to continue, on the host: the content of the results
// file (docs/output.md). The run driver fills it; results_file.hpp writes and reads it. Pure C++.
#include <cstdint>
#include <string>
#include <vector>

#include "memtube/replica_setup.hpp"
#include "memtube/undulation_spectrum.hpp"
#include "memtube/widom.hpp"

namespace memtube {

// One row of the replica parameter table.
struct ReplicaInfo {
  int point = 0;             // sweep point
  int replica_in_point = 0;  // 0 .. replicas-1
  std::uint32_t replica_id = 0;
  MembraneParameters parameters;
  int protein_count = 0;
  Real excess_area_target = 0;  // 0: point given by link length
  Real box_x = 0, box_y = 0;    // projected area A_p = box_x * box_y
  // Staged insertion: the row is window `window` of ladder `ladder` (-1: no staged insertion).
  // Measurements of the row (series, P(H), spectrum, Widom, snapshots) follow the window, i.e.
  // whichever batch replica holds it; the chain state and replica_id follow the batch replica
  // that started there.
  int ladder = -1, window = -1;
  // Checkerboard of the chain (part of its trajectory, Sampler::decomposition): cells along x and
  // y, protein phase on it (1) or serial (0). cells_x = 0: not recorded (results format < 3).
  int cells_x = 0, cells_y = 0, protein_checkerboard = 0;
  // The smallest box box moves allow (the sampler's box floor, host/sampler.cpp): the starting
  // side over the starting link length, where the lattice's links would be 1 long in-plane.
  Real box_floor_x() const { return box_x / (parameters.link_length > 1 ? parameters.link_length : Real(1)); }
  Real box_floor_y() const { return box_y / (parameters.link_length > 1 ? parameters.link_length : Real(1)); }
};

// Samples every output.sample_interval steps; per-replica arrays are (samples, R) row-major.
struct TimeSeries {
  std::vector<std::int64_t> step;
  std::vector<int> production;  // 1 if the sample lies in the production phase
  // One (samples, R) column per series observable, in the order of series_observables()
  // (series_observables.hpp); a column the run does not record is empty.
  std::vector<std::vector<Real>> columns;
  std::size_t samples() const { return step.size(); }
  // The column of the observable of that name (empty when not recorded); throws for an unknown one.
  const std::vector<Real>& column(const std::string& name) const;
  std::vector<Real>& column(const std::string& name);
  // The production samples of one replica r (of R) in a column, in time order.
  std::vector<Real> production_values(const std::string& name, std::size_t R, std::size_t r) const;
};

// The mean of the values in order (NaN when there are none).
double mean_or_nan(const std::vector<Real>& values);

// Widom accumulators of one replica, with the completed blocks of the within-run error.
struct WidomRecord {
  WidomAccumulator total;
  std::vector<WidomAccumulator> blocks;  // completed blocks (block_samples samples each)
  WidomAccumulator current_block;
};

// Configuration and chain state at the last checkpoint (rings padded with -1 to kMaxDegree).
struct ChainState {
  std::int64_t step = 0;
  int replica_count = 0, vertex_count = 0, max_proteins = 0;
  std::vector<Real> positions;      // (R, N, 3)
  std::vector<int> neighbors;       // (R, N, kMaxDegree)
  std::vector<int> protein_vertex;  // (R, max_proteins), -1 padded
  std::vector<int> protein_count;   // (R)
  std::vector<Real> vertex_step;    // (R)
  std::vector<Real> box;            // (R, 2) Lx, Ly now (format 4; moves at frame tension)
  std::vector<Real> box_step;       // (R) largest |d ln A_p| of a box move (0: no box moves)
  bool moves_box() const {          // a run at constant frame tension
    for (Real s : box_step)
      if (s > 0) return true;
    return false;
  }
  std::vector<std::int64_t> move_counts;    // (R, move counters) since the start of the run
  std::vector<std::int64_t> window_counts;  // counters at the start of the running tuning window
  std::vector<std::int64_t> sample_counts;  // counters at the last time-series sample
};

// Staged insertion: the window ladders (one per point and replica) and the test-field samples.
// Per-ladder arrays are (L, K) or (L, K - 1) row-major; samples are (S) and (S, R) with R batch
// replicas (a batch replica changes window by exchange: `window` says which it held).
struct StagedRecord {
  int windows = 0;  // K; 0: no staged insertion in this run
  int interval = 0, exchange_interval = 0;
  std::int64_t pilot_steps = 0;
  std::vector<double> pilot_lambdas;            // (L, K) couplings of the pilot (empty: no pilot)
  std::vector<double> lambdas;                  // (L, K)
  std::vector<int> members;                     // (L, K) batch replicas of each ladder
  std::vector<int> replica_of_window;           // (L, K)
  std::vector<std::int64_t> attempts, accepts;  // (L, K - 1) since the start of production
  std::vector<int> last_end;                    // (L, K) per member: last end window visited, -1
  std::vector<std::int64_t> round_trips;        // (L, K) per member, since the start of production
  std::vector<std::int64_t> step;               // (S)
  std::vector<int> window;                      // (S, R)
  std::vector<double> a, b, host_curvature, tubular_fraction;  // (S, R)
  int ladders() const { return windows > 0 ? static_cast<int>(members.size()) / windows : 0; }
  std::size_t samples() const { return step.size(); }
  void clear_samples() {
    step.clear();
    window.clear();
    a.clear();
    b.clear();
    host_curvature.clear();
    tubular_fraction.clear();
  }
};

// A history segment: the series and staged-insertion rows measured between two checkpoints of a
// running file, in their own immutable file in the history folder (results_file.hpp).
struct HistorySegment {
  std::string file;                // name inside the results file's history folder
  std::uint64_t content_hash = 0;  // FNV-1a of the segment file's bytes
  std::int64_t series_rows = 0, staged_rows = 0;
  // Its rows have steps in (after_step, up_to_step]; segment k + 1 starts where k ends, the first at
  // 0, and the last ends at or after the checkpoint step, so a lost segment is noticed.
  std::int64_t after_step = 0, up_to_step = 0;
};

struct RunRecord {
  // Provenance.
  std::string format = "memtube-results";
  int format_version = 4;  // results_format_version() of the memtube that wrote it
  std::string code_version, config_text, config_name;
  std::uint64_t seed = 0;
  std::int64_t total_steps = 0, equilibration_steps = 0;
  // run.steps when the run began (format 3): equilibration_steps is run.equilibration_fraction of
  // it, and stays so when run.steps or --extend lengthen the run. 0 in older formats.
  std::int64_t first_run_steps = 0;
  std::string status = "running";  // running | completed | failed | interrupted
  int mpi_ranks = 1;               // MPI ranks of the run that last wrote the file (provenance only)
  std::string message;             // why it failed or stopped

  std::vector<ReplicaInfo> replicas;
  int point_count = 0;
  std::vector<std::string> move_counter_names;

  TimeSeries series;
  // P(H) over vertices and production samples: counts (R, bins) over [min, max); outside: clipped
  // into the first and last bin is wrong for densities, so they are counted apart.
  int curvature_bins = 0;
  Real curvature_min = 0, curvature_max = 0;
  std::vector<std::int64_t> curvature_counts;   // (R, bins)
  std::vector<std::int64_t> curvature_outside;  // (R, 2) below min, at or above max

  WidomSettings widom_settings;
  std::vector<WidomRecord> widom;  // (R)
  std::int64_t widom_samples = 0;

  Real spectrum_q_max = 0;
  Real test_area_epsilon = 0;                 // 0: no test-area samples
  std::vector<SpectrumAccumulator> spectrum;  // (R)

  std::vector<std::int64_t> snapshot_steps;
  std::vector<std::string> snapshot_files;  // relative to the results file's folder
  // FNV-1a of each snapshot file's bytes as written (format 3): a damaged, replaced or foreign
  // snapshot file is refused by its readers.
  std::vector<std::uint64_t> snapshot_hashes;

  StagedRecord staged;

  // Segments holding the first rows of series/ and of the staged samples, in order; the record's
  // own rows follow them. Empty in a completed file and after read_results_file, which assembles
  // every row.
  std::vector<HistorySegment> history;

  ChainState chain;
};

}  // namespace memtube
