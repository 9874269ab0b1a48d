#pragma once
// The DTMC sampler of a replica batch: checkerboard vertex moves and link flips, then host-vertex
// moves and Kawasaki protein exchanges, for every replica of the batch in each kernel launch.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "memtube/move_counters.hpp"
#include "memtube/replica_batch.hpp"
#include "memtube/sampler_settings.hpp"

namespace memtube {

struct MoveStatistics {
  std::vector<std::int64_t> counts;  // (R, move_counter_count)
  std::int64_t count(int replica, MoveCounter c) const { return counts[replica * move_counter_count + c]; }
  double acceptance(int replica, MoveCounter attempts) const;  // accepts / attempts for that kind
};

// A move to evaluate without applying it (diagnostics and tests): displace `vertex` to
// `position`, flip the edge in ring slot `slot` of `vertex`, or move the field hosted by `vertex`
// to the free vertex `target`.
struct TrialMove {
  enum Kind { vertex_displacement, link_flip, field_move } kind = vertex_displacement;
  int replica = 0;
  int vertex = 0;
  int slot = 0;
  int target = -1;
  std::array<Real, 3> position{0, 0, 0};
};

struct TrialResult {
  bool allowed = false;      // every hard constraint holds
  double energy_change = 0;  // local dE as the sampler computes it (valid when allowed)
};

// One tuning update of a move's step from its acceptance over the last window: x0.9 below
// `low`, x1.1 (at most `largest`) above `high`.
inline Real tuned_step(Real step, double acceptance, double low, double high, Real largest) {
  if (acceptance < low) return 0.9 * step;
  if (acceptance > high) return 1.1 * step < largest ? 1.1 * step : largest;
  return step;
}
// delta towards 30-50 % vertex acceptance. Shared by tune_vertex_step and the run driver.
inline Real tuned_vertex_step(Real delta, double acceptance, double low = 0.3, double high = 0.5) {
  return tuned_step(delta, acceptance, low, high, 0.5);
}
// The box step towards 15-35 % acceptance: where broken tethers reject (their chance grows
// linearly with the step) acceptance times step^2 peaks at e^-2 = 14 %, where the energy does, at
// 25-45 %.
inline Real tuned_box_step(Real step, double acceptance) {
  const Real tuned = tuned_step(step, acceptance, 0.15, 0.35, kMaxBoxLogAreaStep);
  return tuned > kMinBoxLogAreaStep ? tuned : kMinBoxLogAreaStep;
}

// Auxiliary state of the chain that is not part of the configuration.
template <class ExecutionSpace>
struct SamplerState {
  using memory_space = typename ExecutionSpace::memory_space;
  template <class DataType>
  using View = Kokkos::View<DataType, Kokkos::LayoutRight, memory_space>;

  View<Real*> vertex_step;  // (R) delta
  // Checkerboard: cells_per_axis(R, 2), grid shift (R, 2), colour order (R, 4), cell lists.
  int max_cells = 0;
  View<int* [2]> cells_per_axis;
  View<Real* [2]> grid_shift;
  View<int* [4]> colour_order;
  View<int**> vertex_cell;   // (R, N)
  View<int**> cell_offsets;  // (R, max_cells + 1)
  View<int**> cell_members;  // (R, N) vertices grouped by cell
  View<int*> next_cell;      // (R) the next cell of the colour a team takes
  // Bead grid for self-avoidance: buckets of width >= 1 in x, y and z (z hashed modulo its count).
  static constexpr int bucket_capacity = kMaxBeadBucketCapacity;
  static constexpr int z_buckets = 8;
  int max_buckets = 0;
  int bucket_limit = bucket_capacity;  // beads a bucket may hold (settings.bead_bucket_capacity)
  View<int* [2]> buckets_per_axis;     // (R, 2) in x and y
  View<int**> bucket_size;             // (R, max_buckets)
  View<int***> bucket_members;         // (R, max_buckets, bucket_capacity)
  View<int**> vertex_bucket;           // (R, N)
  View<int*> grid_error;               // (R) a GridError code (kernels/bead_grid.hpp), 0 if none
  // Field columns for the range queries of the field moves (kernels/field_columns.hpp).
  int max_field_columns = 0;
  View<int* [2]> field_columns_per_axis;  // (R, 2)
  View<int**> column_offsets;             // (R, max_field_columns + 1)
  View<int**> column_members;             // (R, N) vertices grouped by column
  View<int**> host_offsets;  // (R, max_field_columns + 1) the fields grouped by their host's column
  View<int**> host_members;  // (R, max_proteins) field indices grouped by column
  View<Real**> host_drift;   // (R, max_proteins) xy path of each host since the last build
  View<Real*> colour_slack;  // (R) longest host_drift before the current colour
  View<Real**> trial_field, trial_energy;  // (R, N) scratch of the field moves
  View<Real**> trial_contribution;         // (R, N) with the per-field cache, else (R, 0)
  int visited_lists = 1;                   // per replica: one per team thread on the checkerboard
  View<int**> visited_vertices;            // (R x visited_lists, N) vertices those hold
  // Protein phase on the checkerboard (1) or serial (0), per replica; fields grouped by cell.
  View<int*> protein_checkerboard;   // (R)
  View<int**> protein_cell_offsets;  // (R, max_cells + 1)
  View<int**> protein_cell_members;  // (R, max_proteins)
  View<std::int64_t**> move_counts;  // (R, move_counter_count)
  // Collective height moves (undulation, bump): each vertex's height change (R, N; (R, 0) without them) and
  // per replica whether the proposal was allowed and its energy change (R, 2).
  View<Real**> height_change;
  View<Real* [2]> height_move_outcome;
  View<Real*> cached_energy_sum;  // (R) scratch for the drift check
  // Box moves: the ln A_p step (R), the smallest side the decomposition allows (R, 2), and per
  // replica whether the last proposal was accepted and its Metropolis exponent (R, 2).
  View<Real*> box_step;
  View<Real* [2]> box_floor;
  View<Real* [2]> box_outcome;
};

template <class ExecutionSpace>
class Sampler {
 public:
  // Takes the batch (views are shared handles) and computes its geometry.
  Sampler(const ExecutionSpace& exec, ReplicaBatch<ExecutionSpace> batch, const SamplerSettings& settings);

