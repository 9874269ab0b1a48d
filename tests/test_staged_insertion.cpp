// Staged insertion: the couplings (a, b) of a test field give its energy at every lambda, and
// windows sampled with teleports plus MBAR reproduce the exact mu_ex of a frozen membrane.
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include "memtube/mbar.hpp"
#include "memtube/staged_estimate.hpp"
#include "memtube/staged_insertion.hpp"
#include "memtube/widom_insertion.hpp"
#include "memtube/window_exchange.hpp"
#include "sampler_fixture.hpp"

namespace memtube {
namespace {

using testing_support::membrane;

template <class Space>
class StagedInsertion : public ::testing::Test {};
TYPED_TEST_SUITE(StagedInsertion, testing_support::ExecutionSpaces);

// E(lambda') - E(0) = lambda'^2 a - 2 lambda' b on a fluctuating membrane with six other fields.
TYPED_TEST(StagedInsertion, CouplingsGiveTheEnergyAtEveryLambda) {
  const TypeParam exec;
  ReplicaSetup setup = membrane(12, 12, 1.3, 7, 5, 0.1);
  setup.protein_strengths.assign(7, 1.0);
  setup.protein_strengths[6] = 0.4;
  setup.test_field = 6;
  SamplerSettings settings;
  settings.seed = 3;
  settings.test_field_teleports = 2;
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setup}), settings);
  sampler.run(200);
  EXPECT_GT(sampler.statistics().count(0, teleport_accepts), 0);
  const TestFieldSample sample = test_field_sample(exec, sampler.batch());
  ReplicaSetup now = setup;
  now.mesh = download_mesh(exec, sampler.batch(), 0);
  now.protein_vertices = download_proteins(exec, sampler.batch(), 0);
  now.protein_strengths[6] = 0.0;
  const double base = testing_support::total_energy<TypeParam>(now);
  for (double lambda : {0.3, 0.4, 0.7, 1.0}) {
    now.protein_strengths[6] = lambda;
    const double expected = testing_support::total_energy<TypeParam>(now) - base;
    EXPECT_NEAR(window_energy(sample.a[0], sample.b[0], lambda), expected, 1e-9 * std::abs(base)) << lambda;
  }
  EXPECT_GT(sample.a[0], 10.0);  // a real field, not an empty sum
  // The tubular fraction at a cut inside the membrane's curvature range equals a host count.
  const HostGeometry g = download_geometry(exec, sampler.batch());
  const Real cut = 0.05;
  int above = 0;
  for (Real h : g.mean_curvature) above += h >= cut;
  const TestFieldSample tagged = test_field_sample(exec, sampler.batch(), cut);
  EXPECT_DOUBLE_EQ(tagged.tubular_fraction[0], static_cast<double>(above) / g.vertex_count);
  EXPECT_GT(above, 0);
  EXPECT_LT(above, g.vertex_count);
}

