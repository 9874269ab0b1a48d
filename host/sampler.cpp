#include "memtube/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "kernels/box_move.hpp"
#include "kernels/bump_move.hpp"
#include "kernels/mc_sweeps.hpp"
#include "kernels/test_area.hpp"
#include "kernels/undulation_move.hpp"
#include "memtube/backends.hpp"
#include "memtube/geometry.hpp"
#include "memtube/topology_validator.hpp"

namespace memtube {

double MoveStatistics::acceptance(int replica, MoveCounter attempts) const {
  const auto tried = count(replica, attempts);
  return tried > 0 ? static_cast<double>(count(replica, static_cast<MoveCounter>(attempts + 1))) / tried
                   : 0.0;
}

namespace {

void check_settings(const SamplerSettings& s) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("sampler settings: " + what); };
  if (!(s.vertex_step > 0)) fail("vertex_step must be > 0");
  if (s.max_degree > kMaxDegree || s.max_degree < 4) {
    fail("max_degree must be in [4, " + std::to_string(kMaxDegree) + "], got " +
         std::to_string(s.max_degree));
  }
  if (s.min_degree < 3 || s.min_degree >= s.max_degree) fail("min_degree must be in [3, max_degree)");
  if (!(s.min_tether_squared > 0 && s.max_tether_squared > s.min_tether_squared)) fail("tether bounds");
  if (s.vertex_moves_per_vertex < 0 || s.link_flips_per_vertex < 0 || s.protein_exchanges_per_vertex < 0 ||
      s.host_moves_per_protein < 0 || s.test_field_teleports < 0) {
    fail("attempt counts must be >= 0");
  }
  if (!(s.min_cell_width > 0)) fail("min_cell_width must be > 0");
  if (s.bead_bucket_capacity < 1 || s.bead_bucket_capacity > kMaxBeadBucketCapacity)
    fail("bead_bucket_capacity must be in [1, " + std::to_string(kMaxBeadBucketCapacity) + "]");
  if (s.max_cells_per_axis != kAutoCells && (s.max_cells_per_axis < 0 || s.max_cells_per_axis % 2 != 0))
    fail("max_cells_per_axis must be kAutoCells, 0 or even");
  if (!(s.auto_cell_width > 0)) fail("auto_cell_width must be > 0");
  if (s.team_size < 0) fail("team_size must be >= 0");
  if (s.undulation_moves < 0) fail("undulation_moves must be >= 0");
  if (s.undulation_max_mode < 1) fail("undulation_max_mode must be >= 1");
  if (!(s.undulation_amplitude > 0)) fail("undulation_amplitude must be > 0");
  if (s.bump_moves < 0) fail("bump_moves must be >= 0");
  if (!(s.bump_radius > 0)) fail("bump_radius must be > 0");
  if (!(s.bump_amplitude > 0)) fail("bump_amplitude must be > 0");
  if (s.box_moves < 0) fail("box_moves must be >= 0");
  if (!(s.box_log_area_step > 0 && s.box_log_area_step <= kMaxBoxLogAreaStep))
    fail("box_log_area_step must be in (0, " + std::to_string(kMaxBoxLogAreaStep) + "]");
}

TopologyRules mesh_rules(const SamplerSettings& s) {
  TopologyRules rules;
  rules.max_degree = s.max_degree;
  rules.check_tethers = true;
  rules.min_tether_sq = s.min_tether_squared;
  rules.max_tether_sq = s.max_tether_squared;
  return rules;
}

// Empty if the mesh of the replica is valid, else what is wrong.
template <class ExecutionSpace>
std::string mesh_problems(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch, int replica,
                          const SamplerSettings& settings) {
  const TopologyReport report = validate_topology(download_mesh(exec, batch, replica), mesh_rules(settings));
  return report.ok() ? std::string() : report.summary();
}

}  // namespace

