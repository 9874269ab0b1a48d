// Locality of every move kind (issue "large membranes"): a move reads the cached geometry, fields
// and energies only of the vertices in its reach, and a step of moves writes nothing outside the
// reaches of the vertices that moved. That is what lets the cells of one colour run at once:
// cells at least 2 r_c plus the reach of a move wide keep two moves' reaches apart
// (docs/sampler.md).
//
// Reads: the caches of every vertex outside a move's reach are set to NaN, and the move must give
// the same energy change bit for bit (a NaN that is read spreads into it); a control poisons one
// vertex inside the reach and must change the result. Writes: after one step of a single move
// kind, every vertex whose caches changed lies in the reach of a vertex that moved.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "sampler_fixture.hpp"

namespace memtube {
namespace {

template <class Space>
class MoveLocality : public ::testing::Test {};
TYPED_TEST_SUITE(MoveLocality, testing_support::ExecutionSpaces);

using testing_support::many_cells;
using testing_support::wide_membrane;

constexpr Real kCutoff = 1.5;  // wide_membrane's field cutoff

// Calls f on each per-vertex cache that move energies read: (R, N) and (R, N, k) views.
template <class Batch, class F>
void for_each_cache(const Batch& batch, const F& f) {
  f(batch.vertex_energy);
  f(batch.spontaneous_curvature);
  f(batch.vertex_area);
  f(batch.mean_curvature);
  f(batch.principal_curvatures);
  f(batch.vertex_normal);
}

// Every component of the rows of replica 0 with poisoned[v] set to NaN.
template <class View>
void poison_rows(const View& view, const std::vector<bool>& poisoned) {
  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  for (std::size_t v = 0; v < poisoned.size(); ++v) {
    if (!poisoned[v]) continue;
    if constexpr (View::rank() == 2) {
      host(0, v) = nan;
    } else {
      for (std::size_t c = 0; c < host.extent(2); ++c) host(0, v, c) = nan;
    }
  }
  Kokkos::deep_copy(view, host);
}

// The result of one move with the caches of the `poisoned` vertices set to NaN (restored after).
template <class Space>
TrialResult evaluate_poisoned(Sampler<Space>& sampler, const TrialMove& move,
                              const std::vector<bool>& poisoned) {
  std::vector<std::function<void()>> restore;
  for_each_cache(sampler.batch(), [&](const auto& view) {
    const auto saved = Kokkos::create_mirror(Kokkos::HostSpace(), view);  // a copy, also on host spaces
    Kokkos::deep_copy(saved, view);
    restore.push_back([view, saved]() { Kokkos::deep_copy(view, saved); });
    poison_rows(view, poisoned);
  });
  const TrialResult result = sampler.evaluate_trial_moves({move})[0];
  for (const auto& undo : restore) undo();
  return result;
}

// Reach sets on the host mesh.
void add_local_set(std::vector<bool>& reach, const Mesh& mesh, int v) {
  reach[v] = true;
  for (int u : mesh.rings[v]) reach[u] = true;
}
void add_ball(std::vector<bool>& reach, const Mesh& mesh, const std::array<Real, 3>& centre, Real radius) {
  for (int w = 0; w < mesh.vertex_count(); ++w) {
    const auto d = minimum_image_difference(mesh.box, mesh.positions[w], centre);
    if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < radius * radius + 1e-9) reach[w] = true;
  }
}

// The vertices a move may read: a free vertex's local set (itself and its ring; the ring's ring
// only through positions); a flip's four corners; a field move's two balls of radius r_c around
// the old and new centre; a host move both.
std::vector<bool> reach_of(const TrialMove& move, const Mesh& mesh, const std::vector<int>& host_of) {
  std::vector<bool> reach(mesh.vertex_count(), false);
  const int v = move.vertex;
  if (move.kind == TrialMove::vertex_displacement) {
    add_local_set(reach, mesh, v);
    if (host_of[v] >= 0) {
      add_ball(reach, mesh, mesh.positions[v], kCutoff);
      add_ball(reach, mesh, move.position, kCutoff);
    }
  } else if (move.kind == TrialMove::link_flip) {
    const auto& ring = mesh.rings[v];
    const int degree = static_cast<int>(ring.size());
    for (int corner :
         {v, ring[move.slot], ring[(move.slot + 1) % degree], ring[(move.slot + degree - 1) % degree]})
      reach[corner] = true;
  } else {
    add_ball(reach, mesh, mesh.positions[v], kCutoff);
    add_ball(reach, mesh, mesh.positions[move.target], kCutoff);
  }
  return reach;
}

template <class Space>
void check_read_locality(int cache_decision_fields) {
  SCOPED_TRACE(cache_decision_fields < 0 ? "per-field cache" : "field columns");
  const Space exec;
  Sampler<Space> sampler(
      exec, make_replica_batch(exec, std::vector<ReplicaSetup>{wide_membrane(5, 40)}, cache_decision_fields),
      many_cells(31, 0));
  ASSERT_EQ(sampler.batch().cached_field_contributions, cache_decision_fields < 0);
  sampler.run(200);  // rough surface, fields where the membrane took them
  const Mesh mesh = download_mesh(exec, sampler.batch(), 0);
  const std::vector<int> hosts = download_proteins(exec, sampler.batch(), 0);
  std::vector<int> host_of(mesh.vertex_count(), -1);
  for (std::size_t p = 0; p < hosts.size(); ++p) host_of[hosts[p]] = static_cast<int>(p);

  std::mt19937_64 rng(77);
  std::uniform_int_distribution<int> pick_vertex(0, mesh.vertex_count() - 1);
  std::uniform_real_distribution<Real> displacement(-0.1, 0.1);
  // Candidates of each kind; flips pass their constraints rarely at l = 1.3, so there are many.
  std::vector<TrialMove> moves;
  for (int i = 0; i < 40; ++i) {  // free vertices and hosts
    TrialMove move;
    move.vertex = i % 2 == 0 ? pick_vertex(rng) : hosts[i % hosts.size()];
    move.position = mesh.positions[move.vertex];
    for (auto& x : move.position) x += displacement(rng);
    moves.push_back(move);
  }
  for (int i = 0; i < 1500; ++i) {
    TrialMove move;
    move.kind = TrialMove::link_flip;
    move.vertex = pick_vertex(rng);
    move.slot = static_cast<int>(rng() % mesh.rings[move.vertex].size());
    moves.push_back(move);
  }
  for (int i = 0; i < 40; ++i) {  // a field to a free vertex: a neighbour (exchange) or anywhere (teleport)
    TrialMove move;
    move.kind = TrialMove::field_move;
    move.vertex = hosts[i % hosts.size()];
    const auto& ring = mesh.rings[move.vertex];
    move.target = i % 2 == 0 ? ring[rng() % ring.size()] : pick_vertex(rng);
    if (host_of[move.target] < 0) moves.push_back(move);
  }
  const std::vector<TrialResult> plain = sampler.evaluate_trial_moves(moves);
  int allowed[3] = {0, 0, 0}, hosts_moved = 0, changed_fields = 0;
  for (std::size_t m = 0; m < moves.size(); ++m) {
    if (!plain[m].allowed || allowed[moves[m].kind] == 25) continue;
    ++allowed[moves[m].kind];
    hosts_moved += moves[m].kind == TrialMove::vertex_displacement && host_of[moves[m].vertex] >= 0;
    const std::vector<bool> reach = reach_of(moves[m], mesh, host_of);
    std::vector<bool> outside(reach.size());
    int poisoned = 0;
    for (std::size_t v = 0; v < reach.size(); ++v) poisoned += (outside[v] = !reach[v]);
    ASSERT_GT(poisoned, mesh.vertex_count() * 3 / 4) << "move " << m;
    const TrialResult result = evaluate_poisoned(sampler, moves[m], outside);
    EXPECT_TRUE(result.allowed) << "move " << m;
    EXPECT_EQ(result.energy_change, plain[m].energy_change)
        << "move " << m << " of kind " << moves[m].kind << " read a cache outside its reach";
    // Control: the moved vertex's (or the old host's) own caches are read, so poisoning them shows.
    if (moves[m].kind == TrialMove::field_move && plain[m].energy_change == 0) continue;
    changed_fields += moves[m].kind == TrialMove::field_move;
    std::vector<bool> itself(reach.size(), false);
    itself[moves[m].vertex] = true;
    EXPECT_TRUE(std::isnan(evaluate_poisoned(sampler, moves[m], itself).energy_change)) << "move " << m;
  }
  EXPECT_GE(allowed[TrialMove::vertex_displacement] - hosts_moved, 8);
  EXPECT_GE(hosts_moved, 8);
  EXPECT_GE(allowed[TrialMove::link_flip], 5);
  EXPECT_GE(changed_fields, 5);
  EXPECT_LT(sampler.check_energy(), 1e-11);  // energies came back (a NaN left there would throw)
}

// Both field paths: the per-field cache of small batches, and the field columns of large ones
// (a cache decision for 400 fields: 400 x 672 values are past kCachedFieldEntries).
TYPED_TEST(MoveLocality, MovesReadNoCacheOutsideTheirReach) {
  for (int cache_decision_fields : {-1, 400}) check_read_locality<TypeParam>(cache_decision_fields);
}

// One step of a single move kind on the checkerboard (team of all threads), at rates low enough
// that the reaches of what moved cover a small part of the membrane: every vertex whose caches,
// ring or position changed lies in the reach of a vertex (or field) that moved.
// - vertex moves: the local set of each displaced vertex;
// - flips: the corners, exactly the vertices whose rings changed;
// - host moves: the local set and the balls of radius r_c + sqrt(3) delta around the first and
//   the last position. The balls contain every intermediate position of up to 3 moves; a cell
//   of about 10 hosts makes 3-4 host trials at this rate, so a host that moves 4 times in the
//   step is possible in principle (the fixed seeds here give none, and the test would say so);
// - exchanges: the balls of radius r_c + sqrt(3) around the old and the new host of each field
//   that changed host (up to 3 hops of at most sqrt(3) each). A field that hops away and back
//   in one step would rewrite caches around a host that did not change: the fixed seeds here
//   give none, and the test would say so.
template <class Space>
void check_write_locality(int cache_decision_fields) {
  SCOPED_TRACE(cache_decision_fields < 0 ? "per-field cache" : "field columns");
  const Space exec;
  // A rough membrane first (all moves): on the fresh lattice no flip passes the tethers.
  Sampler<Space> warm(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{wide_membrane(9, 40)}),
                      many_cells(40, 0));
  warm.run(100);
  ReplicaSetup rough = wide_membrane(9, 40);
  rough.mesh = download_mesh(exec, warm.batch(), 0);
  rough.protein_vertices = download_proteins(exec, warm.batch(), 0);
  // A field range well beyond a host's ring (2 x 2 cells, still a protein checkerboard), so that
  // the field part of a move writes past the local set.
  const Real cutoff = 3.0;
  rough.parameters.field_cutoff = cutoff;
  rough.parameters.epsilon2 = 2.0;
  enum Kind { vertex_moves, flips, host_moves, exchanges };
  for (Kind kind : {vertex_moves, flips, host_moves, exchanges}) {
    SamplerSettings settings = many_cells(41 + kind, 0);
    settings.vertex_moves_per_vertex = kind == vertex_moves ? 0.05 : 0.0;
    settings.link_flips_per_vertex = kind == flips ? 10.0 : 0.0;
    settings.host_moves_per_protein = kind == host_moves ? 0.3 : 0.0;
    settings.protein_exchanges_per_vertex = kind == exchanges ? 0.5 : 0.0;
    Sampler<Space> sampler(
        exec, make_replica_batch(exec, std::vector<ReplicaSetup>{rough}, cache_decision_fields), settings);
    ASSERT_EQ(sampler.decomposition()[0].protein_checkerboard, 1);
    const Mesh before = download_mesh(exec, sampler.batch(), 0);
    const HostGeometry caches_before = download_geometry(exec, sampler.batch());
    const std::vector<int> hosts = download_proteins(exec, sampler.batch(), 0);
    sampler.run(1);
    const Mesh after = download_mesh(exec, sampler.batch(), 0);
    const HostGeometry caches_after = download_geometry(exec, sampler.batch());
    const std::vector<int> hosts_after = download_proteins(exec, sampler.batch(), 0);

    const int n = before.vertex_count();
    std::vector<bool> reach(n, false);
    int moved = 0;
    for (int v = 0; v < n; ++v) {
      const bool displaced = before.positions[v] != after.positions[v];
      const bool relinked = before.rings[v] != after.rings[v];
      if (!displaced && !relinked) continue;
      ++moved;
      if (relinked) {
        reach[v] = true;
        continue;
      }
      add_local_set(reach, before, v);
      if (std::find(hosts.begin(), hosts.end(), v) != hosts.end()) {
        const Real widened = cutoff + std::sqrt(3.0) * sampler.vertex_steps()[0];
        add_ball(reach, before, before.positions[v], widened);
        add_ball(reach, before, after.positions[v], widened);
      }
    }
    for (std::size_t p = 0; p < hosts.size(); ++p) {
      if (hosts[p] == hosts_after[p]) continue;
      ++moved;
      add_ball(reach, before, before.positions[hosts[p]], cutoff + std::sqrt(3.0));
      add_ball(reach, before, before.positions[hosts_after[p]], cutoff + std::sqrt(3.0));
    }
    EXPECT_GE(moved, kind == host_moves || kind == exchanges ? 3 : 8) << "kind " << kind;
    const int covered = static_cast<int>(std::count(reach.begin(), reach.end(), true));
    EXPECT_LT(covered, n / 2) << "kind " << kind << ": the reaches cover too much to test anything";
    for (int v = 0; v < n; ++v) {
      bool differs = before.rings[v] != after.rings[v] || before.positions[v] != after.positions[v];
      auto compare = [&](const std::vector<Real>& a, const std::vector<Real>& b, int width) {
        for (int c = 0; c < width; ++c) differs |= a[v * width + c] != b[v * width + c];
      };
      compare(caches_before.vertex_energy, caches_after.vertex_energy, 1);
      compare(caches_before.spontaneous_curvature, caches_after.spontaneous_curvature, 1);
      compare(caches_before.vertex_area, caches_after.vertex_area, 1);
      compare(caches_before.mean_curvature, caches_after.mean_curvature, 1);
      compare(caches_before.principal_curvatures, caches_after.principal_curvatures, 2);
      compare(caches_before.vertex_normal, caches_after.vertex_normal, 3);
      EXPECT_TRUE(!differs || reach[v])
          << "kind " << kind << ": vertex " << v << " changed outside every reach";
    }
  }
}

TYPED_TEST(MoveLocality, StepsWriteNothingOutsideTheReachOfWhatMoved) {
  for (int cache_decision_fields : {-1, 400}) check_write_locality<TypeParam>(cache_decision_fields);
}

}  // namespace
}  // namespace memtube