// A frozen rough membrane with only the test field: Z(lambda) = sum over sites, so the exact
// mu_ex = -ln <exp(-dH)> over all N sites. Windows at 8 couplings (4 independent replicas each),
// the test field moved by teleports, MBAR over the (a, b) samples.
TYPED_TEST(StagedInsertion, WindowsAndMbarGiveTheExactMuOfAFrozenMembrane) {
  const TypeParam exec;
  ReplicaSetup frozen = membrane(12, 12, 1.3, 0, 9, 0.25);
  const int n = frozen.mesh.vertex_count();
  // Exact reference: the Widom energy at every site of the frozen state.
  std::vector<int> all_sites(n);
  std::vector<ReplicaSetup> copies(n, frozen);
  for (int s = 0; s < n; ++s) all_sites[s] = s;
  const auto reference_batch = make_replica_batch(exec, copies);
  compute_geometry(exec, reference_batch);
  const std::vector<Real> cost = insertion_energies(exec, reference_batch, all_sites);
  double lowest = cost[0];
  for (double c : cost) lowest = std::min(lowest, c);
  double sum = 0;
  for (double c : cost) sum += std::exp(-(c - lowest));
  const double exact = lowest - std::log(sum / n);

  const int windows = 8, per_window = 4;
  std::vector<ReplicaSetup> replicas;
  std::vector<double> lambdas;
  for (int k = 0; k < windows; ++k) lambdas.push_back(static_cast<double>(k) / (windows - 1));
  for (int k = 0; k < windows; ++k)
    for (int i = 0; i < per_window; ++i) {
      ReplicaSetup w = frozen;
      w.protein_vertices = {(37 * (k * per_window + i) + 11) % n};
      w.protein_strengths = {lambdas[k]};
      w.test_field = 0;
      w.replica_id = k * per_window + i;
      replicas.push_back(w);
    }
  SamplerSettings settings;
  settings.seed = 77;
  settings.vertex_moves_per_vertex = 0;
  settings.link_flips_per_vertex = 0;
  settings.host_moves_per_protein = 0;
  settings.protein_exchanges_per_vertex = 0.5;
  settings.test_field_teleports = 4;
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, replicas), settings);
  sampler.run(50);
  const int samples = 300;
  // a, b per (replica, sample)
  std::vector<std::vector<double>> a(replicas.size()), b(replicas.size());
  for (int s = 0; s < samples; ++s) {
    sampler.run(3);
    const TestFieldSample t = test_field_sample(exec, sampler.batch());
    for (std::size_t r = 0; r < replicas.size(); ++r) {
      a[r].push_back(t.a[r]);
      b[r].push_back(t.b[r]);
    }
  }
  // MBAR from the replicas `members` (one per window each): mu = f(1) - f(0).
  auto staged_mu = [&](const std::vector<int>& members, double* overlap = nullptr) {
    std::vector<int> counts;
    std::vector<double> pa, pb;
    for (int k = 0; k < windows; ++k) {
      int count = 0;
      for (int r : members)
        if (r / per_window == k) {
          pa.insert(pa.end(), a[r].begin(), a[r].end());
          pb.insert(pb.end(), b[r].begin(), b[r].end());
          count += samples;
        }
      counts.push_back(count);
    }
    Eigen::MatrixXd u(windows, pa.size());
    for (int k = 0; k < windows; ++k)
      for (std::size_t m = 0; m < pa.size(); ++m) u(k, m) = window_energy(pa[m], pb[m], lambdas[k]);
    const MbarResult result = solve_mbar(u, counts);
    EXPECT_TRUE(result.converged);
    if (overlap) *overlap = smallest_neighbour_overlap(result);
    return result.free_energies(windows - 1);
  };
  std::vector<int> everyone;
  for (std::size_t r = 0; r < replicas.size(); ++r) everyone.push_back(static_cast<int>(r));
  double overlap = 0;
  const double pooled = staged_mu(everyone, &overlap);
  std::vector<double> independent;
  for (int i = 0; i < per_window; ++i) {
    std::vector<int> one;
    for (int k = 0; k < windows; ++k) one.push_back(k * per_window + i);
    independent.push_back(staged_mu(one));
  }
  double mean = 0, square = 0;
  for (double m : independent) mean += m / per_window;
  for (double m : independent) square += (m - mean) * (m - mean);
  const double error = std::sqrt(square / (per_window - 1) / per_window);  // of the pooled value
  EXPECT_NEAR(pooled, exact, std::max(4 * error, 0.05)) << "exact " << exact << ", error " << error;
  EXPECT_LT(error, 0.5);
  EXPECT_GT(overlap, 0.03);
  EXPECT_GT(exact, 20.0);  // a field that costs energy, so the test can fail
}

}  // namespace
}  // namespace memtube

