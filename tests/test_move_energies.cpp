// Local energy differences of every move kind against two full recomputations.
#include <cmath>
#include <random>

#include "memtube/topology_validator.hpp"
#include "sampler_fixture.hpp"

namespace memtube {
namespace {

using testing_support::membrane;

template <class Space>
class MoveEnergies : public ::testing::Test {};
TYPED_TEST_SUITE(MoveEnergies, testing_support::ExecutionSpaces);

struct Expected {
  TrialMove move;
  ReplicaSetup after;
};

// `field_cutoff` > 0 also exercises the column queries of the field moves (cutoff 3 gives 15 x 13
// columns on the 12 x 12 membrane, so most vertices lie outside a field's reach).
// `strengths` (empty: all 1) give the fields fractional couplings, as the test field of a staged
// insertion window has.
template <class TypeParam>
void check_local_differences(Real field_cutoff, const std::vector<Real>& strengths = {}) {
  const TypeParam exec;
  ReplicaSetup start = membrane(12, 12, 1.3, 8, 3, 0.1);
  start.parameters.sigma_bare = 0.05;
  start.protein_strengths = strengths;
  start.parameters.field_cutoff = field_cutoff;
  SamplerSettings settings;
  settings.seed = 11;
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{start}), settings);
  sampler.run(300);  // rough surface, varied degrees, fields moved around
  ASSERT_LT(sampler.check_energy(), 1e-9);

  ReplicaSetup current{download_mesh(exec, sampler.batch(), 0), start.parameters,
                       download_proteins(exec, sampler.batch(), 0)};
  current.protein_strengths = strengths;
  const Real energy_before =
      testing_support::geometry_of<TypeParam>(std::vector<ReplicaSetup>{current}).total_energy[0];
  std::vector<int> host_of(current.mesh.vertex_count(), -1);
  for (std::size_t p = 0; p < current.protein_vertices.size(); ++p) host_of[current.protein_vertices[p]] = p;

  std::mt19937_64 rng(2024);
  std::uniform_int_distribution<int> pick_vertex(0, current.mesh.vertex_count() - 1);
  std::uniform_real_distribution<Real> displacement(-0.15, 0.15);
  std::vector<Expected> cases;
  for (int i = 0; i < 3000; ++i) {  // vertex displacements, a quarter of them of field hosts
    Expected e{TrialMove{}, current};
    e.move.kind = TrialMove::vertex_displacement;
    e.move.vertex =
        i % 4 == 0 ? current.protein_vertices[i / 4 % current.protein_vertices.size()] : pick_vertex(rng);
    auto& p = e.after.mesh.positions[e.move.vertex];
    for (int a = 0; a < 3; ++a) p[a] += displacement(rng);
    e.move.position = p;
    cases.push_back(std::move(e));
  }
  for (int i = 0; i < 16000; ++i) {  // link flips (0.3-1.3% pass the constraints at l = 1.3)
    Expected e{TrialMove{}, current};
    e.move.kind = TrialMove::link_flip;
    e.move.vertex = pick_vertex(rng);
    e.move.slot = std::uniform_int_distribution<int>(0, current.mesh.rings[e.move.vertex].size() - 1)(rng);
    e.after.mesh = testing_support::flipped(current.mesh, e.move.vertex, e.move.slot);
    cases.push_back(std::move(e));
  }
  for (int i = 0; i < 600; ++i) {  // field moves to a free neighbour
    Expected e{TrialMove{}, current};
    const int protein = i % current.protein_vertices.size();
    e.move.kind = TrialMove::field_move;
    e.move.vertex = current.protein_vertices[protein];
    const auto& ring = current.mesh.rings[e.move.vertex];
    e.move.target = ring[std::uniform_int_distribution<int>(0, ring.size() - 1)(rng)];
    if (host_of[e.move.target] >= 0) continue;
    e.after.protein_vertices[protein] = e.move.target;
    cases.push_back(std::move(e));
  }
  std::vector<TrialMove> moves;
  for (const auto& e : cases) moves.push_back(e.move);
  const std::vector<TrialResult> results = sampler.evaluate_trial_moves(moves);
  ASSERT_EQ(results.size(), cases.size());