// The views the moves work in, sized by the decomposition (state_.max_cells, max_buckets,
// max_field_columns, visited_lists).
template <class ExecutionSpace>
void Sampler<ExecutionSpace>::allocate_work_views() {
  const int R = batch_.replica_count, N = batch_.vertex_count;
  using S = SamplerState<ExecutionSpace>;
  state_.vertex_step = typename S::template View<Real*>("memtube::vertex_step", R);
  Kokkos::deep_copy(exec_, state_.vertex_step, settings_.vertex_step);
  state_.grid_shift = typename S::template View<Real* [2]>("memtube::grid_shift", R);
  state_.colour_order = typename S::template View<int* [4]>("memtube::colour_order", R);
  state_.vertex_cell = typename S::template View<int**>("memtube::vertex_cell", R, N);
  state_.cell_offsets = typename S::template View<int**>("memtube::cell_offsets", R, state_.max_cells + 1);
  state_.cell_members = typename S::template View<int**>("memtube::cell_members", R, N);
  state_.next_cell = typename S::template View<int*>("memtube::next_cell", R);
  state_.bucket_size = typename S::template View<int**>("memtube::bucket_size", R, state_.max_buckets);
  state_.bucket_members =
      typename S::template View<int***>("memtube::bucket_members", R, state_.max_buckets, S::bucket_capacity);
  state_.vertex_bucket = typename S::template View<int**>("memtube::vertex_bucket", R, N);
  state_.grid_error = typename S::template View<int*>("memtube::grid_error", R);
  state_.bucket_limit = settings_.bead_bucket_capacity;
  state_.column_offsets =
      typename S::template View<int**>("memtube::column_offsets", R, state_.max_field_columns + 1);
  state_.column_members = typename S::template View<int**>("memtube::column_members", R, N);
  state_.host_offsets =
      typename S::template View<int**>("memtube::host_offsets", R, state_.max_field_columns + 1);
  state_.host_members =
      typename S::template View<int**>("memtube::host_members", R, std::max(batch_.max_proteins, 1));
  state_.colour_slack = typename S::template View<Real*>("memtube::colour_slack", R);
  state_.host_drift =
      typename S::template View<Real**>("memtube::host_drift", R, std::max(batch_.max_proteins, 1));
  state_.trial_contribution = typename S::template View<Real**>("memtube::trial_contribution", R,
                                                                batch_.cached_field_contributions ? N : 0);
  state_.visited_vertices =
      typename S::template View<int**>("memtube::visited_vertices", R * state_.visited_lists, N);
  state_.trial_field = typename S::template View<Real**>("memtube::trial_field", R, N);
  state_.trial_energy = typename S::template View<Real**>("memtube::trial_energy", R, N);
  state_.move_counts =
      typename S::template View<std::int64_t**>("memtube::move_counts", R, move_counter_count);
  state_.cached_energy_sum = typename S::template View<Real*>("memtube::cached_energy_sum", R);
  state_.height_change = typename S::template View<Real**>(
      "memtube::height_change", R, settings_.undulation_moves > 0 || settings_.bump_moves > 0 ? N : 0);
  state_.height_move_outcome = typename S::template View<Real* [2]>("memtube::height_move_outcome", R);
  state_.box_step = typename S::template View<Real*>("memtube::box_step", R);
  Kokkos::deep_copy(exec_, state_.box_step, settings_.box_log_area_step);
  state_.box_outcome = typename S::template View<Real* [2]>("memtube::box_outcome", R);
}

