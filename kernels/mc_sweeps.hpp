#pragma once
// The kernels of one MC step, one team per replica (league = replicas):
//   CellLists   random grid origin and colour order, checkerboard cell lists, bead buckets
//   VertexSweep the four colours in turn; cells of a colour in parallel, moves in a cell serial
//   FlipSweep   same decomposition for link flips
//   ProteinSweep host-vertex moves and Kawasaki exchanges, serial per replica
#include "checkerboard.hpp"
#include "counting_sort.hpp"
#include "exchange_memo.hpp"
#include "link_flip.hpp"
#include "metropolis.hpp"
#include "protein_moves.hpp"
#include "random.hpp"

namespace memtube {

template <class Batch, class State>
KOKKOS_INLINE_FUNCTION CheckerboardGrid checkerboard_of(const Batch& batch, const State& state, int replica) {
  const int cx = state.cells_per_axis(replica, 0), cy = state.cells_per_axis(replica, 1);
  const Real lx = batch.box_length(replica, 0), ly = batch.box_length(replica, 1);
  return {cx, cy, lx / cx, ly / cy, state.grid_shift(replica, 0), state.grid_shift(replica, 1), lx, ly};
}

// Cells of one colour: (i, j) with i = 2 a + (colour % 2), j = 2 b + colour / 2.
KOKKOS_INLINE_FUNCTION int cells_in_colour(const CheckerboardGrid& grid, int colour) {
  const int px = colour % 2, py = colour / 2;
  const int nx = grid.cells_x == 1 ? (px == 0 ? 1 : 0) : grid.cells_x / 2;
  const int ny = grid.cells_y == 1 ? (py == 0 ? 1 : 0) : grid.cells_y / 2;
  return nx * ny;
}
KOKKOS_INLINE_FUNCTION int cell_in_colour(const CheckerboardGrid& grid, int colour, int index) {
  const int px = colour % 2, py = colour / 2;
  const int nx = grid.cells_x == 1 ? 1 : grid.cells_x / 2;
  const int i = grid.cells_x == 1 ? 0 : 2 * (index % nx) + px;
  const int j = grid.cells_y == 1 ? 0 : 2 * (index / nx) + py;
  return i + grid.cells_x * j;
}

// sweep(cell) for the cells of each colour in the step's colour order, colour after colour. A
// team of several threads takes the cells of a colour one at a time from a shared counter (the
// work per cell varies with the fields in it; cells of a colour are independent and keyed by
// their index, so who takes which never changes the trajectory). before_colour() runs once
// (one thread) before each colour.
struct NothingBeforeColour {
  KOKKOS_INLINE_FUNCTION void operator()() const {}
};

template <class Member, class State, class Sweep, class BeforeColour = NothingBeforeColour>
KOKKOS_INLINE_FUNCTION void for_each_colour_cell(const Member& member, const State& state, int r,
                                                 const CheckerboardGrid& grid, const Sweep& sweep,
                                                 const BeforeColour& before_colour = {}) {
  for (int phase = 0; phase < 4; ++phase) {
    const int colour = state.colour_order(r, phase);
    const int cells = cells_in_colour(grid, colour);
    if (member.team_size() == 1) {
      before_colour();
      for (int index = 0; index < cells; ++index) sweep(cell_in_colour(grid, colour, index));
      continue;
    }
    Kokkos::single(Kokkos::PerTeam(member), [&]() {
      before_colour();
      state.next_cell(r) = 0;
    });
    member.team_barrier();
    for (int index = Kokkos::atomic_fetch_add(&state.next_cell(r), 1); index < cells;
         index = Kokkos::atomic_fetch_add(&state.next_cell(r), 1))
      sweep(cell_in_colour(grid, colour, index));
    member.team_barrier();
  }
}

template <class Batch>
KOKKOS_INLINE_FUNCTION RandomStream random_stream(const Batch& batch, std::uint64_t seed, int replica,
                                                  std::int64_t step) {
  return {seed, batch.replica_id(replica), static_cast<std::uint32_t>(step)};
}

template <class Batch, class State>
struct CellLists {
  Batch batch;
  State state;
  std::uint64_t seed;
  std::int64_t step;

  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member& member) const {
    const int r = member.league_rank();
    Kokkos::single(Kokkos::PerTeam(member), [&]() { build(r); });
  }

