// Box moves at constant frame tension (kernels/box_move.hpp): detailed balance against an exact
// distribution, with a mutation (the Jacobian dropped) that the same test must reject, and the
// trajectory with box moves has the same bits on every backend, thread count and batch.
#include <algorithm>
#include <cmath>
#include <vector>

#include "memtube/autocorrelation.hpp"
#include "sampler_fixture.hpp"

namespace memtube {
namespace {

using testing_support::membrane;

template <class Space>
class BoxMoves : public ::testing::Test {};
TYPED_TEST_SUITE(BoxMoves, testing_support::ExecutionSpaces);

// The chi-square of ln A_p samples against f(x) ~ exp((N + 1) x - rate e^x) on [low, high], in
// 20 bins of equal probability, of every g-th sample of each replica's series (g its statistical
// inefficiency: nearly independent samples, so the plain chi-square applies; dividing the
// chi-square of all samples by g over-corrects, the bin indicators decorrelate faster than x).
// 19 degrees of freedom: 43.8 is the 0.999 quantile.
struct ChiSquare {
  double value = 0, inefficiency = 1, samples = 0;
};
ChiSquare chi_square(const std::vector<std::vector<double>>& series, int n, double rate, double low,
                     double high) {
  // The exact distribution's CDF on a fine grid (the log density relative to its maximum).
  const int grid = 200000;
  std::vector<double> x(grid + 1), cdf(grid + 1, 0.0);
  const double mode = std::log((n + 1) / rate);
  auto log_density = [&](double t) { return (n + 1) * (t - mode) - rate * (std::exp(t) - std::exp(mode)); };
  for (int i = 0; i <= grid; ++i) x[i] = low + (high - low) * i / grid;
  for (int i = 1; i <= grid; ++i)
    cdf[i] = cdf[i - 1] +
             0.5 * (std::exp(log_density(x[i - 1])) + std::exp(log_density(x[i]))) * (x[i] - x[i - 1]);
  for (double& c : cdf) c /= cdf.back();
  const int bins = 20;
  std::vector<double> edges;  // the 19 inner edges
  for (int b = 1; b < bins; ++b)
    edges.push_back(x[std::lower_bound(cdf.begin(), cdf.end(), double(b) / bins) - cdf.begin()]);
  ChiSquare out;
  out.inefficiency = 0;
  for (const auto& s : series) out.inefficiency += statistical_inefficiency(s) / series.size();
  const std::size_t stride = static_cast<std::size_t>(std::ceil(out.inefficiency));
  std::vector<double> observed(bins, 0.0);
  for (const auto& s : series)
    for (std::size_t i = stride - 1; i < s.size(); i += stride) {
      observed[std::upper_bound(edges.begin(), edges.end(), s[i]) - edges.begin()] += 1;
      out.samples += 1;
    }
  for (double o : observed)
    out.value += (o - out.samples / bins) * (o - out.samples / bins) / (out.samples / bins);
  return out;
}

// A flat membrane with box moves only has the energy sigma_bare A_p (no curvature), so the
// ensemble exp(-E + tau A_p) (A_p')^N dA_p makes x = ln A_p follow
// f(x) ~ exp((N + 1) x - (sigma_bare - tau) e^x), cut where the tethers (all links 1.3 s) leave
// (1, sqrt 3). The chain must pass the chi-square; without the (N + 1) delta Jacobian it samples
// exp(-(sigma_bare - tau) e^x), piles up at the lower bound, and must fail it.
TYPED_TEST(BoxMoves, AFlatMembraneSamplesTheExactDistributionOfItsProjectedArea) {
  const TypeParam exec;
  const double link = 1.3, sigma_bare = 1.0, tau = 0.3;
  std::vector<ReplicaSetup> setups;
  for (int r = 0; r < 4; ++r) {
    ReplicaSetup flat = membrane(12, 12, link, 0, 1, 0.0);
    flat.parameters.sigma_bare = sigma_bare;
    flat.parameters.frame_tension = tau;
    flat.replica_id = 40 + r;
    setups.push_back(flat);
  }
  const int n = setups[0].mesh.vertex_count();
  const double area0 = setups[0].mesh.box.length[0] * setups[0].mesh.box.length[1];
  EXPECT_NEAR(testing_support::total_energy<TypeParam>(setups[0]), sigma_bare * area0, 1e-9 * area0);
  const double low = std::log(area0) + 2 * std::log(1 / link),
               high = std::log(area0) + 2 * std::log(std::sqrt(3.0) / link);
  SamplerSettings settings;
  settings.seed = 91;
  settings.vertex_moves_per_vertex = 0;
  settings.link_flips_per_vertex = 0;
  settings.box_moves = 4;
  settings.box_log_area_step = kMaxBoxLogAreaStep;
  const int kSteps = 5000;
  auto sample = [&](bool with_jacobian, std::vector<std::vector<double>>& series) {
    Sampler<TypeParam> sampler(exec, make_replica_batch(exec, setups), settings);
    auto advance = [&](int steps) {
      if (with_jacobian)
        sampler.run(steps);
      else
        sampler.run_box_moves_without_jacobian(steps);
    };
    advance(300);
    series.assign(setups.size(), {});
    for (int step = 0; step < kSteps; ++step) {
      advance(1);
      const auto box = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sampler.batch().box_length);
      for (std::size_t r = 0; r < setups.size(); ++r) series[r].push_back(std::log(box(r, 0) * box(r, 1)));
    }
    return sampler.statistics();
  };
  std::vector<std::vector<double>> right, wrong;
  const MoveStatistics stats = sample(true, right);
  sample(false, wrong);
  for (std::size_t r = 0; r < setups.size(); ++r) {
    EXPECT_GT(stats.acceptance(r, box_attempts), 0.3) << r;
    EXPECT_LT(stats.acceptance(r, box_attempts), 0.99) << r;
    EXPECT_EQ(stats.count(r, box_floor_rejects), 0) << r;  // the floor lies below the tethers' bound
  }
  const ChiSquare good = chi_square(right, n, sigma_bare - tau, low, high);
  const ChiSquare bad = chi_square(wrong, n, sigma_bare - tau, low, high);
  ::testing::Test::RecordProperty("chi_square", std::to_string(good.value));
  ::testing::Test::RecordProperty("chi_square_without_jacobian", std::to_string(bad.value));
  ::testing::Test::RecordProperty("inefficiency", std::to_string(good.inefficiency));
  ::testing::Test::RecordProperty("acceptance", std::to_string(stats.acceptance(0, box_attempts)));
  // Enough independent samples to resolve 20 bins (at least 12 per bin).
  EXPECT_LT(good.inefficiency, double(kSteps) * setups.size() / (20 * 12))
      << "the test must resolve the bins";
  EXPECT_LT(good.value, 43.8) << "chi-square " << good.value << " (inefficiency " << good.inefficiency << ")";
  EXPECT_GT(bad.value, 10 * 43.8) << "the chain without the Jacobian passed: chi-square " << bad.value;
  // The mean of ln A_p as well, against the exact one (4 standard errors).
  double mean = 0, exact_mean = 0;
  for (const auto& s : right)
    for (double v : s) mean += v / (s.size() * right.size());
  {
    double weight = 0;
    const double mode = std::log((n + 1) / (sigma_bare - tau));
    for (int i = 0; i <= 100000; ++i) {
      const double x = low + (high - low) * i / 100000;
      const double w = std::exp((n + 1) * (x - mode) - (sigma_bare - tau) * (std::exp(x) - std::exp(mode)));
      exact_mean += w * x;
      weight += w;
    }
    exact_mean /= weight;
  }
  // Var(ln A_p) = 1 / (N + 1) (the Gamma distribution's trigamma, to 1 / N^2).
  const double standard_error = std::sqrt(good.inefficiency / (double(kSteps) * right.size() * (n + 1)));
  EXPECT_LT(std::abs(mean - exact_mean), 4 * standard_error)
      << "<ln A_p> " << mean << ", exact " << exact_mean << " +- " << standard_error;
}

// A box move compares the scaled energy with the energy of the state the local moves left, not
// with a stale total: at a vanishing step (|d ln A_p| <= 1e-8) the scaled state is the current
// one to O(1e-8), so nearly every move is accepted. Without energy checks nothing else refreshes
// the replica's total between box moves, so comparing with it would reject about half of them
// (the vertex moves change E by several kT per step).
TYPED_TEST(BoxMoves, AVanishingStepIsAcceptedAmongLocalMoves) {
  std::vector<ReplicaSetup> setups;
  for (int r = 0; r < 2; ++r) {
    ReplicaSetup s = membrane(12, 12, 1.3, 2 * r, 5 + r);
    s.parameters.frame_tension = 0.4;
    s.replica_id = 70 + r;
    setups.push_back(s);
  }
  SamplerSettings settings;
  settings.seed = 17;
  settings.box_moves = 1;
  settings.box_log_area_step = 1e-8;
  settings.energy_check_interval = 0;
  Sampler<TypeParam> sampler(TypeParam(), make_replica_batch(TypeParam(), setups), settings);
  sampler.run(300);
  for (std::size_t r = 0; r < setups.size(); ++r) {
    EXPECT_EQ(sampler.statistics().count(r, box_attempts), 300) << r;
    EXPECT_GT(sampler.statistics().acceptance(r, box_attempts), 0.97) << r;
  }
}

// Serial and this backend, one batch and replicas alone: the same bits with box moves among all
// the other moves (fields with and without a cutoff), the caches exact (energy checks at 1e-11),
// and the boxes really move.
TYPED_TEST(BoxMoves, SameBitsAsSerialAndAsReplicasAloneWithExactCaches) {
  std::vector<ReplicaSetup> setups;
  for (int r = 0; r < 3; ++r) {
    ReplicaSetup s = membrane(12, 12, 1.25 + 0.05 * r, 3 + r, 7 + r);
    s.parameters.field_cutoff = r == 1 ? 3.0 : 0.0;
    s.parameters.frame_tension = 0.5 * r;
    s.replica_id = 60 + r;
    setups.push_back(s);
  }
  SamplerSettings settings;
  settings.seed = 33;
  settings.box_moves = 2;
  settings.energy_check_interval = 25;
  settings.energy_tolerance = 1e-11;
  auto run = [&](auto exec, const std::vector<ReplicaSetup>& replicas) {
    Sampler<decltype(exec)> sampler(exec, make_replica_batch(exec, replicas), settings);
    sampler.run(200);
    const auto box = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sampler.batch().box_length);
    for (std::size_t r = 0; r < replicas.size(); ++r) {
      EXPECT_GT(sampler.statistics().count(r, box_accepts), 20) << r;
      EXPECT_NE(box(r, 0), replicas[r].mesh.box.length[0]) << r;
      // Isotropic: both sides by the same factors (to rounding).
      EXPECT_NEAR(box(r, 0) / replicas[r].mesh.box.length[0], box(r, 1) / replicas[r].mesh.box.length[1],
                  1e-12)
          << r;
    }
    return testing_support::state_hash(exec, sampler.batch());
  };
  const std::uint64_t here = run(TypeParam(), setups);
  EXPECT_EQ(here, run(Kokkos::Serial(), setups));
  testing_support::expect_replicas_alone_as_in_batch<TypeParam>(setups, settings, 200);
}

}  // namespace
}  // namespace memtube
