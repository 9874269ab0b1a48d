#pragma once
// How the Markov chain moves (docs/method.md section 4). Pure C++: read from configs, written to outputs.
#include <cstdint>

#include "memtube/types.hpp"

namespace memtube {

// Room per bead-grid bucket compiled into the sampler state (kernels/bead_grid.hpp).
constexpr int kMaxBeadBucketCapacity = 16;

// Largest relative xy scaling of the test-area method: the bead grid finds every pair that a
// shrink by up to 1 % can bring into contact (kernels/bead_grid.hpp).
constexpr Real kMaxTestAreaEpsilon = 0.005;
// Largest |ln(A_p' / A_p)| of one box move (kernels/box_move.hpp): the sides shrink by at most
// 0.9 %, within the 1 % the bead grid's 27 buckets cover (kernels/bead_grid.hpp).
constexpr Real kMaxBoxLogAreaStep = 0.018;
// The smallest (run.box_step's lower bound, and the tuner's floor): below it a box move cannot
// change A_p measurably in a run's length.
constexpr Real kMinBoxLogAreaStep = 1e-6;

// SamplerSettings::max_cells_per_axis: cells at least auto_cell_width wide.
constexpr int kAutoCells = -1;

struct SamplerSettings {
  std::uint64_t seed = 1;
  // The batch's first replica in the whole run (an MPI rank's share starts there): error messages
  // name replicas by their number in the run. Nothing else depends on it.
  int first_replica = 0;
  Real vertex_step = 0.1;  // delta: vertex displacements uniform in [-delta, delta]^3 (initial value)

  // Attempts per MC step, as multiples of N (vertices). Defaults: N vertex moves, N_L = 3N link
  // flips, N_L Kawasaki protein exchanges, and one host-vertex move per protein.
  Real vertex_moves_per_vertex = 1.0;
  Real link_flips_per_vertex = 3.0;
  Real protein_exchanges_per_vertex = 3.0;
  Real host_moves_per_protein = 1.0;
  // Teleports of a replica's staged-insertion test field per step: to a uniformly drawn vertex
  // (symmetric), rejected if occupied, Metropolis otherwise (samples its position at small lambda).
  Real test_field_teleports = 0.0;
  // Collective undulation moves per step (kernels/undulation_move.hpp): the heights of all
  // vertices displaced by one Fourier mode of the frame with max(|m|, |n|) <= undulation_max_mode,
  // amplitude uniform within undulation_amplitude times the mode's 1-kT amplitude. 0: none.
  int undulation_moves = 0;
  int undulation_max_mode = 2;
  Real undulation_amplitude = 0.5;
  // Collective bump moves per step (kernels/bump_move.hpp): the heights within bump_radius of a
  // field's host (drawn uniformly) raised by delta (1 - d^2 / R^2)^2, delta uniform within
  // +-bump_amplitude (a0). 0: none.
  int bump_moves = 0;
  Real bump_radius = 4.0;
  Real bump_amplitude = 0.3;
  // Box moves per step at each replica's frame tension (kernels/box_move.hpp): x, y and the box
  // scaled together, ln A_p by up to box_log_area_step (<= kMaxBoxLogAreaStep, 0.018). 0: none,
  // the projected area stays fixed. With box moves the checkerboard and bead grid are sized for
  // the box floor, the initial side over the initial link length (links of in-plane length 1).
  int box_moves = 0;
  Real box_log_area_step = 0.01;

  // Hard constraints of the moves.
  Real min_tether_squared = 1.0;  // bonds keep 1 < l^2 < 3 (a0 = 1)
  Real max_tether_squared = 3.0;
  Real bead_diameter_squared = 1.0;  // every vertex pair |r_u - r_v|^2 > 1
  Real fold_limit = -0.5;            // edge-adjacent faces keep N . N' >= fold_limit
  int min_degree = 3;                // flips never take a degree below this ...
  int max_degree = 9;                // ... or above this cap (<= kMaxDegree)
  // Beads one bead-grid bucket holds (1 ... kMaxBeadBucketCapacity). A move into a full bucket
  // would be rejected while its reverse is not (detailed balance), so it stops the run with an
  // error instead; lowering this exists for tests of that path.
  int bead_bucket_capacity = kMaxBeadBucketCapacity;

  // Checkerboard cells must be wider than the reach of a move: the 2-ring (2 sqrt 3) plus a bead.
  Real min_cell_width = 2.0 * 1.7320508075688772 + 1.0;
  // At most this many cells per axis (even; 0 = as many as min_cell_width allows; kAutoCells =
  // cells at least auto_cell_width wide). Moves that would leave their cell and flips with a
  // corner outside it are rejected, so small cells cost mobility (at 8 x 6 cells of the 30 x 30
  // membrane over half of the link picks of flips are rejected by the cell rule, at 2 x 2 about a
  // fifth). The automatic width gives today's 2 x 2 cells up to about 45 x 45 vertices and many
  // cells per colour for the threads of a team on large membranes (16 x 14 at 200 x 200), and it
  // depends on the box only, so the trajectory does not depend on the thread count.
  // The decomposition is part of the trajectory: keep it the same to compare backends bitwise.
  int max_cells_per_axis = kAutoCells;
  Real auto_cell_width = 16.0;

  // Threads of the team that works through the cells of one replica on host backends (0: the
  // backend's concurrency / replicas, at least 1; CUDA teams are a warp). Not part of the
  // trajectory: cells of one colour are independent.
  int team_size = 0;

  // Every this many steps, recompute all energies and fail if the cached ones drifted by more
  // than energy_tolerance (relative to max(|E|, 1)). 0 disables the periodic check.
  int energy_check_interval = 1000;
  Real energy_tolerance = 1e-9;
  // At each energy check also run the topology validator (rings, orientation, Euler
  // characteristic, degree and tether bounds) on every replica; a broken mesh stops the run.
  bool validate_mesh_on_check = true;
};

}  // namespace memtube
