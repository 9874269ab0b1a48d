// Many checkerboard cells of one colour at once, by the threads of a replica's team (issue
// "large membranes"): the same bits for every team size and backend, exact caches with the
// protein phase on the checkerboard, and the same equilibrium as the 2 x 2 decomposition.
#include <cmath>
#include <numeric>

#include "sampler_fixture.hpp"

namespace memtube {
namespace {

template <class Space>
class TeamCheckerboard : public ::testing::Test {};
TYPED_TEST_SUITE(TeamCheckerboard, testing_support::ExecutionSpaces);

using testing_support::many_cells;
using testing_support::wide_membrane;

TYPED_TEST(TeamCheckerboard, ProteinPhaseRunsOnFourByFourCells) {
  const TypeParam exec;
  const Sampler<TypeParam> sampler(
      exec, make_replica_batch(exec, std::vector<ReplicaSetup>{wide_membrane(3, 20)}), many_cells(1, 0));
  const auto d = sampler.decomposition();
  EXPECT_EQ(d[0].cells_x, 4);
  EXPECT_EQ(d[0].cells_y, 4);
  EXPECT_EQ(d[0].protein_checkerboard, 1);
  // The 2 x 2 default of a 30 x 30 membrane with the paper's cutoff keeps its serial protein phase.
  ReplicaSetup paper = testing_support::membrane(30, 30, 1.3, 14, 5);
  paper.parameters.field_cutoff = 4.3 * std::sqrt(6.3);
  const Sampler<TypeParam> small(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{paper}), {});
  EXPECT_EQ(small.decomposition()[0].cells_x, 2);
  EXPECT_EQ(small.decomposition()[0].cells_y, 2);
  EXPECT_EQ(small.decomposition()[0].protein_checkerboard, 0);
}

// Same trajectory for team sizes 1 and 2 (and, through ctest, 1 and 2 OpenMP threads) and on
// Serial, with fields and all moves; the caches stay exact (energy check every 50 steps).
TYPED_TEST(TeamCheckerboard, SameBitsForEveryTeamSizeAndExactCaches) {
  const std::vector<ReplicaSetup> one{wide_membrane(11, 40)};
  auto final_hash = [&](auto exec, int team_size) {
    Sampler<decltype(exec)> sampler(exec, make_replica_batch(exec, one), many_cells(77, team_size));
    sampler.run(300);
    EXPECT_LT(sampler.check_energy(), 1e-11);
    const MoveStatistics stats = sampler.statistics();
    EXPECT_GT(stats.count(0, exchange_accepts), 100);
    EXPECT_GT(stats.count(0, host_move_accepts), 1000);
    return testing_support::state_hash(exec, sampler.batch());
  };
  const std::uint64_t serial = final_hash(Kokkos::Serial(), 1);
  EXPECT_EQ(final_hash(TypeParam(), 1), serial);
  EXPECT_EQ(final_hash(TypeParam(), 2), serial);
  EXPECT_EQ(final_hash(TypeParam(), 0), serial);
}

// Hosts moved in the cells of earlier colours are still listed where the indices were built; the
// queries of the next colour's cells must widen by their paths. A stress test of the caches with
// dense fields and big host steps (energy check after every step): it checks exactness, not the
// widening. It also passed with the colour slack removed from the kernel, as did chains of 2 to
// 160 fields with 2-50 host moves per field and step 0.15-0.5 for up to 20,000 steps: the hosts'
// own paths and the columns' margin hide the miss there. That a stale index misses hosts and a
// query widened by their path does not is tested where it can fail:
// FieldColumnQueries.AHostMovedAfterTheBuildIsFoundOnlyByAQueryWidenedByItsPath.
TYPED_TEST(TeamCheckerboard, HostsMovedByEarlierColoursAreFoundByTheNext) {
  const TypeParam exec;
  SamplerSettings settings = many_cells(9, 2);
  settings.vertex_step = 0.3;
  settings.energy_check_interval = 1;
  settings.vertex_moves_per_vertex = 0;  // host moves and exchanges only
  settings.host_moves_per_protein = 4;
  Sampler<TypeParam> sampler(
      exec, make_replica_batch(exec, std::vector<ReplicaSetup>{wide_membrane(21, 160)}), settings);
  ASSERT_EQ(sampler.decomposition()[0].protein_checkerboard, 1);
  EXPECT_NO_THROW(sampler.run(150));
  EXPECT_GT(sampler.statistics().count(0, host_move_accepts), 2000);
}

// Mean energy, A/A_p and the acceptances of the moves that stay in their cell agree between the
// 2 x 2 and the 4 x 4 decomposition within 4 combined standard errors (replica means; fixed seeds).
TYPED_TEST(TeamCheckerboard, ManyCellsSampleTheSameEquilibriumAsTwoByTwo) {
  const TypeParam exec;
  const int replicas = 4, equilibration = 400, production = 1600, interval = 20;
  struct Means {
    std::vector<double> energy, area, vertex_acceptance, flip_acceptance;
  };
  auto measure = [&](int max_cells) {
    std::vector<ReplicaSetup> setups;
    for (int r = 0; r < replicas; ++r) {
      setups.push_back(wide_membrane(100 + r, 20));
      setups.back().replica_id = r;
    }
    SamplerSettings settings = many_cells(2015, 0);
    settings.energy_check_interval = 1000;
    if (max_cells > 0) settings.max_cells_per_axis = max_cells;
    Sampler<TypeParam> sampler(exec, make_replica_batch(exec, setups), settings);
    sampler.run(equilibration);
    sampler.reset_statistics();
    Means m;
    m.energy.assign(replicas, 0);
    m.area.assign(replicas, 0);
    const int samples = production / interval;
    for (int s = 0; s < samples; ++s) {
      sampler.run(interval);
      const HostGeometry g = download_geometry(exec, sampler.batch());
      for (int r = 0; r < replicas; ++r) {
        double area = 0;
        for (int v = 0; v < g.vertex_count; ++v) area += g.vertex_area[r * g.vertex_count + v];
        m.energy[r] += g.total_energy[r] / samples;
        m.area[r] += area / samples;
      }
    }
    const MoveStatistics stats = sampler.statistics();
    for (int r = 0; r < replicas; ++r) {
      const double v_tries = stats.count(r, vertex_attempts) - stats.count(r, vertex_cell_exits);
      const double f_tries = stats.count(r, flip_attempts) - stats.count(r, flip_cell_exits);
      m.vertex_acceptance.push_back(stats.count(r, vertex_accepts) / v_tries);
      m.flip_acceptance.push_back(stats.count(r, flip_accepts) / f_tries);
    }
    EXPECT_EQ(sampler.decomposition()[0].cells_x, max_cells > 0 ? max_cells : 4);
    return m;
  };
  const Means two = measure(2), many = measure(0);
  auto mean = [](const std::vector<double>& x) {
    return std::accumulate(x.begin(), x.end(), 0.0) / x.size();
  };
  auto standard_error = [&](const std::vector<double>& x) {
    const double m = mean(x);
    double sum = 0;
    for (double v : x) sum += (v - m) * (v - m);
    return std::sqrt(sum / (x.size() - 1) / x.size());
  };
  auto agree = [&](const std::vector<double>& a, const std::vector<double>& b, const char* what) {
    const double error = std::hypot(standard_error(a), standard_error(b));
    EXPECT_GT(error, 0) << what;
    EXPECT_LT(std::abs(mean(a) - mean(b)), 4 * error)
        << what << ": " << mean(a) << " (2 x 2) vs " << mean(b) << " (4 x 4), combined error " << error;
  };
  agree(two.energy, many.energy, "energy");
  agree(two.area, many.area, "area");
  agree(two.vertex_acceptance, many.vertex_acceptance, "vertex acceptance");
  agree(two.flip_acceptance, many.flip_acceptance, "flip acceptance");
}

}  // namespace
}  // namespace memtube
