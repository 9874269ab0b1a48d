// The quick staged estimate of `memtube info` and the end-of-run advice (host/analysis/
// staged_results.cpp, convergence_advice.cpp) on synthetic staged records: the quick estimate is
// the full one without its error, thinning keeps it, and the suggested extension is the length
// that gives 10 blocks per replica.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "memtube/convergence_advice.hpp"
#include "memtube/staged_results.hpp"
#include "staged_record_fixture.hpp"

namespace memtube {
namespace {

// Two ladders of 4 windows whose replicas swap windows every `dwell` samples (so every ladder has
// round trips), b Gaussian around 2 lambda per window (correlated over `dwell` samples).
RunRecord walking_record(int samples, int dwell, unsigned seed) {
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> unit(0, 1);
  const std::vector<double> lambdas{0, 1.0 / 3, 2.0 / 3, 1};
  // Four ladders of four windows (the convergence standard's fewest ladders).
  std::vector<double> noise(16 * samples);
  for (double& x : noise) x = unit(engine);
  auto window = [=](int r, int i) { return ((r % 4) + i / dwell) % 4 == 3 ? 3 : ((r % 4) + i / dwell) % 4; };
  RunRecord record = synthetic_staged_record(4, 4, samples, lambdas, window, [=](int r, int i) {
    return 2 * lambdas[window(r, i)] + 0.5 * noise[(i / 5) * 16 + r];
  });
  record.chain.step = 10 * samples;
  record.equilibration_steps = 0;
  record.total_steps = 10 * samples;
  return record;
}

TEST(QuickStagedEstimate, IsTheFullPointEstimateWithoutItsErrorAndThinningKeepsIt) {
  const RunRecord record = walking_record(2000, 40, 3);
  const StagedPoint full = staged_points(record).front();
  const StagedPoint quick = staged_points_quick(record).front();
  EXPECT_TRUE(quick.quick);
  EXPECT_EQ(quick.thinning, 1u);
  EXPECT_DOUBLE_EQ(quick.estimate.mu_ex, full.estimate.mu_ex);
  EXPECT_TRUE(std::isnan(quick.estimate.mu_ex_err));
  EXPECT_TRUE(std::isfinite(full.estimate.mu_ex_err));
  EXPECT_EQ(quick.analysed_round_trips, full.analysed_round_trips);
  EXPECT_TRUE(quick.forward_mu_ex.empty());  // the full analysis only
  // A limit of 3200 samples (of 32000) keeps every 10th: close to the full value.
  const StagedPoint thinned = staged_points_quick(record, 3200).front();
  EXPECT_EQ(thinned.thinning, 10u);
  EXPECT_EQ(thinned.estimate.samples, 3200);
  EXPECT_NEAR(thinned.estimate.mu_ex, full.estimate.mu_ex, 5 * full.estimate.mu_ex_err);
  EXPECT_NE(thinned.estimate.mu_ex, full.estimate.mu_ex);
}

TEST(ConvergenceAdvice, SuggestsTheLengthThatGivesTenBlocksPerReplica) {
  const RunRecord record = walking_record(250, 40, 4);
  const StagedPoint quick = staged_points_quick(record).front();
  ASSERT_LT(quick.estimate.blocks_per_replica, kMinBlocksPerReplica);
  const std::vector<PointAdvice> advice = convergence_advice(record);
  ASSERT_EQ(advice.size(), 1u);
  EXPECT_TRUE(advice[0].staged);
  EXPECT_FALSE(advice[0].converged);
  EXPECT_NE(advice[0].reasons.find("blocks"), std::string::npos);
  const double wanted = 2500 * (kMinBlocksPerReplica / quick.estimate.blocks_per_replica - 1);
  EXPECT_GE(advice[0].more_steps, wanted);
  EXPECT_LT(advice[0].more_steps, wanted + 1000);
  const std::string text = describe_convergence_advice(advice, "c.toml", "out.h5");
  EXPECT_NE(text.find("--extend " + std::to_string(advice[0].more_steps)), std::string::npos);
  EXPECT_NE(text.find("UNCONVERGED (blocks"), std::string::npos);
  // A run stopped before its end is told to --resume, not to extend.
  const std::string stopped = describe_convergence_advice(advice, "c.toml", "out.h5", true);
  EXPECT_EQ(stopped.find("--extend"), std::string::npos);
  EXPECT_NE(stopped.find("memtube run c.toml -o out.h5 --resume"), std::string::npos);
  // Long enough: converged, nothing to extend, no command printed.
  const RunRecord longer = walking_record(20000, 40, 4);
  const std::vector<PointAdvice> enough = convergence_advice(longer);
  ASSERT_EQ(enough.size(), 1u);
  EXPECT_TRUE(enough[0].converged) << enough[0].reasons;
  EXPECT_EQ(enough[0].more_steps, 0);
  EXPECT_EQ(describe_convergence_advice(enough, "c.toml", "out.h5").find("--extend"), std::string::npos);
}

TEST(ConvergenceAdvice, SaysMoreStepsCannotFixAnOverlapThatIsTooSmall) {
  // Windows 0 and 1 never meet: b jumps by 40 between them, so MBAR's overlap between them is ~0.
  const std::vector<double> lambdas{0, 1};
  RunRecord record = synthetic_staged_record(
      2, 2, 400, lambdas, [](int r, int i) { return (r + i / 20) % 2; },
      [](int r, int i) { return ((r + i / 20) % 2) * 40.0 + 0.01 * ((i * 7 + r) % 5); });
  record.chain.step = 4000;
  record.total_steps = 4000;
  const std::vector<PointAdvice> advice = convergence_advice(record);
  ASSERT_EQ(advice.size(), 1u);
  EXPECT_FALSE(advice[0].converged);
  EXPECT_NE(advice[0].reasons.find("overlap"), std::string::npos);
  EXPECT_EQ(advice[0].more_steps, -1);
  EXPECT_NE(describe_convergence_advice(advice, "c.toml", "out.h5").find("more windows"), std::string::npos);
}

}  // namespace
}  // namespace memtube