  KOKKOS_INLINE_FUNCTION void build(int r) const {
    const RandomStream random = random_stream(batch, seed, r, step);
    const auto bits = random.words(RandomPhase::checkerboard, 0, 0, 0);
    const int cx = state.cells_per_axis(r, 0), cy = state.cells_per_axis(r, 1);
    state.grid_shift(r, 0) = uniform_open(bits[0]) * batch.box_length(r, 0) / cx;
    state.grid_shift(r, 1) = uniform_open(bits[1]) * batch.box_length(r, 1) / cy;
    // Random colour order (Fisher-Yates): one random word per swap.
    const auto more_bits = random.words(RandomPhase::checkerboard, 0, 1, 0);
    const std::uint32_t swap_bits[3] = {bits[2], bits[3], more_bits[0]};
    int order[4] = {0, 1, 2, 3};
    for (int i = 3; i > 0; --i) {
      const int j = uniform_index(swap_bits[3 - i], i + 1);
      const int swap = order[i];
      order[i] = order[j];
      order[j] = swap;
    }
    for (int i = 0; i < 4; ++i) state.colour_order(r, i) = order[i];

    const CheckerboardGrid grid = checkerboard_of(batch, state, r);
    const int cells = grid.cell_count();
    const int n = batch.vertex_count;
    for (int v = 0; v < n; ++v)
      state.vertex_cell(r, v) = grid.cell_of(batch.positions(r, v, 0), batch.positions(r, v, 1));
    group_vertices(state.cell_offsets, state.cell_members, r, n, cells,
                   [&](int v) { return state.vertex_cell(r, v); });

    // Hosts stay put until the protein phase: the field index of the vertex moves.
    if (batch.protein_count(r) > 0) field_columns_of(state, r, replica_box(batch, r)).build_hosts(batch);

    const auto beads = bead_grid_of(state, r, replica_box(batch, r));
    const int buckets = beads.buckets_x * beads.buckets_y * State::z_buckets;
    for (int b = 0; b < buckets; ++b) state.bucket_size(r, b) = 0;
    for (int v = 0; v < n; ++v) {
      const int bucket = beads.bucket_of(vertex_position(batch, r, v));
      if (beads.has_room(bucket)) {
        beads.insert(v, bucket);
      } else {
        Kokkos::atomic_max(&state.grid_error(r), static_cast<int>(grid_build_overflow));
      }
    }
  }
};

template <class Batch, class State>
struct VertexSweep {
  Batch batch;
  State state;
  MoveConstraints limits;
  std::uint64_t seed;
  std::int64_t step;
  Real moves_per_vertex;

  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member& member) const {
    const int r = member.league_rank();
    const CheckerboardGrid grid = checkerboard_of(batch, state, r);
    for_each_colour_cell(member, state, r, grid, [&](int cell) { sweep_cell(r, grid, cell); });
  }

  KOKKOS_INLINE_FUNCTION void sweep_cell(int r, const CheckerboardGrid& grid, int cell) const {
    const RandomStream random = random_stream(batch, seed, r, step);
    const PeriodicBox box = replica_box(batch, r);
    const auto beads = bead_grid_of(state, r, box);
    const int first = state.cell_offsets(r, cell), members = state.cell_offsets(r, cell + 1) - first;
    if (members == 0) return;
    const int trials = static_cast<int>(moves_per_vertex * members + 0.5);
    const Real delta = state.vertex_step(r);
    const auto columns = field_columns_of(state, r, box);  // its host index is current (CellLists)
    const Real reach = field_reach(batch, r);
    std::int64_t attempts = 0, accepts = 0, overflows = 0, exits = 0;
    for (int trial = 0; trial < trials; ++trial) {
      const auto bits = random.words(RandomPhase::vertex_moves, cell, trial, 0);
      const int v = state.cell_members(r, first + uniform_index(bits[0], members));
      if (batch.vertex_protein(r, v) >= 0) continue;  // field hosts move in the protein phase
      ++attempts;
      const Vec3 old_position = vertex_position(batch, r, v);
      const Vec3 trial_position = wrap_into_box(
          box, old_position + delta * Vec3{2 * uniform_open(bits[1]) - 1, 2 * uniform_open(bits[2]) - 1,
                                           2 * uniform_open(bits[3]) - 1});
      if (grid.cell_of(trial_position.x, trial_position.y) != cell) {
        ++exits;
        continue;
      }  // keeps proposals symmetric
      const VertexMoveTrial t = evaluate_vertex_move(batch, box, beads, limits, r, v, trial_position);
      if (t.bucket_full) {
        ++overflows;
        beads.report_full_bucket();
      }
      if (!t.allowed) continue;
      Real kept[kLocalFields];
      const Real centre_field = free_vertex_field(batch, columns, box, r, trial_position, reach, kept);
      Real centre_energy, neighbour_energies[kMaxDegree];
      const Real change =
          free_vertex_energy_change(batch, r, v, t, centre_field, centre_energy, neighbour_energies);
      const auto accept_bits = random.words(RandomPhase::vertex_moves, cell, trial, 1);
      if (!metropolis_accepts(change, uniform_open(accept_bits[0]))) continue;
      commit_vertex_move(batch, beads, r, v, trial_position, t, centre_field, centre_energy,
                         neighbour_energies);
      store_kept_contributions(batch, box, r, v, kept);
      ++accepts;
    }
    Kokkos::atomic_add(&state.move_counts(r, vertex_attempts), attempts);
    Kokkos::atomic_add(&state.move_counts(r, vertex_accepts), accepts);
    Kokkos::atomic_add(&state.move_counts(r, bucket_overflows), overflows);
    Kokkos::atomic_add(&state.move_counts(r, vertex_cell_exits), exits);
  }
};