template <class ExecutionSpace>
Sampler<ExecutionSpace>::Sampler(const ExecutionSpace& exec, ReplicaBatch<ExecutionSpace> batch,
                                 const SamplerSettings& settings)
    : exec_(exec), batch_(std::move(batch)), settings_(settings) {
  check_settings(settings_);
  const int R = batch_.replica_count, N = batch_.vertex_count;
  const auto box_length = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch_.box_length);
  const auto reference_box = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch_.reference_box);
  const auto box_periodic = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch_.box_periodic);
  const auto field_cutoff = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch_.field_cutoff);
  const auto link_length = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch_.link_length);
  using S = SamplerState<ExecutionSpace>;
  // With box moves the box may shrink to its floor: the decomposition is sized for that side.
  state_.box_floor = typename S::template View<Real* [2]>("memtube::box_floor", R);
  auto box_floor = Kokkos::create_mirror_view(Kokkos::HostSpace(), state_.box_floor);
  for (int r = 0; r < R; ++r)
    for (int axis = 0; axis < 2; ++axis)
      box_floor(r, axis) = settings_.box_moves > 0
                               ? reference_box(r, axis) / std::max(Real(1), link_length(r))
                               : box_length(r, axis);
  Kokkos::deep_copy(exec_, state_.box_floor, box_floor);
  state_.cells_per_axis = typename S::template View<int* [2]>("memtube::cells_per_axis", R);
  state_.buckets_per_axis = typename S::template View<int* [2]>("memtube::buckets_per_axis", R);
  auto cells = Kokkos::create_mirror_view(Kokkos::HostSpace(), state_.cells_per_axis);
  auto buckets = Kokkos::create_mirror_view(Kokkos::HostSpace(), state_.buckets_per_axis);
  state_.field_columns_per_axis = typename S::template View<int* [2]>("memtube::field_columns_per_axis", R);
  auto columns = Kokkos::create_mirror_view(Kokkos::HostSpace(), state_.field_columns_per_axis);
  const Real bead_width = std::sqrt(settings_.bead_diameter_squared);
  state_.protein_checkerboard = typename S::template View<int*>("memtube::protein_checkerboard", R);
  auto protein_checkerboard = Kokkos::create_mirror_view(Kokkos::HostSpace(), state_.protein_checkerboard);
  const auto protein_count = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch_.protein_count);
  for (int r = 0; r < R; ++r) {
    if (!box_periodic(r, 0) || !box_periodic(r, 1)) {
      throw std::invalid_argument("replica " + std::to_string(settings_.first_replica + r) +
                                  ": the sampler runs periodic planar membranes (both axes periodic)");
    }
    const std::string problems = mesh_problems(exec_, batch_, r, settings_);
    if (!problems.empty()) {
      throw std::invalid_argument("replica " + std::to_string(settings_.first_replica + r) +
                                  " does not start from a valid mesh: " + problems);
    }
    // Field moves in same-colour cells are independent when a cell is wider than two field
    // ranges plus the reach of a move; the automatic decomposition widens its cells to that where
    // two cells per axis still fit (else the protein phase stays serial).
    const bool cut_fields = protein_count(r) > 0 && field_cutoff(r) > 0;
    const Real field_cell_width = 2 * field_cutoff(r) + settings_.min_cell_width;
    const bool automatic = settings_.max_cells_per_axis == kAutoCells;
    const bool widen = automatic && cut_fields &&
                       checkerboard_cells(box_floor(r, 0), true, field_cell_width) >= 2 &&
                       checkerboard_cells(box_floor(r, 1), true, field_cell_width) >= 2;
    protein_checkerboard(r) = cut_fields ? 1 : 0;
    for (int axis = 0; axis < 2; ++axis) {
      const Real length = box_floor(r, axis);
      const int fitting = checkerboard_cells(length, true, settings_.min_cell_width);
      cells(r, axis) = fitting;
      if (settings_.max_cells_per_axis > 0) cells(r, axis) = std::min(fitting, settings_.max_cells_per_axis);
      if (automatic) {  // cells auto_cell_width wide, but two where two fit (small membranes)
        cells(r, axis) = std::max(
            checkerboard_cells(length, true, std::max(settings_.min_cell_width, settings_.auto_cell_width)),
            std::min(2, fitting));
        if (widen)
          cells(r, axis) = std::min(cells(r, axis), checkerboard_cells(length, true, field_cell_width));
      }
      if (cells(r, axis) < 2 || length / cells(r, axis) < field_cell_width) protein_checkerboard(r) = 0;
      buckets(r, axis) =
          std::max(1, static_cast<int>(std::floor(box_floor(r, axis) / (kBucketWidthFactor * bead_width))));
      columns(r, axis) = field_columns_per_axis(box_floor(r, axis), field_cutoff(r));
    }
    state_.max_field_columns = std::max(state_.max_field_columns, columns(r, 0) * columns(r, 1));
    state_.max_cells = std::max(state_.max_cells, cells(r, 0) * cells(r, 1));
    state_.max_buckets = std::max(state_.max_buckets, buckets(r, 0) * buckets(r, 1) * S::z_buckets);
  }
  Kokkos::deep_copy(exec_, state_.cells_per_axis, cells);
  Kokkos::deep_copy(exec_, state_.protein_checkerboard, protein_checkerboard);
  for (int r = 0; r < R; ++r)
    if (protein_checkerboard(r)) state_.visited_lists = replica_team_threads(exec_, R, settings_.team_size);
  state_.protein_cell_offsets =
      typename S::template View<int**>("memtube::protein_cell_offsets", R, state_.max_cells + 1);
  state_.protein_cell_members =
      typename S::template View<int**>("memtube::protein_cell_members", R, std::max(batch_.max_proteins, 1));
  Kokkos::deep_copy(exec_, state_.buckets_per_axis, buckets);
  Kokkos::deep_copy(exec_, state_.field_columns_per_axis, columns);

  allocate_work_views();
  compute_geometry(exec_, batch_);
  exec_.fence("memtube::Sampler");
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::build_cell_and_bucket_lists() {
  Kokkos::parallel_for("memtube::cell_lists",
                       replica_team_policy(exec_, batch_.replica_count, settings_.team_size),
                       CellLists<ReplicaBatch<ExecutionSpace>, SamplerState<ExecutionSpace>>{
                           batch_, state_, settings_.seed, step_});
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::vertex_phase() {
  if (settings_.vertex_moves_per_vertex <= 0) return;
  Kokkos::parallel_for("memtube::vertex_sweep",
                       replica_team_policy(exec_, batch_.replica_count, settings_.team_size),
                       VertexSweep<ReplicaBatch<ExecutionSpace>, SamplerState<ExecutionSpace>>{
                           batch_, state_, MoveConstraints::from(settings_), settings_.seed, step_,
                           settings_.vertex_moves_per_vertex});
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::flip_phase() {
  if (settings_.link_flips_per_vertex <= 0) return;
  Kokkos::parallel_for("memtube::flip_sweep",
                       replica_team_policy(exec_, batch_.replica_count, settings_.team_size),
                       FlipSweep<ReplicaBatch<ExecutionSpace>, SamplerState<ExecutionSpace>>{
                           batch_, state_, MoveConstraints::from(settings_), settings_.seed, step_,
                           settings_.link_flips_per_vertex});
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::protein_phase() {
  if (batch_.max_proteins == 0) return;
  Kokkos::parallel_for("memtube::protein_sweep",
                       replica_team_policy(exec_, batch_.replica_count, settings_.team_size),
                       ProteinSweep<ReplicaBatch<ExecutionSpace>, SamplerState<ExecutionSpace>>{
                           batch_, state_, MoveConstraints::from(settings_), settings_.seed, step_,
                           settings_.host_moves_per_protein, settings_.protein_exchanges_per_vertex,
                           settings_.test_field_teleports});
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::run(std::int64_t steps) {
  for (std::int64_t s = 0; s < steps; ++s) {
    box_phase<true>();
    undulation_phase();
    bump_phase();
    build_cell_and_bucket_lists();
    vertex_phase();
    flip_phase();
    protein_phase();
    ++step_;
    if (settings_.energy_check_interval > 0 && step_ % settings_.energy_check_interval == 0) {
      const double drift = check_energy();
      if (!(drift <= settings_.energy_tolerance)) {
        std::ostringstream message;
        message << "energy check failed at step " << step_ << ": relative drift " << drift << " > "
                << settings_.energy_tolerance;
        throw std::runtime_error(message.str());
      }
    }
  }
  exec_.fence("memtube::Sampler::run");
  // The energy checks look at the bead grid; without them every run() does (a host sync each).
  if (settings_.energy_check_interval <= 0) check_bead_grid();
}

template <class ExecutionSpace>
std::vector<double> Sampler<ExecutionSpace>::test_area_energies(Real epsilon) {
  if (!(epsilon > 0 && epsilon <= kMaxTestAreaEpsilon))
    throw std::invalid_argument("test-area epsilon must be in (0, " + std::to_string(kMaxTestAreaEpsilon) +
                                "]");
  const int R = batch_.replica_count;
  // Bead buckets as they are now (also before the first step); the next step rebuilds the same.
  build_cell_and_bucket_lists();
  using S = SamplerState<ExecutionSpace>;
  typename S::template View<Real* [2]> changes("memtube::test_area_changes", R);
  Kokkos::parallel_for("memtube::test_area", replica_team_policy(exec_, R, settings_.team_size),
                       TestAreaEnergies<ReplicaBatch<ExecutionSpace>, S, decltype(changes)>{
                           batch_, state_, MoveConstraints::from(settings_), epsilon, changes});
  const auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), changes);
  std::vector<double> out(2 * static_cast<std::size_t>(R));
  for (int r = 0; r < R; ++r)
    for (int k = 0; k < 2; ++k) out[2 * r + k] = host(r, k);
  return out;
}

// A collective height move's proposal evaluated, not applied, on every replica: the move kernel
// made by `make(state, given)` with the height scratch sized for this call where the run has no
// such moves.
template <class ExecutionSpace>
template <class Proposal, class MakeMove>
std::vector<TrialResult> Sampler<ExecutionSpace>::evaluate_height_move(const Proposal& proposal,
                                                                       const std::string& label,
                                                                       const MakeMove& make) {
  const int R = batch_.replica_count;
  build_cell_and_bucket_lists();
  using S = SamplerState<ExecutionSpace>;
  S state = state_;
  if (state.height_change.extent(1) == 0)
    state.height_change = typename S::template View<Real**>("memtube::height_change", R, batch_.vertex_count);
  Kokkos::View<Proposal*, typename S::memory_space> given("memtube::height_move_proposals", R);
  const auto host_given = Kokkos::create_mirror_view(given);
  for (int r = 0; r < R; ++r) host_given(r) = proposal;
  Kokkos::deep_copy(exec_, given, host_given);
  Kokkos::parallel_for(label, replica_team_policy(exec_, R, settings_.team_size), make(state, given));
  const auto outcome = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.height_move_outcome);
  std::vector<TrialResult> results(R);
  for (int r = 0; r < R; ++r) results[r] = TrialResult{outcome(r, 0) != 0, outcome(r, 1)};
  return results;
}

template <class ExecutionSpace>
std::vector<TrialResult> Sampler<ExecutionSpace>::evaluate_undulation(int m, int n, Real phase,
                                                                      Real amplitude) {
  using S = SamplerState<ExecutionSpace>;
  return evaluate_height_move(
      UndulationProposal{m, n, phase, amplitude}, "memtube::undulation_trial",
      [&](const S& state, const auto& given) {
        return UndulationMove<ReplicaBatch<ExecutionSpace>, S>{
            batch_, state, MoveConstraints::from(settings_), settings_.seed,
            step_,  0,     settings_.undulation_max_mode,    settings_.undulation_amplitude,
            false,  given, state.height_move_outcome};
      });
}

template <class ExecutionSpace>
std::vector<TrialResult> Sampler<ExecutionSpace>::evaluate_bump(int centre, Real amplitude) {
  if (centre < 0 || centre >= batch_.vertex_count)
    throw std::invalid_argument("evaluate_bump: centre " + std::to_string(centre) + " is not a vertex");
  using S = SamplerState<ExecutionSpace>;
  return evaluate_height_move(
      BumpProposal{centre, amplitude}, "memtube::bump_trial", [&](const S& state, const auto& given) {
        return BumpMove<ReplicaBatch<ExecutionSpace>, S>{batch_,
                                                         state,
                                                         MoveConstraints::from(settings_),
                                                         settings_.seed,
                                                         step_,
                                                         0,
                                                         settings_.bump_radius,
                                                         settings_.bump_amplitude,
                                                         false,
                                                         given,
                                                         state.height_move_outcome};
      });
}

// `count` collective height moves, the kernel of each made by `make(attempt)`: before each the
// bead grid of the current heights (a move changes them), after it the caches of the replicas
// that accepted.
template <class ExecutionSpace>
template <class MakeMove>
void Sampler<ExecutionSpace>::run_height_moves(int count, const char* label, const char* geometry_label,
                                               const MakeMove& make) {
  for (int attempt = 0; attempt < count; ++attempt) {
    build_cell_and_bucket_lists();
    Kokkos::parallel_for(label, replica_team_policy(exec_, batch_.replica_count, settings_.team_size),
                         make(attempt));
    using Refresh =
        AcceptedReplicaGeometry<ReplicaBatch<ExecutionSpace>, decltype(state_.height_move_outcome)>;
    Kokkos::parallel_for(
        geometry_label, replica_team_policy(exec_, batch_.replica_count, settings_.team_size),
        Refresh{GeometrySweep<ReplicaBatch<ExecutionSpace>>{batch_}, state_.height_move_outcome});
  }
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::undulation_phase() {
  using S = SamplerState<ExecutionSpace>;
  const Kokkos::View<UndulationProposal*, typename S::memory_space> none;
  run_height_moves(settings_.undulation_moves, "memtube::undulation_move", "memtube::undulation_geometry",
                   [&](int attempt) {
                     return UndulationMove<ReplicaBatch<ExecutionSpace>, S>{
                         batch_, state_,  MoveConstraints::from(settings_), settings_.seed,
                         step_,  attempt, settings_.undulation_max_mode,    settings_.undulation_amplitude,
                         true,   none,    state_.height_move_outcome};
                   });
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::bump_phase() {
  using S = SamplerState<ExecutionSpace>;
  const Kokkos::View<BumpProposal*, typename S::memory_space> none;
  run_height_moves(settings_.bump_moves, "memtube::bump_move", "memtube::bump_geometry", [&](int attempt) {
    return BumpMove<ReplicaBatch<ExecutionSpace>, S>{batch_,
                                                     state_,
                                                     MoveConstraints::from(settings_),
                                                     settings_.seed,
                                                     step_,
                                                     attempt,
                                                     settings_.bump_radius,
                                                     settings_.bump_amplitude,
                                                     true,
                                                     none,
                                                     state_.height_move_outcome};
  });
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::run_box_moves_without_jacobian(std::int64_t steps) {
  for (std::int64_t s = 0; s < steps; ++s, ++step_) box_phase<false>();
  exec_.fence("memtube::Sampler::run_box_moves_without_jacobian");
}

template <class ExecutionSpace>
template <bool kJacobian>
void Sampler<ExecutionSpace>::box_phase() {
  if (settings_.box_moves <= 0) return;
  using S = SamplerState<ExecutionSpace>;
  for (int attempt = 0; attempt < settings_.box_moves; ++attempt) {
    // The bead grid and host index of the current box, then the caches of the scaled replicas.
    build_cell_and_bucket_lists();
    Kokkos::parallel_for(
        "memtube::box_move", replica_team_policy(exec_, batch_.replica_count, settings_.team_size),
        BoxMove<ReplicaBatch<ExecutionSpace>, S, kJacobian>{batch_, state_, MoveConstraints::from(settings_),
                                                            settings_.seed, step_, attempt});
    using Refresh = AcceptedReplicaGeometry<ReplicaBatch<ExecutionSpace>, decltype(state_.box_outcome)>;
    Kokkos::parallel_for("memtube::box_geometry",
                         replica_team_policy(exec_, batch_.replica_count, settings_.team_size),
                         Refresh{GeometrySweep<ReplicaBatch<ExecutionSpace>>{batch_}, state_.box_outcome});
  }
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::check_bead_grid() const {
  const auto errors = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.grid_error);
  const std::string capacity = std::to_string(state_.bucket_limit);
  for (int r = 0; r < batch_.replica_count; ++r) {
    const std::string where = "replica " + std::to_string(settings_.first_replica + r) + " (by step " +
                              std::to_string(step_) + "): ";
    if (errors(r) == grid_build_overflow)
      throw std::runtime_error(where + "more than " + capacity + " beads in one bead-grid bucket");
    if (errors(r) == grid_move_into_full_bucket)
      throw std::runtime_error(where + "a vertex move into a full bead-grid bucket (" + capacity +
                               " beads) would have been rejected while its reverse is allowed, which "
                               "breaks detailed balance; the run stops");
  }
}

template <class ExecutionSpace>
double Sampler<ExecutionSpace>::check_energy() {
  check_bead_grid();
  if (settings_.validate_mesh_on_check) {
    for (int r = 0; r < batch_.replica_count; ++r) {
      const std::string problems = mesh_problems(exec_, batch_, r, settings_);
      if (!problems.empty()) {
        throw std::runtime_error("replica " + std::to_string(settings_.first_replica + r) +
                                 ": invalid mesh at step " + std::to_string(step_) + ": " + problems);
      }
    }
  }
  sum_replica_energies(exec_, batch_);
  Kokkos::deep_copy(exec_, state_.cached_energy_sum, batch_.total_energy);
  compute_geometry(exec_, batch_);
  const auto cached = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.cached_energy_sum);
  const auto full = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), batch_.total_energy);
  double worst = 0;
  for (int r = 0; r < batch_.replica_count; ++r) {
    if (!std::isfinite(full(r)) || !std::isfinite(cached(r))) {
      throw std::runtime_error("replica " + std::to_string(settings_.first_replica + r) +
                               ": energy is not finite at step " + std::to_string(step_));
    }
    worst = std::max(worst, std::abs(cached(r) - full(r)) / std::max(std::abs(full(r)), 1.0));
  }
  return worst;
}

template <class ExecutionSpace>
std::vector<TrialResult> Sampler<ExecutionSpace>::evaluate_trial_moves(const std::vector<TrialMove>& moves) {
  using IntView = Kokkos::View<int**, Kokkos::LayoutRight, typename ExecutionSpace::memory_space>;
  using RealView = Kokkos::View<Real**, Kokkos::LayoutRight, typename ExecutionSpace::memory_space>;
  const int count = static_cast<int>(moves.size());
  IntView encoded("memtube::trial_moves", count, 5);
  RealView positions("memtube::trial_positions", count, 3), results("memtube::trial_results", count, 2);
  auto encoded_host = Kokkos::create_mirror_view(Kokkos::HostSpace(), encoded);
  auto positions_host = Kokkos::create_mirror_view(Kokkos::HostSpace(), positions);
  for (int m = 0; m < count; ++m) {
    const TrialMove& move = moves[m];
    if (move.replica < 0 || move.replica >= batch_.replica_count || move.vertex < 0 ||
        move.vertex >= batch_.vertex_count) {
      throw std::out_of_range("trial move " + std::to_string(m) + " names a replica or vertex out of range");
    }
    if (move.kind == TrialMove::field_move && (move.target < 0 || move.target >= batch_.vertex_count)) {
      throw std::out_of_range("trial move " + std::to_string(m) + ": target out of range");
    }
    encoded_host(m, 0) = static_cast<int>(move.kind);
    encoded_host(m, 1) = move.replica;
    encoded_host(m, 2) = move.vertex;
    encoded_host(m, 3) = std::clamp(move.slot, 0, kMaxDegree - 1);
    encoded_host(m, 4) = move.target;
    for (int a = 0; a < 3; ++a) positions_host(m, a) = move.position[a];
  }
  Kokkos::deep_copy(exec_, encoded, encoded_host);
  Kokkos::deep_copy(exec_, positions, positions_host);
  build_cell_and_bucket_lists();
  Kokkos::parallel_for(
      "memtube::trial_moves", Kokkos::RangePolicy<ExecutionSpace>(exec_, 0, 1),
      TrialMoveEvaluation<ReplicaBatch<ExecutionSpace>, SamplerState<ExecutionSpace>, IntView, RealView>{
          batch_, state_, MoveConstraints::from(settings_), encoded, positions, results});
  const auto results_host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), results);
  std::vector<TrialResult> out(count);
  for (int m = 0; m < count; ++m) out[m] = {results_host(m, 0) != 0, results_host(m, 1)};
  return out;
}