  // Runs `steps` MC steps. Throws std::runtime_error if the energy check fails (drift, NaN).
  void run(std::int64_t steps);
  // The box moves of `steps` steps alone with the Jacobian term dropped (kernels/box_move.hpp):
  // the wrong chain the detailed-balance test (tests/test_box_moves.cpp) must tell from run().
  void run_box_moves_without_jacobian(std::int64_t steps);
  // Recomputes every energy; returns the largest |E_cached - E_full| / max(|E_full|, 1) and
  // leaves the caches equal to the full recomputation.
  double check_energy();
  // Equilibration helper: adjusts each replica's delta towards the acceptance window
  // [low, high] from the acceptance of the last `steps` steps (run inside).
  void tune_vertex_step(std::int64_t steps, double low = 0.3, double high = 0.5);

  // Local energy differences of trial moves, evaluated one after another on the current state
  // (checkerboard cells are ignored; the bead grid is rebuilt first).
  std::vector<TrialResult> evaluate_trial_moves(const std::vector<TrialMove>& moves);

  // Test-area method (kernels/test_area.hpp): per replica the energy changes of the frozen state
  // when x, y and the box are scaled by 1 + epsilon and by 1 - epsilon (0 < epsilon <=
  // kMaxTestAreaEpsilon), +inf where the scaled state breaks a hard constraint; (R, 2) row-major.
  std::vector<double> test_area_energies(Real epsilon);

  // Energy change of every replica's state if its heights moved by amplitude cos(q . r + phase),
  // q = 2 pi (m / L_x, n / L_y) (an undulation move, evaluated, not applied).
  std::vector<TrialResult> evaluate_undulation(int m, int n, Real phase, Real amplitude);
  // The same for a bump move (kernels/bump_move.hpp) centred on vertex `centre` with height
  // change `amplitude` there (bump_radius from the settings).
  std::vector<TrialResult> evaluate_bump(int centre, Real amplitude);

  // The checkerboard of each replica, part of its trajectory: cells along x and y, and whether
  // the protein phase runs on it (1) or serially (0).
  struct Decomposition {
    int cells_x = 1, cells_y = 1, protein_checkerboard = 0;
  };
  std::vector<Decomposition> decomposition() const;
  // Threads of each replica's team (not part of the trajectory).
  int team_threads() const;

  // Device memory held by the batch and the sampler state (all replicas), in bytes.
  std::size_t memory_bytes() const;

  MoveStatistics statistics() const;
  void reset_statistics();
  void restore_statistics(const MoveStatistics& statistics);  // resuming from a checkpoint
  std::vector<Real> vertex_steps() const;
  void set_vertex_steps(const std::vector<Real>& steps);  // one delta per replica
  std::vector<Real> box_steps() const;                    // largest |d ln A_p| of a box move
  void set_box_steps(const std::vector<Real>& steps);     // one per replica, in (0, 0.018]
  std::int64_t step() const { return step_; }
  void set_step(std::int64_t step) { step_ = step; }  // resuming from a checkpoint
  const ReplicaBatch<ExecutionSpace>& batch() const { return batch_; }
  const SamplerSettings& settings() const { return settings_; }
  // The auxiliary state (view handles): kernels outside the sampler reuse its scratch lists.
  const SamplerState<ExecutionSpace>& state() const { return state_; }
  const ExecutionSpace& execution_space() const { return exec_; }

 private:
  void build_cell_and_bucket_lists();
  // Throws if a replica's bead grid overflowed or a move met a full bucket (GridError).
  void check_bead_grid() const;
  void allocate_work_views();
  void vertex_phase();
  void flip_phase();
  void protein_phase();
  void undulation_phase();
  void bump_phase();
  template <class MakeMove>
  // Labels as literals: no string is built inside a step.
  void run_height_moves(int count, const char* label, const char* geometry_label, const MakeMove& make);
  template <class Proposal, class MakeMove>
  std::vector<TrialResult> evaluate_height_move(const Proposal& proposal, const std::string& label,
                                                const MakeMove& make);
  template <bool kJacobian>
  void box_phase();

  ExecutionSpace exec_;
  ReplicaBatch<ExecutionSpace> batch_;
  SamplerSettings settings_;
  SamplerState<ExecutionSpace> state_;
  std::int64_t step_ = 0;
};

}  // namespace memtube