template <class Batch, class State>
struct FlipSweep {
  Batch batch;
  State state;
  MoveConstraints limits;
  std::uint64_t seed;
  std::int64_t step;
  Real flips_per_vertex;

  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member& member) const {
    const int r = member.league_rank();
    const CheckerboardGrid grid = checkerboard_of(batch, state, r);
    for_each_colour_cell(member, state, r, grid, [&](int cell) { sweep_cell(r, cell); });
  }

  KOKKOS_INLINE_FUNCTION void sweep_cell(int r, int cell) const {
    const RandomStream random = random_stream(batch, seed, r, step);
    const PeriodicBox box = replica_box(batch, r);
    const int first = state.cell_offsets(r, cell), members = state.cell_offsets(r, cell + 1) - first;
    if (members == 0) return;
    const int trials = static_cast<int>(flips_per_vertex * members + 0.5);
    const auto in_cell = [&](int v) { return state.vertex_cell(r, v) == cell; };
    std::int64_t accepts = 0, exits = 0;
    FlipTrial t;
    for (int trial = 0; trial < trials; ++trial) {
      const auto bits = random.words(RandomPhase::link_flips, cell, trial, 0);
      const int a = state.cell_members(r, first + uniform_index(bits[0], members));
      evaluate_flip(t, batch, box, limits, r, a, uniform_index(bits[1], kMaxDegree), in_cell);
      exits += t.outside_cell;
      if (!t.allowed) continue;
      Real energies[4];
      const Real change = flip_energy_change(batch, r, t, energies);
      if (!metropolis_accepts(change, uniform_open(bits[2]))) continue;
      commit_flip(batch, r, t, energies);
      ++accepts;
    }
    Kokkos::atomic_add(&state.move_counts(r, flip_attempts), static_cast<std::int64_t>(trials));
    Kokkos::atomic_add(&state.move_counts(r, flip_cell_exits), exits);
    Kokkos::atomic_add(&state.move_counts(r, flip_accepts), accepts);
  }
};

template <class Batch, class State>
struct ProteinSweep {
  Batch batch;
  State state;
  MoveConstraints limits;
  std::uint64_t seed;
  std::int64_t step;
  Real host_moves_per_protein;
  Real exchanges_per_vertex;
  Real teleports;

  using Scratch =
      FieldMoveScratch<typename State::template View<Real**>, typename State::template View<int**>>;