  int allowed[3] = {0, 0, 0};
  std::vector<ReplicaSetup> chunk;
  std::vector<std::size_t> chunk_cases;
  auto check_chunk = [&]() {
    const HostGeometry full = testing_support::geometry_of<TypeParam>(chunk);
    for (std::size_t i = 0; i < chunk.size(); ++i) {
      const std::size_t c = chunk_cases[i];
      const Real full_change = full.total_energy[i] - energy_before;
      EXPECT_NEAR(results[c].energy_change, full_change, 1e-10 * std::max(1.0, std::abs(full_change)))
          << "move " << c << " kind " << cases[c].move.kind << " vertex " << cases[c].move.vertex;
    }
    chunk.clear();
    chunk_cases.clear();
  };
  TopologyRules rules;
  rules.check_tethers = true;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    if (!results[c].allowed) continue;
    ++allowed[cases[c].move.kind];
    if (cases[c].move.kind == TrialMove::link_flip) {
      ASSERT_TRUE(validate_topology(cases[c].after.mesh, rules).ok())
          << "an allowed flip must give a valid mesh";
    }
    chunk.push_back(cases[c].after);
    chunk_cases.push_back(c);
    if (chunk.size() == 256) check_chunk();
  }
  if (!chunk.empty()) check_chunk();
  EXPECT_GT(allowed[TrialMove::vertex_displacement], 1000);
  EXPECT_GT(allowed[TrialMove::link_flip], 40);
  EXPECT_GT(allowed[TrialMove::field_move], 200);
}

TYPED_TEST(MoveEnergies, LocalDifferencesMatchFullRecomputation) { check_local_differences<TypeParam>(0.0); }

TYPED_TEST(MoveEnergies, LocalDifferencesMatchFullRecomputationWithCutoff) {
  check_local_differences<TypeParam>(3.0);
}

TYPED_TEST(MoveEnergies, LocalDifferencesMatchFullRecomputationWithFieldStrengths) {
  const std::vector<Real> strengths{1.0, 0.37, 1.0, 0.0, 0.8, 1.0, 1.0, 0.05};
  check_local_differences<TypeParam>(0.0, strengths);
  check_local_differences<TypeParam>(3.0, strengths);
}

TYPED_TEST(MoveEnergies, HardConstraintsReject) {
  const TypeParam exec;
  const ReplicaSetup start = membrane(12, 12, 1.3, 0, 1, 0.0);
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{start}),
                             SamplerSettings{});
  const auto& p = start.mesh.positions;
  auto displaced = [&](int v, Real dx, Real dy, Real dz) {
    TrialMove m;
    m.vertex = v;
    m.position = {p[v][0] + dx, p[v][1] + dy, p[v][2] + dz};
    return m;
  };
  const int v = 50;
  const int neighbour = start.mesh.rings[v][0];  // +x neighbour at distance 1.3
  std::vector<TrialMove> moves = {
      displaced(v, 0.01, 0.0, 0.02),  // small: allowed
      displaced(v, 0.35, 0.0, 0.0),   // bond to the +x neighbour 0.95 < 1: tether
      displaced(v, -0.5, 0.0, 0.0),   // bond to the -x neighbour 1.8 > sqrt 3: tether
      displaced(v, 0.0, 0.0, 1.5),    // sharp spike: tethers stretched past sqrt 3
  };
  TrialMove flip;  // flipping a lattice edge makes the new diagonal 1.3 sqrt 3 > sqrt 3 long
  flip.kind = TrialMove::link_flip;
  flip.vertex = v;
  moves.push_back(flip);
  const auto results = sampler.evaluate_trial_moves(moves);
  EXPECT_TRUE(results[0].allowed);
  EXPECT_FALSE(results[1].allowed);
  EXPECT_FALSE(results[2].allowed);
  EXPECT_FALSE(results[3].allowed);
  EXPECT_FALSE(results[4].allowed);
  (void)neighbour;
}

}  // namespace
}  // namespace memtube
