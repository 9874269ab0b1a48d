// Collective bump moves (kernels/bump_move.hpp): the energy change of a proposal is the full
// energy of the moved membrane minus that of the membrane, hard constraints reject, the chain
// samples the exact Boltzmann distribution of the one coordinate it moves (by quadrature), a
// wrong acceptance fails that test, and the trajectory has the same bits on every backend and
// thread count.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "memtube/autocorrelation.hpp"
#include "sampler_fixture.hpp"

namespace memtube {
namespace {

using testing_support::membrane;

template <class Space>
class BumpMoves : public ::testing::Test {};
TYPED_TEST_SUITE(BumpMoves, testing_support::ExecutionSpaces);

// The in-plane distance squared between two points of a periodic box (minimum image).
double planar_distance_squared(const Mesh& mesh, const std::array<double, 3>& a,
                               const std::array<double, 3>& b) {
  double sum = 0;
  for (int k = 0; k < 2; ++k) {
    const double length = mesh.box.length[k];
    double d = a[k] - b[k];
    d -= length * std::round(d / length);
    sum += d * d;
  }
  return sum;
}

// The mesh with the heights within `radius` of vertex `centre` raised by
// amplitude (1 - d^2 / R^2)^2, written here independently of the kernel.
Mesh bumped(Mesh mesh, int centre, double amplitude, double radius) {
  const auto middle = mesh.positions[centre];
  for (auto& p : mesh.positions) {
    const double rest = 1 - planar_distance_squared(mesh, p, middle) / (radius * radius);
    if (rest > 0) p[2] += amplitude * rest * rest;
  }
  return mesh;
}

// With exact field sums, with a cutoff and few fields (all summed), and with a cutoff and more
// than kUndulationDirectFields fields (those within r_c from the host index); centres on a host
// (its field moves with it) and on an empty vertex.
TYPED_TEST(BumpMoves, ChangeEqualsTheFullEnergyOfTheMovedMembrane) {
  struct Case {
    Real cutoff;
    int fields;
  };
  for (const Case c : {Case{0.0, 6}, Case{3.0, 6}, Case{3.0, 40}}) {
    const TypeParam exec;
    ReplicaSetup setup = membrane(12, 12, 1.3, c.fields, 3);
    setup.parameters.sigma_bare = 0.2;
    setup.parameters.field_cutoff = c.cutoff;
    SamplerSettings settings;
    settings.seed = 5;
    settings.bump_radius = 3.5;
    Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setup}), settings);
    sampler.run(200);
    const ReplicaSetup now = testing_support::state_of(exec, sampler.batch(), setup);
    const double reference = testing_support::total_energy<TypeParam>(now);
    const int host = now.protein_vertices[0];
    int empty = 70;
    while (std::find(now.protein_vertices.begin(), now.protein_vertices.end(), empty) !=
           now.protein_vertices.end())
      ++empty;
    for (const auto& [centre, amplitude] :
         {std::pair<int, double>{host, 0.05}, {host, -0.04}, {empty, 0.02}}) {
      const TrialResult result = sampler.evaluate_bump(centre, amplitude)[0];
      ASSERT_TRUE(result.allowed) << centre << " " << amplitude;
      ReplicaSetup moved = now;
      moved.mesh = bumped(now.mesh, centre, amplitude, settings.bump_radius);
      const double expected = testing_support::total_energy<TypeParam>(moved) - reference;
      EXPECT_NEAR(result.energy_change, expected, 1e-9 * std::abs(reference)) << centre << " " << amplitude;
      EXPECT_GT(std::abs(result.energy_change), 1e-3);  // a real change
    }
    // Evaluating changes nothing.
    EXPECT_EQ(download_mesh(exec, sampler.batch(), 0).positions, now.mesh.positions);
  }
}

// Bonds near the upper tether bound: a tall narrow bump stretches one past sqrt 3, a low one does not.
TYPED_TEST(BumpMoves, ABumpThatBreaksATetherIsNotAllowed) {
  const TypeParam exec;
  ReplicaSetup stretched = membrane(12, 12, 1.72, 0, 1, 0.0);
  SamplerSettings settings;
  settings.bump_radius = 2.0;
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{stretched}), settings);
  EXPECT_TRUE(sampler.evaluate_bump(40, 0.01)[0].allowed);
  const TrialResult steep = sampler.evaluate_bump(40, 1.5)[0];
  EXPECT_FALSE(steep.allowed);
  EXPECT_TRUE(std::isinf(steep.energy_change));
}

