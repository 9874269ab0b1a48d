// Collective undulation moves (kernels/undulation_move.hpp): the energy change of a proposal is
// the full energy of the moved membrane minus that of the membrane, hard constraints reject, the
// chain samples the Boltzmann distribution of the modes it moves (exactly solvable case), and the
// trajectory has the same bits on every backend and thread count.
#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "memtube/autocorrelation.hpp"
#include "sampler_fixture.hpp"

namespace memtube {
namespace {

using testing_support::membrane;

template <class Space>
class UndulationMoves : public ::testing::Test {};
TYPED_TEST_SUITE(UndulationMoves, testing_support::ExecutionSpaces);

// The mesh with every height raised by amplitude cos(2 pi (m x / L_x + n y / L_y) + phase).
Mesh undulated(Mesh mesh, int m, int n, double phase, double amplitude) {
  const double two_pi = 6.283185307179586;
  for (auto& p : mesh.positions)
    p[2] += amplitude *
            std::cos(two_pi * m / mesh.box.length[0] * p[0] + two_pi * n / mesh.box.length[1] * p[1] + phase);
  return mesh;
}

// With exact field sums, with a cutoff and few fields (all summed), and with a cutoff and more
// than kUndulationDirectFields fields (those within r_c from the host index).
TYPED_TEST(UndulationMoves, ChangeEqualsTheFullEnergyOfTheMovedMembrane) {
  struct Case {
    Real cutoff;
    int fields;
  };
  for (const Case c : {Case{0.0, 6}, Case{3.0, 6}, Case{3.0, 40}}) {
    const Real cutoff = c.cutoff;
    const TypeParam exec;
    ReplicaSetup setup = membrane(12, 12, 1.3, c.fields, 3);
    setup.parameters.sigma_bare = 0.2;
    setup.parameters.field_cutoff = cutoff;
    SamplerSettings settings;
    settings.seed = 5;
    Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setup}), settings);
    sampler.run(200);
    const ReplicaSetup now = testing_support::state_of(exec, sampler.batch(), setup);
    const double reference = testing_support::total_energy<TypeParam>(now);
    struct Mode {
      int m, n;
      double phase, amplitude;
    };
    for (const Mode mode : {Mode{1, 0, 0.3, 0.02}, Mode{0, 1, 2.0, -0.015}, Mode{2, -1, 4.1, 0.01}}) {
      const TrialResult result = sampler.evaluate_undulation(mode.m, mode.n, mode.phase, mode.amplitude)[0];
      ASSERT_TRUE(result.allowed) << mode.m << " " << mode.n;
      ReplicaSetup moved = now;
      moved.mesh = undulated(now.mesh, mode.m, mode.n, mode.phase, mode.amplitude);
      const double expected = testing_support::total_energy<TypeParam>(moved) - reference;
      EXPECT_NEAR(result.energy_change, expected, 1e-9 * std::abs(reference)) << mode.m << " " << mode.n;
      EXPECT_GT(std::abs(result.energy_change), 1e-3);  // a real change
    }
    // Evaluating changes nothing.
    EXPECT_EQ(download_mesh(exec, sampler.batch(), 0).positions, now.mesh.positions);
  }
}

// Bonds near the upper tether bound: a steep mode stretches one past sqrt 3, a gentle one does not.
TYPED_TEST(UndulationMoves, AMoveThatBreaksATetherIsNotAllowed) {
  const TypeParam exec;
  ReplicaSetup stretched = membrane(12, 12, 1.72, 0, 1, 0.0);
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{stretched}), {});
  EXPECT_TRUE(sampler.evaluate_undulation(1, 0, 0.0, 0.01)[0].allowed);
  const TrialResult steep = sampler.evaluate_undulation(3, 3, 0.0, 0.5)[0];
  EXPECT_FALSE(steep.allowed);
  EXPECT_TRUE(std::isinf(steep.energy_change));
}

