// Widom insertion: exact flat-membrane value, zero coupling, occupancy, batching, numerics.
#include <cmath>
#include <random>

#include "memtube/widom.hpp"
#include "memtube/widom_insertion.hpp"
#include "sampler_fixture.hpp"

namespace memtube {
namespace {

template <class Space>
class Widom : public ::testing::Test {};
TYPED_TEST_SUITE(Widom, testing_support::ExecutionSpaces);

template <class Space>
ReplicaBatch<Space> flat_batch(const Space& exec, Real c0, std::vector<int> proteins) {
  LatticeSpec spec;
  spec.link_length = 1.3;
  ReplicaSetup s{build_hexagonal_lattice(spec), MembraneParameters{}, std::move(proteins)};
  s.parameters.c0 = c0;
  auto batch = make_replica_batch(exec, std::vector<ReplicaSetup>{s, s});
  compute_geometry(exec, batch);
  return batch;
}

TYPED_TEST(Widom, FlatMembraneCostsTheContinuumFieldEnergy) {
  const TypeParam exec;
  const auto batch = flat_batch(exec, 0.8, {});
  const WidomSample sample = widom_sample(exec, batch, 5, 100, 0, 20);
  const double exact = kPi / 2 * 20 * 0.8 * 0.8 * 6.3;  // m_v = 0: dH = sum (kappa/2) A h^2
  WidomSettings settings;
  WidomAccumulator accumulator(settings);
  for (int i = 0; i < 40; ++i) {
    EXPECT_NEAR(sample.energy[i] / exact, 1.0, 2e-4);
    EXPECT_EQ(sample.occupied[i], 0);
    EXPECT_NEAR(sample.site_curvature[i], 0.0, 1e-12);
    accumulator.add(settings, sample.energy[i], sample.site_curvature[i], sample.occupied[i]);
  }
  EXPECT_NEAR(accumulator.overall.excess_chemical_potential() / exact, 1.0, 2e-4);
  EXPECT_NEAR(accumulator.overall.effective_sample_size(), 40.0, 1e-6);
  EXPECT_EQ(accumulator.planar.insertions, 40);
  EXPECT_EQ(accumulator.tubular.insertions, 0);
  // Sites of one replica are distinct.
  std::vector<int> sites(sample.sites.begin(), sample.sites.begin() + 20);
  std::sort(sites.begin(), sites.end());
  EXPECT_EQ(std::unique(sites.begin(), sites.end()), sites.end());
}

TYPED_TEST(Widom, ZeroCouplingGivesZero) {
  const TypeParam exec;
  const auto batch = flat_batch(exec, 0.0, {});
  const WidomSample sample = widom_sample(exec, batch, 5, 100, 0, 20);
  WidomEstimate estimate;
  for (const Real e : sample.energy) {
    EXPECT_EQ(e, 0.0);
    estimate.add(e, false);
  }
  EXPECT_EQ(estimate.excess_chemical_potential(), 0.0);
}

TYPED_TEST(Widom, OccupiedSitesWeighNothingAndBatchingChangesNothing) {
  const TypeParam exec;
  // With fields present, insertion costs differ from site to site.
  const auto batch = flat_batch(exec, 0.8, {100, 465, 700});
  std::vector<int> sites = {100, 101};
  const auto at = insertion_energies(exec, batch, sites);
  const WidomSample sample = widom_sample(exec, batch, 9, 200, 3, 30);
  for (int r = 0; r < 2; ++r) {
    for (int i = 0; i < 30; ++i) {
      const int site = sample.sites[r * 30 + i];
      EXPECT_EQ(sample.occupied[r * 30 + i], site == 100 || site == 465 || site == 700);
      const auto alone = insertion_energies(exec, batch, std::vector<int>{site, site});
      EXPECT_EQ(alone[r], sample.energy[r * 30 + i]) << "batched and single insertions must agree bitwise";
    }
  }
  WidomEstimate estimate;
  estimate.add(at[0], true);
  estimate.add(at[1], false);
  EXPECT_EQ(estimate.insertions, 2);
  EXPECT_NEAR(estimate.excess_chemical_potential(), at[1] + std::log(2.0), 1e-12);  // -ln((0 + w)/2)
  // A test field next to an existing one costs more than on the bare membrane (field overlap).
  const auto far = insertion_energies(exec, flat_batch(exec, 0.8, {}), std::vector<int>{101, 101});
  EXPECT_GT(at[1], far[0]);
}

// Through the sampler's field columns an insertion with a cutoff visits only the vertices near its
// site: the same energies as the sum over all N up to the order of the sum, on a rough membrane with
// fields after some MC steps; without a cutoff the very same bits.
TYPED_TEST(Widom, InsertionsThroughFieldColumnsEqualTheFullSum) {
  const TypeParam exec;
  for (const Real cutoff : {Real(0), Real(4.3 * std::sqrt(6.3))}) {
    std::vector<ReplicaSetup> setups;
    for (int r = 0; r < 2; ++r) {
      ReplicaSetup s = testing_support::membrane(24, 24, 1.3, 6, 11 + r, 0.1);
      s.parameters.c0 = 0.8;
      s.parameters.field_cutoff = cutoff;
      s.replica_id = r;
      setups.push_back(s);
    }
    Sampler<TypeParam> sampler(exec, make_replica_batch(exec, setups), SamplerSettings{});
    sampler.run(20);
    const WidomSample full = widom_sample(exec, sampler.batch(), 5, 100, 0, 40);
    const WidomSample near = widom_sample(sampler, 5, 100, 0, 40);
    ASSERT_EQ(full.sites, near.sites);
    EXPECT_EQ(full.occupied, near.occupied);
    for (std::size_t i = 0; i < full.energy.size(); ++i) {
      if (cutoff > 0)
        EXPECT_NEAR(near.energy[i], full.energy[i], 1e-11 * (1 + std::fabs(full.energy[i]))) << i;
      else
        EXPECT_EQ(near.energy[i], full.energy[i]) << i;
    }
  }
}

TEST(WidomAccumulation, TinyWeightsAndTheCurvatureSplitIdentity) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> energy(40, 130), curvature(-0.3, 1.2);
  WidomSettings settings;
  WidomAccumulator acc(settings);
  long double direct = 0, direct_squares = 0;
  for (int i = 0; i < 5000; ++i) {
    const double e = energy(rng), h = curvature(rng);
    acc.add(settings, e, h, i % 97 == 0);
    if (i % 97 != 0) {
      direct += std::exp(static_cast<long double>(-e));
      direct_squares += std::exp(static_cast<long double>(-2 * e));
    }
  }
  const double exact = -std::log(static_cast<double>(direct / 5000.0L));
  EXPECT_NEAR(acc.overall.excess_chemical_potential(), exact, 1e-9 * exact);
  const double k = acc.overall.insertions, kp = acc.planar.insertions, kt = acc.tubular.insertions;
  EXPECT_EQ(kp + kt, k);
  const double mu = acc.overall.excess_chemical_potential();
  const double mixed = -std::log(kp / k * std::exp(-(acc.planar.excess_chemical_potential() - mu)) +
                                 kt / k * std::exp(-(acc.tubular.excess_chemical_potential() - mu))) +
                       mu;
  EXPECT_NEAR(mixed, mu, 1e-9 * mu);
  const double ess = static_cast<double>(direct * direct / direct_squares);
  EXPECT_NEAR(acc.overall.effective_sample_size(), ess, 1e-9 * ess);
  EXPECT_LT(ess, 0.05 * acc.overall.insertions);  // the lowest energies dominate
}

}  // namespace
}  // namespace memtube