// Moments <a>, <a^2> of exp(-E(a) / temperature) da for a bump of height a centred on `host` of
// `flat` (E the full energy, +inf where a bond leaves the tethers' (1, sqrt 3): the moves reject
// that), by a Riemann sum on a grid of 2e-3 over [-3, 3] (the law vanishes beyond: the walls).
template <class Space>
std::pair<double, double> exact_bump_moments(const ReplicaSetup& flat, int host, double radius,
                                             double temperature) {
  auto energy_at = [&](double a) {
    ReplicaSetup moved = flat;
    moved.mesh = bumped(flat.mesh, host, a, radius);
    for (int v = 0; v < moved.mesh.vertex_count(); ++v)
      for (int u : moved.mesh.rings[v]) {
        const auto d =
            minimum_image_difference(moved.mesh.box, moved.mesh.positions[u], moved.mesh.positions[v]);
        const double squared = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (squared <= 1 || squared >= 3) return std::numeric_limits<double>::infinity();
      }
    return testing_support::total_energy<Space>(moved);
  };
  const double reach = 3.0, grid = 2e-3;
  std::vector<double> energies;
  for (double a = -reach; a <= reach + 1e-12; a += grid) energies.push_back(energy_at(a));
  const double lowest = *std::min_element(energies.begin(), energies.end());
  // Both ends of the grid lie beyond a tether's wall or far up the energy.
  EXPECT_GT(energies.front() - lowest, 40.0);
  EXPECT_GT(energies.back() - lowest, 40.0);
  double z = 0, first = 0, second = 0;
  for (std::size_t i = 0; i < energies.size(); ++i) {
    const double a = -reach + grid * static_cast<double>(i);
    const double w = std::exp(-(energies[i] - lowest) / temperature);
    z += w, first += w * a, second += w * a * a;
  }
  return {first / z, second / z};
}

std::pair<double, double> mean_and_error(const std::vector<double>& x) {
  double m = 0, s = 0;
  for (double v : x) m += v / x.size();
  for (double v : x) s += (v - m) * (v - m) / x.size();
  return {m, std::sqrt(s * statistical_inefficiency(x) / x.size())};
}