// Detailed balance, exactly: on a frozen flat mesh (no vertex moves, no flips) undulation moves
// of the modes max(|m|, |n|) <= 1 are the only moves, so the heights stay in the 8-dimensional
// span of cos(q . r) and sin(q . r) of those modes and the chain must sample exp(-E) on it. At
// kappa 50 the energy there is quadratic to 0.5 % over the sampled range (checked below), so the
// coefficients are Gaussian with covariance H^-1 (H: the Hessian of the full energy, by finite
// differences) and <E> = 8 / 2 kT. A wrong acceptance (exp(-dE / 2), say) doubles every variance.
TYPED_TEST(UndulationMoves, SampleTheBoltzmannDistributionOfTheModesTheyMove) {
  const TypeParam exec;
  ReplicaSetup flat = membrane(12, 12, 1.3, 0, 1, 0.0);
  flat.parameters.kappa = 50.0;
  const int n = flat.mesh.vertex_count();
  const double two_pi = 6.283185307179586;
  std::vector<std::vector<double>> basis;  // 8 functions on the vertices
  for (int index = 0; index < 4; ++index) {
    const int m = index == 0 ? 0 : 1, k = index == 0 ? 1 : index - 2;  // (0,1), (1,-1), (1,0), (1,1)
    std::vector<double> c(n), s(n);
    for (int v = 0; v < n; ++v) {
      const auto& p = flat.mesh.positions[v];
      const double phase = two_pi * (m * p[0] / flat.mesh.box.length[0] + k * p[1] / flat.mesh.box.length[1]);
      c[v] = std::cos(phase);
      s[v] = std::sin(phase);
    }
    basis.push_back(c);
    basis.push_back(s);
  }
  const int d = static_cast<int>(basis.size());
  auto energy_at = [&](const Eigen::VectorXd& a) {
    ReplicaSetup moved = flat;
    for (int v = 0; v < n; ++v)
      for (int i = 0; i < d; ++i) moved.mesh.positions[v][2] += a(i) * basis[i][v];
    return testing_support::total_energy<TypeParam>(moved);
  };
  // Hessian by central differences (E(0) = 0 on the flat mesh).
  const double h = 0.01;
  Eigen::MatrixXd hessian(d, d);
  for (int i = 0; i < d; ++i)
    for (int j = 0; j < d; ++j) {
      Eigen::VectorXd pp = Eigen::VectorXd::Zero(d), pm = pp, mp = pp, mm = pp;
      pp(i) += h, pp(j) += h, pm(i) += h, pm(j) -= h, mp(i) -= h, mp(j) += h, mm(i) -= h, mm(j) -= h;
      hessian(i, j) = (energy_at(pp) - energy_at(pm) - energy_at(mp) + energy_at(mm)) / (4 * h * h);
    }
  const Eigen::MatrixXd covariance = hessian.inverse();
  // The quadratic form holds along each axis out to 2.5 standard deviations.
  for (int i = 0; i < d; ++i) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(d);
    a(i) = 2.5 * std::sqrt(covariance(i, i));
    EXPECT_NEAR(energy_at(a), 0.5 * a.dot(hessian * a), 0.005 * 0.5 * a.dot(hessian * a)) << "axis " << i;
  }
  // Least-squares coefficients of the heights in the basis.
  Eigen::MatrixXd b(n, d);
  for (int v = 0; v < n; ++v)
    for (int i = 0; i < d; ++i) b(v, i) = basis[i][v];
  const Eigen::MatrixXd projector = (b.transpose() * b).inverse() * b.transpose();

  SamplerSettings settings;
  settings.seed = 77;
  settings.vertex_moves_per_vertex = 0;
  settings.link_flips_per_vertex = 0;
  settings.undulation_moves = 4;
  settings.undulation_max_mode = 1;
  settings.undulation_amplitude = 1.0;
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{flat}), settings);
  sampler.run(200);
  const int samples = 4000;
  std::vector<std::vector<double>> squares(d);
  std::vector<double> energies;
  double largest_residual = 0;
  for (int sample = 0; sample < samples; ++sample) {
    sampler.run(2);
    const Mesh mesh = download_mesh(exec, sampler.batch(), 0);
    Eigen::VectorXd z(n);
    for (int v = 0; v < n; ++v) z(v) = mesh.positions[v][2];
    const Eigen::VectorXd a = projector * z;
    largest_residual = std::max(largest_residual, (z - b * a).cwiseAbs().maxCoeff());
    for (int i = 0; i < d; ++i) squares[i].push_back(a(i) * a(i));
    energies.push_back(
        Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sampler.batch().total_energy)(0));
  }
  EXPECT_LT(largest_residual, 1e-9);  // the heights never leave the span
  const MoveStatistics stats = sampler.statistics();
  EXPECT_GT(stats.acceptance(0, undulation_attempts), 0.2);
  EXPECT_LT(stats.acceptance(0, undulation_attempts), 0.9);
  auto mean_and_error = [](const std::vector<double>& x) {
    double mean = 0, square = 0;
    for (double v : x) mean += v / x.size();
    for (double v : x) square += (v - mean) * (v - mean) / x.size();
    return std::pair<double, double>{mean, std::sqrt(square * statistical_inefficiency(x) / x.size())};
  };
  for (int i = 0; i < d; ++i) {
    const auto [variance, error] = mean_and_error(squares[i]);
    EXPECT_LT(error, 0.1 * covariance(i, i)) << "coefficient " << i << ": the test must resolve it";
    EXPECT_LT(std::abs(variance - covariance(i, i)), 4 * error)
        << "coefficient " << i << ": <a^2> " << variance << " +- " << error << ", expected "
        << covariance(i, i);
  }
  const auto [energy, energy_error] = mean_and_error(energies);
  EXPECT_LT(std::abs(energy - 0.5 * d), 4 * energy_error + 0.005 * 0.5 * d)
      << "<E> " << energy << " +- " << energy_error << ", equipartition " << 0.5 * d;
}

