// Invariants of long runs and bitwise reproducibility of the sampler.
#include <limits>
#include <set>
#include <stdexcept>

#include "memtube/topology_validator.hpp"
#include "sampler_fixture.hpp"

namespace memtube {
namespace {

using testing_support::membrane;

template <class Space>
class SamplerRuns : public ::testing::Test {};
TYPED_TEST_SUITE(SamplerRuns, testing_support::ExecutionSpaces);

TYPED_TEST(SamplerRuns, TenThousandStepsKeepEveryInvariant) {
  const TypeParam exec;
  ReplicaSetup setup = membrane(12, 12, 1.3, 10, 5);
  SamplerSettings settings;
  settings.seed = 99;
  settings.energy_check_interval = 500;  // run() throws on drift
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setup}), settings);
  sampler.run(10000);
  EXPECT_LT(sampler.check_energy(), 1e-10);

  const Mesh mesh = download_mesh(exec, sampler.batch(), 0);
  TopologyRules rules;
  rules.check_tethers = true;
  rules.max_degree = settings.max_degree;
  const TopologyReport report = validate_topology(mesh, rules);
  EXPECT_TRUE(report.ok()) << report.summary();
  for (int u = 0; u < mesh.vertex_count(); ++u) {  // bead self-avoidance, all pairs
    for (int w = u + 1; w < mesh.vertex_count(); ++w) {
      const auto d = minimum_image_difference(mesh.box, mesh.positions[u], mesh.positions[w]);
      ASSERT_GT(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], 1.0) << u << " " << w;
    }
  }
  const auto proteins = download_proteins(exec, sampler.batch(), 0);
  ASSERT_EQ(proteins.size(), 10u);
  EXPECT_EQ(std::set<int>(proteins.begin(), proteins.end()).size(), 10u);
  EXPECT_NE(proteins, setup.protein_vertices);  // the fields did move

  const MoveStatistics stats = sampler.statistics();
  EXPECT_GT(stats.acceptance(0, vertex_attempts), 0.2);
  EXPECT_GT(stats.count(0, flip_accepts), 1000);  // the mesh is fluid
  EXPECT_GT(stats.count(0, exchange_accepts), 10);
  EXPECT_GT(stats.count(0, host_move_accepts), 1000);
  EXPECT_EQ(stats.count(0, bucket_overflows), 0);
  // N_L = 3N flip attempts and about N vertex attempts per step (field hosts move separately).
  EXPECT_EQ(stats.count(0, flip_attempts), 10000LL * 3 * 144);
  EXPECT_NEAR(static_cast<double>(stats.count(0, vertex_attempts)) / (10000.0 * 134), 1.0, 0.02);
}

// With a cutoff the field moves update only the vertices near the field (column queries): every
// cache must still equal a full recomputation (run() throws on drift) and no field is lost.
TYPED_TEST(SamplerRuns, CutoffFieldMovesKeepCachesExact) {
  const TypeParam exec;
  ReplicaSetup setup = membrane(12, 12, 1.3, 10, 8);
  setup.parameters.field_cutoff = 3.0;
  SamplerSettings settings;
  settings.seed = 41;
  settings.energy_check_interval = 100;
  settings.energy_tolerance = 1e-11;
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setup}), settings);
  sampler.run(3000);
  EXPECT_LT(sampler.check_energy(), 1e-11);
  const auto proteins = download_proteins(exec, sampler.batch(), 0);
  EXPECT_EQ(std::set<int>(proteins.begin(), proteins.end()).size(), 10u);
  const MoveStatistics stats = sampler.statistics();
  EXPECT_GT(stats.count(0, exchange_accepts), 10);
  EXPECT_GT(stats.count(0, host_move_accepts), 300);
}

// Many fields with exact sums: the field at a moved vertex sums every field, the field moves
// recompute each old contribution, and the caches stay exact.
TYPED_TEST(SamplerRuns, ManyFieldsKeepCachesExact) {
  const TypeParam exec;
  const ReplicaSetup setup = membrane(12, 12, 1.3, 40, 9);
  SamplerSettings settings;
  settings.seed = 43;
  settings.energy_check_interval = 50;
  settings.energy_tolerance = 1e-11;
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setup}), settings);
  sampler.run(300);
  EXPECT_LT(sampler.check_energy(), 1e-11);
  EXPECT_GT(sampler.statistics().count(0, vertex_accepts), 1000);
}

TYPED_TEST(SamplerRuns, SameBitsAsSerialAndAsReplicasAlone) {
  std::vector<ReplicaSetup> setups;
  for (int r = 0; r < 3; ++r) {
    ReplicaSetup s = membrane(12, 12, 1.25 + 0.05 * r, 4 + 2 * r, 7 + r);
    s.parameters.c0 = 0.5 + 0.15 * r;
    s.parameters.field_cutoff = r == 1 ? 3.0 : 0.0;  // replicas with and without field columns
    s.replica_id = 10 + r;
    setups.push_back(s);
  }
  SamplerSettings settings;
  settings.seed = 2026;
  settings.energy_check_interval = 100;
  auto final_hash = [&](auto exec, const std::vector<ReplicaSetup>& replicas) {
    Sampler<decltype(exec)> sampler(exec, make_replica_batch(exec, replicas), settings);
    sampler.run(300);
    return testing_support::state_hash(exec, sampler.batch());
  };
  const std::uint64_t here = final_hash(TypeParam(), setups);
  EXPECT_EQ(here, final_hash(Kokkos::Serial(), setups));
  // The batch hash equals the hash of the three replicas run one at a time, chained.
  const TypeParam exec;
  std::vector<ReplicaSetup> reordered = {setups[0], setups[1], setups[2]};
  Sampler<TypeParam> batch_sampler(exec, make_replica_batch(exec, reordered), settings);
  batch_sampler.run(300);
  for (int r = 0; r < 3; ++r) {
    Sampler<TypeParam> alone(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setups[r]}), settings);
    alone.run(300);
    const Mesh a = download_mesh(exec, alone.batch(), 0), b = download_mesh(exec, batch_sampler.batch(), r);
    EXPECT_EQ(a.positions, b.positions) << "replica " << r;
    EXPECT_EQ(a.rings, b.rings) << "replica " << r;
    EXPECT_EQ(download_proteins(exec, alone.batch(), 0), download_proteins(exec, batch_sampler.batch(), r));
  }
  // A different seed gives a different trajectory.
  settings.seed = 2027;
  EXPECT_NE(here, final_hash(TypeParam(), setups));
}