  // Serial per replica (exact sums, or cells too narrow for fields), or on the checkerboard:
  // host moves and exchanges of the fields of same-colour cells at once, cells at least 2 r_c +
  // the reach of a move wide so that two field moves never touch the same vertex.
  template <class Member>
  KOKKOS_INLINE_FUNCTION void operator()(const Member& member) const {
    const int r = member.league_rank();
    if (batch.protein_count(r) == 0) return;
    const auto columns = field_columns_of(state, r, replica_box(batch, r));
    const auto everywhere = [](const Vec3&) { return true; };
    if (!state.protein_checkerboard(r)) {
      Kokkos::single(Kokkos::PerTeam(member), [&]() {
        const int proteins = batch.protein_count(r), n = batch.vertex_count;
        for (int p = 0; p < proteins; ++p) state.host_drift(r, p) = 0;
        columns.build(batch);
        host_moves(
            r, columns, scratch(r, member.team_rank()), 0, proteins, [](int i) { return i; }, everywhere, 0);
        columns.build(batch);  // hosts moved; the exchanges move no vertex
        exchanges(
            r, columns, scratch(r, member.team_rank()), 0, n, [](int i) { return i; },
            [](int) { return true; });
        if (batch.test_field(r) >= 0) teleport_test_field(r, columns, scratch(r, member.team_rank()));
      });
      return;
    }
    const CheckerboardGrid grid = checkerboard_of(batch, state, r);
    Kokkos::single(Kokkos::PerTeam(member), [&]() {
      const int proteins = batch.protein_count(r);
      for (int p = 0; p < proteins; ++p) state.host_drift(r, p) = 0;
      columns.build(batch);
      group_vertices(state.protein_cell_offsets, state.protein_cell_members, r, proteins, grid.cell_count(),
                     [&](int p) { return state.vertex_cell(r, batch.protein_vertex(r, p)); });
    });
    member.team_barrier();
    // Hosts of the cells of earlier colours moved since the indices were built, also those next
    // to this cell: every cell's queries start from the longest path of any host so far.
    for_each_colour_cell(
        member, state, r, grid,
        [&](int cell) {
          const int first = state.protein_cell_offsets(r, cell);
          host_moves(
              r, columns, scratch(r, member.team_rank()), cell,
              state.protein_cell_offsets(r, cell + 1) - first,
              [&](int i) { return state.protein_cell_members(r, first + i); },
              [&](const Vec3& x) { return grid.cell_of(x.x, x.y) == cell; }, state.colour_slack(r));
        },
        [&]() {
          Real longest = 0;
          for (int p = 0; p < batch.protein_count(r); ++p)
            longest = state.host_drift(r, p) > longest ? state.host_drift(r, p) : longest;
          state.colour_slack(r) = longest;
        });
    Kokkos::single(Kokkos::PerTeam(member), [&]() { columns.build(batch); });
    member.team_barrier();
    for_each_colour_cell(member, state, r, grid, [&](int cell) {
      const int first = state.cell_offsets(r, cell);
      exchanges(
          r, columns, scratch(r, member.team_rank()), cell, state.cell_offsets(r, cell + 1) - first,
          [&](int i) { return state.cell_members(r, first + i); },
          [&](int u) { return state.vertex_cell(r, u) == cell; });
    });
    if (batch.test_field(r) >= 0)
      Kokkos::single(Kokkos::PerTeam(member),
                     [&]() { teleport_test_field(r, columns, scratch(r, member.team_rank())); });
  }

  // Field-move scratch of replica r for team thread `rank` (its own visited list).
  KOKKOS_INLINE_FUNCTION Scratch scratch(int r, int rank) const {
    return {state.trial_field, state.trial_energy, state.trial_contribution, state.visited_vertices,
            r * state.visited_lists + rank};
  }

  // Host moves of the `hosts` fields pick(0 .. hosts - 1) (all fields, or those of one cell; the
  // set stays fixed because a move that leaves the cell is rejected), random numbers of stream
  // `cell`; `in_cell(position)` says whether a trial position stays in the set's cell;
  // `initial_slack`: the longest path of a host moved before (other cells) since the builds.
  template <class Columns, class Pick, class InCell>
  KOKKOS_INLINE_FUNCTION void host_moves(int r, const Columns& columns, const Scratch& scratch, int cell,
                                         int hosts, const Pick& pick, const InCell& in_cell,
                                         Real initial_slack) const {
    if (hosts == 0) return;
    const RandomStream random = random_stream(batch, seed, r, step);
    const PeriodicBox box = replica_box(batch, r);
    const auto beads = bead_grid_of(state, r, box);
    const Real delta = state.vertex_step(r);
    const int trials = static_cast<int>(host_moves_per_protein * hosts + 0.5);
    std::int64_t accepts = 0, overflows = 0;
    // Largest xy path of one host since the columns were built: a moved host is still listed in
    // its old column, so the queries widen by this (the sum over all hosts would grow with n_P).
    Real slack = initial_slack;
    for (int trial = 0; trial < trials; ++trial) {
      const auto bits = random.words(RandomPhase::host_vertex_moves, cell, trial, 0);
      const int protein = pick(uniform_index(bits[0], hosts));
      const int v = batch.protein_vertex(r, protein);
      const Vec3 old_position = vertex_position(batch, r, v);
      const Vec3 trial_position = wrap_into_box(
          box, old_position + delta * Vec3{2 * uniform_open(bits[1]) - 1, 2 * uniform_open(bits[2]) - 1,
                                           2 * uniform_open(bits[3]) - 1});
      if (!in_cell(trial_position)) continue;
      const VertexMoveTrial t = evaluate_vertex_move(batch, box, beads, limits, r, v, trial_position);
      if (t.bucket_full) {
        ++overflows;
        beads.report_full_bucket();
      }
      if (!t.allowed) continue;
      const FieldMoveChange change =
          host_move_energy_change(batch, scratch, columns, box, r, v, trial_position, t, slack);
      const auto accept_bits = random.words(RandomPhase::host_vertex_moves, cell, trial, 1);
      if (!metropolis_accepts(change.energy_change, uniform_open(accept_bits[0]))) continue;
      commit_host_move(batch, beads, scratch, box, r, v, trial_position, t, change.visited);
      state.host_drift(r, protein) += xy_distance(box, trial_position, old_position);
      slack = state.host_drift(r, protein) > slack ? state.host_drift(r, protein) : slack;
      ++accepts;
    }
    Kokkos::atomic_add(&state.move_counts(r, host_move_attempts), static_cast<std::int64_t>(trials));
    Kokkos::atomic_add(&state.move_counts(r, host_move_accepts), accepts);
    Kokkos::atomic_add(&state.move_counts(r, bucket_overflows), overflows);
  }