// Serial and this backend, one batch and replicas alone: the same bits with undulation moves.
TYPED_TEST(UndulationMoves, SameBitsAsSerialAndAsReplicasAlone) {
  std::vector<ReplicaSetup> setups;
  for (int r = 0; r < 3; ++r) {
    ReplicaSetup s = membrane(12, 12, 1.25 + 0.05 * r, 3 + r, 7 + r);
    s.parameters.field_cutoff = r == 1 ? 3.0 : 0.0;
    s.replica_id = 20 + r;
    setups.push_back(s);
  }
  SamplerSettings settings;
  settings.seed = 31;
  settings.undulation_moves = 2;
  settings.energy_check_interval = 50;
  settings.energy_tolerance = 1e-11;
  auto run = [&](auto exec, const std::vector<ReplicaSetup>& replicas) {
    Sampler<decltype(exec)> sampler(exec, make_replica_batch(exec, replicas), settings);
    sampler.run(200);
    if (settings.undulation_moves > 0) EXPECT_GT(sampler.statistics().count(0, undulation_accepts), 20);
    return testing_support::state_hash(exec, sampler.batch());
  };
  const std::uint64_t here = run(TypeParam(), setups);
  EXPECT_EQ(here, run(Kokkos::Serial(), setups));
  testing_support::expect_replicas_alone_as_in_batch<TypeParam>(setups, settings, 200);
  const TypeParam exec;
  // One replica on a team of two threads (the caches of an accepted move shared among them).
  auto alone_hash = [&](int team_size) {
    SamplerSettings s = settings;
    s.team_size = team_size;
    Sampler<TypeParam> alone(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setups[0]}), s);
    alone.run(200);
    return testing_support::state_hash(exec, alone.batch());
  };
  EXPECT_EQ(alone_hash(1), alone_hash(2));
  settings.undulation_moves = 0;
  EXPECT_NE(here, run(TypeParam(), setups));  // the moves do move
}

}  // namespace
}  // namespace memtube