TYPED_TEST(SamplerRuns, FailsLoudlyOnBadStates) {
  const TypeParam exec;
  // A mesh that breaks the tether bounds is refused before any work.
  ReplicaSetup stretched = membrane(12, 12, 1.3, 0, 1);
  stretched.mesh.positions[20][2] = 2.0;
  EXPECT_THROW(Sampler<TypeParam>(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{stretched}), {}),
               std::invalid_argument);
  // A non-finite energy stops the run at the next check, naming the replica.
  ReplicaSetup broken = membrane(12, 12, 1.3, 2, 1);
  broken.parameters.kappa = std::numeric_limits<Real>::quiet_NaN();
  SamplerSettings settings;
  settings.energy_check_interval = 5;
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{broken}), settings);
  try {
    sampler.run(10);
    FAIL() << "a NaN energy must stop the run";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("not finite"), std::string::npos) << error.what();
  }
  // Settings out of range are refused.
  for (auto spoil : {+[](SamplerSettings& s) { s.max_degree = kMaxDegree + 1; },
                     +[](SamplerSettings& s) { s.bead_bucket_capacity = 0; },
                     +[](SamplerSettings& s) { s.bead_bucket_capacity = kMaxBeadBucketCapacity + 1; }}) {
    SamplerSettings bad;
    spoil(bad);
    EXPECT_THROW(
        Sampler<TypeParam>(
            exec, make_replica_batch(exec, std::vector<ReplicaSetup>{membrane(12, 12, 1.3, 0, 1)}), bad),
        std::invalid_argument);
  }
}

// A vertex move into a full bead-grid bucket would be rejected while its reverse is not: the run
// must stop with that reason, never reject it silently (even with the energy checks off). One
// bead per bucket: the lattice fits (rows 1.13 apart, buckets 1.04 wide), the first move into an
// occupied bucket stops it.
TYPED_TEST(SamplerRuns, AMoveIntoAFullBucketStopsTheRun) {
  const TypeParam exec;
  SamplerSettings settings;
  settings.bead_bucket_capacity = 1;
  settings.energy_check_interval = 0;
  settings.vertex_step = 0.3;
  Sampler<TypeParam> sampler(
      exec, make_replica_batch(exec, std::vector<ReplicaSetup>{membrane(12, 12, 1.3, 0, 1)}), settings);
  try {
    sampler.run(20);
    FAIL() << "a move into a full bucket must stop the run";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("full bead-grid bucket"), std::string::npos) << error.what();
  }
  EXPECT_GT(sampler.statistics().count(0, bucket_overflows), 0);
  // The default capacity holds every valid configuration of a long run (TenThousandSteps...).
}

}  // namespace
}  // namespace memtube

namespace memtube {
namespace {

template <class Space>
class SamplerMemory : public ::testing::Test {};
TYPED_TEST_SUITE(SamplerMemory, testing_support::ExecutionSpaces);

// Every array is per replica: the footprint is linear in R (what sizes a GPU batch).
TYPED_TEST(SamplerMemory, FootprintIsLinearInTheReplicaCount) {
  const TypeParam exec;
  const ReplicaSetup one = testing_support::membrane(12, 12, 1.3, 3, 1);
  const Sampler<TypeParam> single(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{one}), {});
  const Sampler<TypeParam> triple(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{one, one, one}),
                                  {});
  EXPECT_EQ(triple.memory_bytes(), 3 * single.memory_bytes());
  // At least positions and rings.
  EXPECT_GT(single.memory_bytes(), 144u * (3 * 8 + kMaxDegree * 4));
}

// Fields cost O(n_P) bytes, not O(N n_P), past the small-batch per-field cache (at most
// kCachedFieldEntries values per replica): memory linear in N at a fixed field density.
TYPED_TEST(SamplerMemory, FieldsAddBytesPerFieldNotPerVertexAndField) {
  const TypeParam exec;
  auto bytes = [&](int side, int fields) {
    const ReplicaSetup setup = testing_support::membrane(side, side, 1.3, fields, 1);
    return static_cast<double>(
        Sampler<TypeParam>(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setup}), {})
            .memory_bytes());
  };
  const double per_field = (bytes(60, 300) - bytes(60, 100)) / 200;  // 3600 x 100 > 2^18: no cache
  EXPECT_GT(per_field, 0);
  EXPECT_LT(per_field, 64);  // a few ints and reals per field; a per-vertex cache would be 3600 x 8
  // The cache of a small batch stays within its bound (values and the trial copy).
  EXPECT_LT(bytes(20, 100) - bytes(20, 0), 8.0 * (kCachedFieldEntries + 400) + 64 * 100);
  EXPECT_GT(bytes(20, 100) - bytes(20, 0), 8.0 * 100 * 400);  // ... and is there
}

}  // namespace
}  // namespace memtube