  // Kawasaki exchanges: exchanges_per_vertex x `vertices` picks of a vertex pick(0 .. vertices -
  // 1) and one of its links; `in_cell(u)` rejects a partner outside the pick set's cell.
  template <class Columns, class Pick, class InCell>
  KOKKOS_INLINE_FUNCTION void exchanges(int r, const Columns& columns, const Scratch& scratch, int cell,
                                        int vertices, const Pick& pick, const InCell& in_cell) const {
    if (vertices == 0) return;
    const RandomStream random = random_stream(batch, seed, r, step);
    const PeriodicBox box = replica_box(batch, r);
    const Real reach = field_reach(batch, r);
    const int trials = static_cast<int>(exchanges_per_vertex * vertices + 0.5);
    std::int64_t attempts = 0, accepts = 0;
    ExchangeMemo memo;
    for (int trial = 0; trial < trials; ++trial) {
      // A uniformly chosen vertex and one of its links: the hop does not change the topology, so
      // the pick is the same for the move and its reverse (no Hastings factor).
      const auto bits = random.words(RandomPhase::protein_hops, cell, trial, 0);
      const int v = pick(uniform_index(bits[0], vertices));
      const int u = batch.neighbors(r, v, uniform_index(bits[1], batch.degree(r, v)));
      const int protein_v = batch.vertex_protein(r, v), protein_u = batch.vertex_protein(r, u);
      if ((protein_v >= 0) == (protein_u >= 0)) continue;
      ++attempts;
      if (!in_cell(u)) continue;
      const int from = protein_v >= 0 ? v : u, to = protein_v >= 0 ? u : v;
      const int protein = batch.vertex_protein(r, from);
      const Vec3 to_position = vertex_position(batch, r, to);
      Real energy_change;
      FieldMoveChange change{0, -1};  // visited = -1: scratch not filled for this pick
      if (!memo.find(protein, to, energy_change)) {
        change = field_move_energy_change(batch, scratch, columns, box, r, protein, to_position, reach);
        energy_change = change.energy_change;
        memo.remember(protein, to, energy_change);
      }
      if (!metropolis_accepts(energy_change, uniform_open(bits[2]))) continue;
      if (change.visited < 0)  // a remembered pick: the commit needs its scratch values
        change = field_move_energy_change(batch, scratch, columns, box, r, protein, to_position, reach);
      batch.protein_vertex(r, protein) = to;
      batch.vertex_protein(r, to) = protein;
      batch.vertex_protein(r, from) = -1;
      commit_field_change(batch, scratch, r, protein, change.visited);
      memo.clear();
      ++accepts;
    }
    Kokkos::atomic_add(&state.move_counts(r, exchange_attempts), attempts);
    Kokkos::atomic_add(&state.move_counts(r, exchange_accepts), accepts);
  }