template <class ExecutionSpace>
std::size_t Sampler<ExecutionSpace>::memory_bytes() const {
  std::size_t total = 0;
  auto add = [&total](const auto&... views) {
    ((total += views.span() * sizeof(typename std::decay_t<decltype(views)>::value_type)), ...);
  };
  const auto& b = batch_;
  add(b.positions, b.neighbors, b.degree, b.protein_vertex, b.protein_count, b.vertex_protein,
      b.protein_strength, b.test_field, b.replica_id, b.kappa, b.sigma_bare, b.c0, b.epsilon2, b.field_cutoff,
      b.link_length, b.box_length, b.reference_box, b.box_periodic, b.vertex_area, b.vertex_normal,
      b.principal_curvatures, b.mean_curvature, b.spontaneous_curvature, b.field_contributions,
      b.vertex_energy, b.total_energy, b.frame_tension);
  const auto& s = state_;
  add(s.vertex_step, s.cells_per_axis, s.grid_shift, s.colour_order, s.vertex_cell, s.cell_offsets,
      s.cell_members, s.next_cell, s.buckets_per_axis, s.bucket_size, s.bucket_members, s.vertex_bucket,
      s.grid_error, s.field_columns_per_axis, s.column_offsets, s.column_members, s.host_offsets,
      s.host_members, s.host_drift, s.colour_slack, s.protein_checkerboard, s.protein_cell_offsets,
      s.protein_cell_members, s.trial_field, s.trial_energy, s.trial_contribution, s.visited_vertices,
      s.move_counts, s.cached_energy_sum, s.height_change, s.height_move_outcome, s.box_step, s.box_floor,
      s.box_outcome);
  return total;
}

