// Detailed balance on exactly solvable cases: protein fields hopping on a frozen membrane must
// visit site configurations with the Boltzmann weights of the full energy (chi-square at a fixed
// seed), for one field and for two (exclusion included), and for one field whose exchanges run
// on a 4 x 4 protein checkerboard with teams of two threads.
#include <cmath>
#include <map>

#include "sampler_fixture.hpp"

namespace memtube {
namespace {

template <class Space>
class DetailedBalance : public ::testing::Test {};
TYPED_TEST_SUITE(DetailedBalance, testing_support::ExecutionSpaces);

// Chi-square statistic of observed counts against expected probabilities; bins with an expected
// count below 5 are pooled. Returns (chi2, degrees of freedom).
std::pair<double, int> chi_square(const std::vector<double>& observed, const std::vector<double>& probability,
                                  double samples) {
  double chi2 = 0, pooled_observed = 0, pooled_expected = 0;
  int bins = 0;
  for (std::size_t i = 0; i < observed.size(); ++i) {
    const double expected = probability[i] * samples;
    if (expected < 5) {
      pooled_observed += observed[i];
      pooled_expected += expected;
      continue;
    }
    chi2 += (observed[i] - expected) * (observed[i] - expected) / expected;
    ++bins;
  }
  if (pooled_expected > 0) {
    chi2 += (pooled_observed - pooled_expected) * (pooled_observed - pooled_expected) / pooled_expected;
    ++bins;
  }
  return {chi2, bins - 1};
}

// Upper 0.1% point of chi-square with k degrees of freedom (Wilson-Hilferty).
double chi_square_critical(int k) {
  const double z = 3.0902;  // standard normal, one-sided 0.001
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1 - a + z * std::sqrt(a), 3);
}

// Runs Kawasaki exchanges only (vertices and links frozen) and compares the histogram of field
// configurations with exp(-E) from full recomputations of every configuration. `teleport_strength`
// >= 0: the first field is instead a staged-insertion test field of that strength moved only by
// teleports (the others stay put). `cell_width` > 0: fields cut off at 1.5, cells that wide
// (the protein phase on the checkerboard, teams of two), exchanges and teleports together.
template <class Space>
void check_boltzmann_occupancy(int nx, int ny, int fields, std::uint64_t seed, Real teleport_strength = -1,
                               Real cell_width = 0) {
  ReplicaSetup frozen = testing_support::membrane(nx, ny, 1.3, 0, 17, 0.35);
  frozen.parameters.kappa = 4.0;
  frozen.parameters.c0 = 0.4;
  frozen.parameters.epsilon2 = 1.5;
  const bool checkerboard = cell_width > 0;
  if (checkerboard) frozen.parameters.field_cutoff = 1.5;
  const int n = nx * ny;
  // Every configuration (sorted site tuple) and its energy.
  std::vector<std::vector<int>> configurations;
  if (fields == 1) {
    for (int a = 0; a < n; ++a) configurations.push_back({a});
  } else {
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) configurations.push_back({a, b});
    }
  }
  std::vector<ReplicaSetup> each;
  const bool teleports = teleport_strength >= 0;
  if (teleports) {
    frozen.protein_strengths.assign(fields, 1.0);
    frozen.protein_strengths[0] = teleport_strength;
    frozen.test_field = 0;
  }
  for (const auto& c : configurations) {
    ReplicaSetup s = frozen;
    s.protein_vertices = c;
    each.push_back(s);
  }
  const HostGeometry energies = testing_support::geometry_of<Space>(each);
  double lowest = energies.total_energy[0], highest = lowest;
  for (const Real e : energies.total_energy) {
    lowest = std::min(lowest, e);
    highest = std::max(highest, e);
  }
  ASSERT_GT(highest - lowest, 2.0) << "the test needs configurations of clearly different energy";
  ASSERT_LT(highest - lowest, 8.0) << "... but all of them visited";
  std::vector<double> probability(configurations.size());
  double norm = 0;
  for (std::size_t i = 0; i < probability.size(); ++i)
    norm += probability[i] = std::exp(-(energies.total_energy[i] - lowest));
  for (auto& p : probability) p /= norm;
  std::map<std::vector<int>, int> index;
  for (std::size_t i = 0; i < configurations.size(); ++i) index[configurations[i]] = static_cast<int>(i);

  ReplicaSetup start = frozen;
  start.protein_vertices = configurations[configurations.size() / 2];
  SamplerSettings settings;
  settings.seed = seed;
  settings.vertex_moves_per_vertex = 0;
  settings.link_flips_per_vertex = 0;
  settings.host_moves_per_protein = 0;
  settings.protein_exchanges_per_vertex = teleports && !checkerboard ? 0.0 : 1.0;
  settings.test_field_teleports = teleports ? 3.0 : 0.0;
  settings.energy_check_interval = 1000;
  if (checkerboard) {
    settings.auto_cell_width = cell_width;
    settings.team_size = 2;
  }
  const Space exec;
  Sampler<Space> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{start}), settings);
  if (checkerboard) {
    ASSERT_EQ(sampler.decomposition()[0].protein_checkerboard, 1);
    ASSERT_EQ(sampler.decomposition()[0].cells_x, 4);
  }
  const int samples = 6000, thinning = 4;
  std::vector<double> observed(configurations.size(), 0.0);
  sampler.run(200);
  for (int s = 0; s < samples; ++s) {
    sampler.run(thinning);
    auto sites = download_proteins(exec, sampler.batch(), 0);
    std::sort(sites.begin(), sites.end());
    observed[index.at(sites)] += 1;
  }
  const auto [chi2, dof] = chi_square(observed, probability, samples);
  EXPECT_LT(chi2, chi_square_critical(dof)) << "chi2 = " << chi2 << " with " << dof << " degrees of freedom";
  EXPECT_GT(chi2, 0.2 * dof) << "suspiciously perfect agreement";
}

TYPED_TEST(DetailedBalance, OneFieldVisitsSitesWithBoltzmannWeights) {
  check_boltzmann_occupancy<TypeParam>(6, 6, 1, 314);
}

// The teleports of a test field (a uniformly drawn target, occupied ones rejected) at an
// intermediate coupling: the same Boltzmann weights, now of E at lambda = 0.9.
TYPED_TEST(DetailedBalance, TeleportsOfATestFieldVisitSitesWithBoltzmannWeights) {
  check_boltzmann_occupancy<TypeParam>(6, 6, 1, 271, 0.9);
}

// Exchanges in the four cells of a colour at once (the teleports, serial, mix the 672 sites fast).
TYPED_TEST(DetailedBalance, ExchangesOnTheProteinCheckerboardKeepBoltzmannWeights) {
  check_boltzmann_occupancy<TypeParam>(24, 28, 1, 1618, 1.0, 7.5);
}

TYPED_TEST(DetailedBalance, TwoFieldsVisitPairsWithBoltzmannWeights) {
  check_boltzmann_occupancy<TypeParam>(4, 4, 2, 2718);
}

}  // namespace
}  // namespace memtube