// Detailed balance, exactly: on a frozen flat mesh (no vertex moves, flips or field moves) bump
// moves are the only moves, so the heights are sums of a_f phi_f, phi_f the bump's profile
// around field f's host, and the chain must sample exp(-E) da. With one field (C0 = 0.8,
// kappa 60) E(a) is asymmetric with two minima: a bump of a = 0.61 and a taller one pressed
// against the tether wall at a = 1.91 (0.5 kT higher), over a barrier of 8.7 kT at a = 1.43 (the
// field's bud is bistable even here); moves of up to 1.2 cross it. <a> and <a^2> by quadrature
// are the exact answer, and exp(-E(a) / 2), the law of a Metropolis step on dE / 2, lies outside
// the 4-error band by more than 5 errors (6-12 over seeds). With two fields whose bumps and
// field ranges do not touch (cut-off fields 9 a0 apart, R = 3), E = E_1(a_1) + E_2(a_2): each
// height must follow its own one-field law, which a proposal that ties delta to the drawn field
// would break.
TYPED_TEST(BumpMoves, SampleTheExactDistributionOfTheHeightTheyMove) {
  const TypeParam exec;
  for (const int fields : {1, 2}) {
    ReplicaSetup flat = membrane(12, 12, 1.3, 1, 1, 0.0);
    flat.parameters.kappa = 60.0;
    flat.parameters.c0 = 0.8;
    if (fields == 2) {
      flat.protein_vertices = {5, 83};
      flat.parameters.field_cutoff = 3.0;
    }
    const double radius = 3.0;
    SamplerSettings settings;
    settings.seed = 91;
    settings.vertex_moves_per_vertex = 0;
    settings.link_flips_per_vertex = 0;
    settings.host_moves_per_protein = 0;
    settings.protein_exchanges_per_vertex = 0;
    settings.bump_moves = 4 * fields;
    settings.bump_radius = radius;
    settings.bump_amplitude = 1.2;
    Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{flat}), settings);
    sampler.run(100);
    std::vector<std::vector<double>> heights(fields), squares(fields);
    double largest_residual = 0;
    for (int sample = 0; sample < 10000; ++sample) {
      sampler.run(1);
      const Mesh mesh = download_mesh(exec, sampler.batch(), 0);
      Mesh expected = flat.mesh;
      for (int f = 0; f < fields; ++f) {
        const int host = flat.protein_vertices[f];
        const double a = mesh.positions[host][2] - flat.mesh.positions[host][2];
        expected = bumped(expected, host, a, radius);
        heights[f].push_back(a);
        squares[f].push_back(a * a);
      }
      for (int v = 0; v < mesh.vertex_count(); ++v)
        largest_residual =
            std::max(largest_residual, std::abs(expected.positions[v][2] - mesh.positions[v][2]));
    }
    EXPECT_LT(largest_residual, 1e-9);  // the heights never leave the bumps' span
    const MoveStatistics stats = sampler.statistics();
    EXPECT_GT(stats.acceptance(0, bump_attempts), 0.05);
    EXPECT_LT(stats.acceptance(0, bump_attempts), 0.9);
    for (int f = 0; f < fields; ++f) {
      ReplicaSetup alone = flat;
      alone.protein_vertices = {flat.protein_vertices[f]};
      const auto [mean, square] =
          exact_bump_moments<TypeParam>(alone, alone.protein_vertices[0], radius, 1.0);
      const auto [sampled_mean, mean_error] = mean_and_error(heights[f]);
      const auto [sampled_square, square_error] = mean_and_error(squares[f]);
      EXPECT_LT(std::abs(sampled_mean - mean), 4 * mean_error)
          << fields << " fields, field " << f << ": <a> " << sampled_mean << " exact " << mean;
      EXPECT_LT(std::abs(sampled_square - square), 4 * square_error)
          << fields << " fields, field " << f << ": <a^2> " << sampled_square << " exact " << square;
      if (fields == 1) {
        const auto [wrong_mean, wrong_square] =
            exact_bump_moments<TypeParam>(alone, alone.protein_vertices[0], radius, 2.0);
        EXPECT_GT(std::abs(sampled_square - wrong_square), 5 * square_error)
            << "exp(-E/2): <a^2> " << wrong_square;
        EXPECT_GT(std::abs(mean), 0.3 * std::sqrt(square - mean * mean));  // asymmetric
      }
    }
  }
}

// Serial and this backend, one batch and replicas alone, teams of one and two threads: the same
// bits with bump moves (with and without fields: a drawn vertex is the centre without them).
TYPED_TEST(BumpMoves, SameBitsAsSerialAndAsReplicasAlone) {
  std::vector<ReplicaSetup> setups;
  for (int r = 0; r < 3; ++r) {
    ReplicaSetup s = membrane(12, 12, 1.25 + 0.05 * r, r == 2 ? 0 : 3 + r, 7 + r);
    s.parameters.field_cutoff = r == 1 ? 3.0 : 0.0;
    s.parameters.c0 = 0.5;
    s.replica_id = 20 + r;
    setups.push_back(s);
  }
  SamplerSettings settings;
  settings.seed = 31;
  settings.bump_moves = 2;
  settings.bump_amplitude = 0.1;
  settings.energy_check_interval = 50;
  settings.energy_tolerance = 1e-11;
  auto run = [&](auto exec, const std::vector<ReplicaSetup>& replicas) {
    Sampler<decltype(exec)> sampler(exec, make_replica_batch(exec, replicas), settings);
    sampler.run(200);
    if (settings.bump_moves > 0)
      for (int r = 0; r < 3; ++r) EXPECT_GT(sampler.statistics().count(r, bump_accepts), 20) << r;
    return testing_support::state_hash(exec, sampler.batch());
  };
  const std::uint64_t here = run(TypeParam(), setups);
  EXPECT_EQ(here, run(Kokkos::Serial(), setups));
  testing_support::expect_replicas_alone_as_in_batch<TypeParam>(setups, settings, 200);
  const TypeParam exec;
  auto alone_hash = [&](int team_size) {
    SamplerSettings s = settings;
    s.team_size = team_size;
    Sampler<TypeParam> alone(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setups[0]}), s);
    alone.run(200);
    return testing_support::state_hash(exec, alone.batch());
  };
  EXPECT_EQ(alone_hash(1), alone_hash(2));
  settings.bump_moves = 0;
  EXPECT_NE(here, run(TypeParam(), setups));  // the moves do move
}

}  // namespace
}  // namespace memtube