  // The test field to a uniformly drawn vertex: the pick does not depend on where it is, so the
  // proposal is symmetric; an occupied target is rejected (one field per vertex).
  template <class Columns>
  KOKKOS_INLINE_FUNCTION void teleport_test_field(int r, const Columns& columns,
                                                  const Scratch& scratch) const {
    const RandomStream random = random_stream(batch, seed, r, step);
    const PeriodicBox box = replica_box(batch, r);
    const Real reach = field_reach(batch, r);
    const int protein = batch.test_field(r);
    const int trials = static_cast<int>(teleports + 0.5);
    std::int64_t accepts = 0;
    for (int trial = 0; trial < trials; ++trial) {
      const auto bits = random.words(RandomPhase::test_field_teleports, 0, trial, 0);
      const int to = uniform_index(bits[0], batch.vertex_count);
      if (batch.vertex_protein(r, to) >= 0) continue;
      const int from = batch.protein_vertex(r, protein);
      const FieldMoveChange change = field_move_energy_change(batch, scratch, columns, box, r, protein,
                                                              vertex_position(batch, r, to), reach);
      if (!metropolis_accepts(change.energy_change, uniform_open(bits[1]))) continue;
      batch.protein_vertex(r, protein) = to;
      batch.vertex_protein(r, to) = protein;
      batch.vertex_protein(r, from) = -1;
      commit_field_change(batch, scratch, r, protein, change.visited);
      ++accepts;
    }
    state.move_counts(r, teleport_attempts) += trials;
    state.move_counts(r, teleport_accepts) += accepts;
  }
};

// Evaluates trial moves one after another (a single work item): diagnostics and tests.
template <class Batch, class State, class Moves, class Results>
struct TrialMoveEvaluation {
  Batch batch;
  State state;
  MoveConstraints limits;
  Moves moves;              // (M, 8) ints: kind, replica, vertex, slot, target
  Results trial_positions;  // (M, 3)
  Results results;          // (M, 2): allowed, energy change

  KOKKOS_INLINE_FUNCTION typename ProteinSweep<Batch, State>::Scratch scratch(int r) const {
    return {state.trial_field, state.trial_energy, state.trial_contribution, state.visited_vertices,
            r * state.visited_lists};
  }

  KOKKOS_INLINE_FUNCTION void operator()(const int) const {
    for (int m = 0; m < static_cast<int>(moves.extent(0)); ++m) evaluate(m);
  }

  KOKKOS_INLINE_FUNCTION void evaluate(int m) const {
    const int kind = moves(m, 0), r = moves(m, 1), v = moves(m, 2), slot = moves(m, 3), target = moves(m, 4);
    const PeriodicBox box = replica_box(batch, r);
    const auto columns = field_columns_of(state, r, box);
    if (batch.protein_count(r) > 0) {
      columns.build(batch);
      columns.build_hosts(batch);
    }
    results(m, 0) = 0;
    results(m, 1) = 0;
    if (kind == 0) {
      const auto beads = bead_grid_of(state, r, box);
      const Vec3 trial =
          wrap_into_box(box, Vec3{trial_positions(m, 0), trial_positions(m, 1), trial_positions(m, 2)});
      const VertexMoveTrial t = evaluate_vertex_move(batch, box, beads, limits, r, v, trial);
      if (!t.allowed) return;
      results(m, 0) = 1;
      if (batch.vertex_protein(r, v) >= 0) {
        results(m, 1) =
            host_move_energy_change(batch, scratch(r), columns, box, r, v, trial, t, 0).energy_change;
      } else {
        Real centre_energy, neighbour_energies[kMaxDegree];
        Real kept[kLocalFields];
        const Real centre_field =
            free_vertex_field(batch, columns, box, r, trial, field_reach(batch, r), kept);
        results(m, 1) =
            free_vertex_energy_change(batch, r, v, t, centre_field, centre_energy, neighbour_energies);
      }
    } else if (kind == 1) {
      FlipTrial t;
      evaluate_flip(t, batch, box, limits, r, v, slot, [](int) { return true; });
      if (!t.allowed) return;
      Real energies[4];
      results(m, 0) = 1;
      results(m, 1) = flip_energy_change(batch, r, t, energies);
    } else {
      if (batch.vertex_protein(r, v) < 0 || batch.vertex_protein(r, target) >= 0) return;
      results(m, 0) = 1;
      results(m, 1) = field_move_energy_change(batch, scratch(r), columns, box, r, batch.vertex_protein(r, v),
                                               vertex_position(batch, r, target), field_reach(batch, r))
                          .energy_change;
    }
  }
};

}  // namespace memtube