template <class ExecutionSpace>
std::vector<typename Sampler<ExecutionSpace>::Decomposition> Sampler<ExecutionSpace>::decomposition() const {
  const auto cells = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.cells_per_axis);
  const auto fields = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.protein_checkerboard);
  std::vector<Decomposition> out(batch_.replica_count);
  for (int r = 0; r < batch_.replica_count; ++r) out[r] = {cells(r, 0), cells(r, 1), fields(r)};
  return out;
}

template <class ExecutionSpace>
int Sampler<ExecutionSpace>::team_threads() const {
  return replica_team_threads(exec_, batch_.replica_count, settings_.team_size);
}

template <class ExecutionSpace>
MoveStatistics Sampler<ExecutionSpace>::statistics() const {
  const auto counts = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.move_counts);
  MoveStatistics s;
  s.counts.assign(counts.data(), counts.data() + counts.size());
  return s;
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::reset_statistics() {
  Kokkos::deep_copy(exec_, state_.move_counts, 0);
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::restore_statistics(const MoveStatistics& statistics) {
  auto counts = Kokkos::create_mirror_view(Kokkos::HostSpace(), state_.move_counts);
  if (statistics.counts.size() != counts.size())
    throw std::invalid_argument("restore_statistics: expected R x move_counter_count counters");
  for (std::size_t i = 0; i < counts.size(); ++i) counts.data()[i] = statistics.counts[i];
  Kokkos::deep_copy(exec_, state_.move_counts, counts);
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::set_vertex_steps(const std::vector<Real>& steps) {
  auto deltas = Kokkos::create_mirror_view(Kokkos::HostSpace(), state_.vertex_step);
  if (steps.size() != deltas.size()) throw std::invalid_argument("set_vertex_steps: one delta per replica");
  for (std::size_t r = 0; r < steps.size(); ++r) {
    if (!(steps[r] > 0 && steps[r] <= 0.5))
      throw std::invalid_argument("set_vertex_steps: delta outside (0, 0.5]");
    deltas(r) = steps[r];
  }
  Kokkos::deep_copy(exec_, state_.vertex_step, deltas);
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::set_box_steps(const std::vector<Real>& steps) {
  auto host = Kokkos::create_mirror_view(Kokkos::HostSpace(), state_.box_step);
  if (steps.size() != host.size()) throw std::invalid_argument("set_box_steps: one step per replica");
  for (std::size_t r = 0; r < steps.size(); ++r) {
    if (!(steps[r] >= kMinBoxLogAreaStep && steps[r] <= kMaxBoxLogAreaStep))
      throw std::invalid_argument("set_box_steps: step outside [1e-6, " + std::to_string(kMaxBoxLogAreaStep) +
                                  "]");
    host(r) = steps[r];
  }
  Kokkos::deep_copy(exec_, state_.box_step, host);
}

template <class ExecutionSpace>
std::vector<Real> Sampler<ExecutionSpace>::box_steps() const {
  const auto steps = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.box_step);
  return std::vector<Real>(steps.data(), steps.data() + steps.size());
}

template <class ExecutionSpace>
std::vector<Real> Sampler<ExecutionSpace>::vertex_steps() const {
  const auto steps = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.vertex_step);
  return std::vector<Real>(steps.data(), steps.data() + steps.size());
}

template <class ExecutionSpace>
void Sampler<ExecutionSpace>::tune_vertex_step(std::int64_t steps, double low, double high) {
  constexpr std::int64_t window = 100;
  auto deltas = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state_.vertex_step);
  for (std::int64_t done = 0; done < steps; done += window) {
    const MoveStatistics before = statistics();
    run(std::min(window, steps - done));
    const MoveStatistics after = statistics();
    for (int r = 0; r < batch_.replica_count; ++r) {
      const auto tried = after.count(r, vertex_attempts) - before.count(r, vertex_attempts);
      const auto taken = after.count(r, vertex_accepts) - before.count(r, vertex_accepts);
      if (tried == 0) continue;
      const double acceptance = static_cast<double>(taken) / tried;
      deltas(r) = tuned_vertex_step(deltas(r), acceptance, low, high);
    }
    Kokkos::deep_copy(exec_, state_.vertex_step, deltas);
  }
}

#define MEMTUBE_INSTANTIATE_SAMPLER(SPACE) template class Sampler<SPACE>;
MEMTUBE_INSTANTIATE(MEMTUBE_INSTANTIATE_SAMPLER)

}  // namespace memtube