namespace memtube {
namespace {

// Replica exchange alone (nothing else moves): three frozen replicas, each test field on its own
// site, exchange their three couplings. The labels must visit the 6 permutations pi with
// P(pi) ~ exp(-sum_i u_{lambda_pi(i)}(x_i)) (chi-square at a fixed seed).
TYPED_TEST(StagedInsertion, WindowExchangesVisitPermutationsWithBoltzmannWeights) {
  const TypeParam exec;
  const ReplicaSetup frozen = testing_support::membrane(8, 8, 1.3, 0, 21, 0.3);
  const std::vector<double> lambdas{0.2, 0.5, 0.8};
  std::vector<ReplicaSetup> replicas;
  for (int i = 0; i < 3; ++i) {
    ReplicaSetup w = frozen;
    w.parameters.kappa = 5.0;  // couplings of a few kT: every permutation is visited
    w.protein_vertices = {5 + 17 * i};
    w.protein_strengths = {lambdas[i]};
    w.test_field = 0;
    replicas.push_back(w);
  }
  const auto batch = make_replica_batch(exec, replicas);
  compute_geometry(exec, batch);
  const TestFieldSample couplings = test_field_sample(exec, batch);
  std::vector<std::vector<int>> permutations{{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                             {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  std::vector<double> probability;
  double norm = 0;
  for (const auto& pi : permutations) {  // pi[i]: window of replica i
    double u = 0;
    for (int i = 0; i < 3; ++i) u += window_energy(couplings.a[i], couplings.b[i], lambdas[pi[i]]);
    probability.push_back(std::exp(-u));
    norm += probability.back();
  }
  for (double& p : probability) p /= norm;
  double smallest = 1;
  for (double p : probability) smallest = std::min(smallest, p);
  ASSERT_GT(smallest, 0.01) << "the test needs every permutation visited";
  ASSERT_LT(smallest, 0.12) << "... and clearly different weights";
  std::vector<WindowLadder> ladders{WindowLadder(lambdas, {0, 1, 2}, 0)};
  std::vector<double> observed(permutations.size(), 0.0);
  const int events = 40000, thinning = 20;  // thinned well beyond the label correlation time
  for (int e = 0; e < events; ++e) {
    exchange_windows(exec, batch, ladders, 99, e);
    if (e % thinning != thinning - 1) continue;
    std::vector<int> pi(3);
    for (int k = 0; k < 3; ++k) pi[ladders[0].replica_of_window[k]] = k;
    for (std::size_t p = 0; p < permutations.size(); ++p)
      if (permutations[p] == pi) observed[p] += 1;
  }
  const double samples = events / thinning;
  double chi2 = 0;
  for (std::size_t p = 0; p < permutations.size(); ++p) {
    const double expected = probability[p] * samples;
    chi2 += (observed[p] - expected) * (observed[p] - expected) / expected;
  }
  EXPECT_LT(chi2, 20.5) << "chi2 over 5 degrees of freedom";  // 0.1 % point of chi2(5)
  EXPECT_GT(chi2, 0.2);                                       // not suspiciously perfect
  // The couplings in the batch follow the labels, and the caches are a full recomputation.
  const TestFieldSample after = test_field_sample(exec, batch);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(after.a[i], couplings.a[i]);
  EXPECT_GT(ladders[0].acceptance(0), 0.05);
  EXPECT_GT(ladders[0].acceptance(1), 0.05);
  std::int64_t trips = 0;
  for (auto t : ladders[0].round_trips) trips += t;
  EXPECT_GT(trips, 100);
}

}  // namespace
}  // namespace memtube

namespace memtube {
namespace {

// The lambda = 0 window is Widom's ensemble: on the same frozen configuration (five other fields),
// its reweighting factor to lambda = 1, exp(-(a - 2 b)), is Widom's insertion weight exp(-dH) at
// the test field's site, site by site.
TYPED_TEST(StagedInsertion, LambdaZeroWindowReproducesWidomWeights) {
  const TypeParam exec;
  const ReplicaSetup frozen = testing_support::membrane(12, 12, 1.3, 5, 13, 0.2);
  const int n = frozen.mesh.vertex_count();
  std::vector<int> sites;
  for (int v = 1; v < n && sites.size() < 24; v += 7)
    if (std::find(frozen.protein_vertices.begin(), frozen.protein_vertices.end(), v) ==
        frozen.protein_vertices.end())
      sites.push_back(v);
  const auto plain = make_replica_batch(exec, std::vector<ReplicaSetup>(sites.size(), frozen));
  compute_geometry(exec, plain);
  const std::vector<Real> widom = insertion_energies(exec, plain, sites);
  std::vector<ReplicaSetup> windows;
  for (int site : sites) {
    ReplicaSetup w = frozen;
    w.protein_vertices.push_back(site);
    w.protein_strengths.assign(w.protein_vertices.size(), 1.0);
    w.protein_strengths.back() = 0.0;
    w.test_field = static_cast<int>(w.protein_vertices.size()) - 1;
    windows.push_back(w);
  }
  const auto batch = make_replica_batch(exec, windows);
  compute_geometry(exec, batch);
  const TestFieldSample sample = test_field_sample(exec, batch);
  double spread = 0;
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const double staged =
        window_energy(sample.a[i], sample.b[i], 1.0) - window_energy(sample.a[i], sample.b[i], 0.0);
    EXPECT_NEAR(staged, widom[i], 1e-9 * std::abs(widom[i])) << "site " << sites[i];
    spread = std::max(spread, std::abs(widom[i] - widom[0]));
  }
  EXPECT_GT(spread, 1.0);  // the sites differ, so a mix-up of sites would fail
}

// A staged ladder (teleports, other fields, replica exchange every 5 steps) gives the same bits
// on this backend at any thread count as on Serial.
TYPED_TEST(StagedInsertion, LadderIsBitwiseTheSameAsOnSerial) {
  const std::vector<double> lambdas{0.0, 0.4, 1.0};
  std::vector<ReplicaSetup> setups;
  for (int k = 0; k < 3; ++k) {
    ReplicaSetup w = testing_support::membrane(10, 10, 1.3, 3, 40 + k, 0.1);
    w.parameters.c0 = 0.2;  // couplings of a few kT: exchanges are accepted
    w.protein_vertices.push_back(50 + k);
    w.protein_strengths = {1, 1, 1, lambdas[k]};
    w.test_field = 3;
    w.replica_id = k;
    setups.push_back(w);
  }
  SamplerSettings settings;
  settings.seed = 8;
  settings.test_field_teleports = 3;
  auto run = [&](const auto& exec) {
    using Space = std::decay_t<decltype(exec)>;
    Sampler<Space> sampler(exec, make_replica_batch(exec, setups), settings);
    std::vector<WindowLadder> ladders{WindowLadder(lambdas, {0, 1, 2}, 0)};
    for (int e = 0; e < 40; ++e) {
      sampler.run(5);
      exchange_windows(exec, sampler.batch(), ladders, settings.seed, e);
    }
    std::vector<double> state;
    for (int r = 0; r < 3; ++r) {
      for (const auto& p : download_mesh(exec, sampler.batch(), r).positions)
        state.insert(state.end(), p.begin(), p.end());
      for (int v : download_proteins(exec, sampler.batch(), r)) state.push_back(v);
    }
    const TestFieldSample t = test_field_sample(exec, sampler.batch());
    state.insert(state.end(), t.a.begin(), t.a.end());
    state.insert(state.end(), t.b.begin(), t.b.end());
    for (int r : ladders[0].replica_of_window) state.push_back(r);
    for (auto a : ladders[0].accepts) state.push_back(static_cast<double>(a));
    return state;
  };
  const std::vector<double> here = run(TypeParam());
  const std::vector<double> serial = run(Kokkos::Serial());
  ASSERT_EQ(here.size(), serial.size());
  EXPECT_TRUE(here == serial);
  // Exchanges happened, so the comparison covers them.
  EXPECT_GT(here.back() + here[here.size() - 2], 0);
}

}  // namespace
}  // namespace memtube

namespace memtube {
namespace {

// Done-means 1 of the staged-insertion issue: a frozen flat membrane (no membrane moves, test
// field only) gives through the estimator of `memtube analyze` mu_ex = (pi/2) kappa C0^2 eps^2
// = 126.67 (kappa 20, C0 0.8, eps^2 6.3; the lattice sum is within 2e-4 of it) with an error
// below 0.5 kT, and the windows overlap.
TYPED_TEST(StagedInsertion, FrozenFlatMembraneGivesTheContinuumMu) {
  const TypeParam exec;
  const ReplicaSetup flat = testing_support::membrane(30, 30, 1.3, 0, 1, 0.0);
  const int n = flat.mesh.vertex_count();
  const std::vector<double> lambdas{0,    0.06, 0.13, 0.2,  0.28, 0.36, 0.44,
                                    0.52, 0.6,  0.68, 0.76, 0.84, 0.92, 1};
  const int K = static_cast<int>(lambdas.size());
  std::vector<ReplicaSetup> replicas;
  std::vector<WindowLadder> ladders;
  for (int l = 0; l < 2; ++l) {
    std::vector<int> members;
    for (int k = 0; k < K; ++k) {
      ReplicaSetup w = flat;
      w.protein_vertices = {(101 * (l * K + k) + 7) % n};
      w.protein_strengths = {lambdas[k]};
      w.test_field = 0;
      w.replica_id = l * K + k;
      members.push_back(static_cast<int>(replicas.size()));
      replicas.push_back(w);
    }
    ladders.emplace_back(lambdas, members, static_cast<std::uint32_t>(l));
  }
  SamplerSettings settings;
  settings.seed = 126;
  settings.vertex_moves_per_vertex = 0;
  settings.link_flips_per_vertex = 0;
  settings.test_field_teleports = 2;
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, replicas), settings);
  std::vector<std::vector<StagedSample>> series(replicas.size());
  for (int s = 0; s < 60; ++s) {
    sampler.run(2);
    exchange_windows(exec, sampler.batch(), ladders, settings.seed, s);
    const TestFieldSample t = test_field_sample(exec, sampler.batch());
    for (const WindowLadder& ladder : ladders)
      for (int k = 0; k < K; ++k) {
        const int r = ladder.replica_of_window[k];
        series[r].push_back({k, t.a[r], t.b[r], t.host_curvature[r], 0.0});
      }
  }
  const StagedEstimate e = staged_insertion_estimate(series, lambdas, n, 0);
  const double continuum = 3.14159265358979 / 2 * 20 * 0.8 * 0.8 * 6.3;
  EXPECT_NEAR(e.mu_ex, continuum, 2e-4 * continuum);
  // On a frozen flat membrane the samples differ only by the lattice sites the test field visits
  // (measured: error 0.005 kT, overlap within 2e-6 of 1/K, all windows alike). A membrane that
  // moves gives errors of 0.1-1 kT and overlaps far from uniform: both checks would fail.
  EXPECT_LT(e.mu_ex_err, 1e-4 * continuum);
  EXPECT_NEAR(e.smallest_overlap, 1.0 / K, 1e-4);
  EXPECT_EQ(e.exclusion, 0.0);
}

}  // namespace
}  // namespace memtube
