// run_simulation across the ranks of `mpirun -n 2` (ctest mpi.failures): what one rank hits, every
// rank learns at the next step boundary, and the file rank 0 writes says what and where.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "memtube/mpi_session.hpp"
#include "memtube/results_file.hpp"
#include "memtube/run_config.hpp"
#include "memtube/run_driver.hpp"
#include "memtube/runtime.hpp"

namespace memtube {
namespace {

MpiSession* session = nullptr;

const char* kConfig = R"(
[membrane]
nx = 10
ny = 10
[proteins]
c0 = 0.5
count = [0, 2]
[run]
steps = 400
seed = 5
replicas = 2
[output]
sample_interval = 50
checkpoint_interval = 100
)";

// A folder both ranks see (the build tree), emptied by rank 0.
std::string work_file(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(MEMTUBE_MPI_WORK_DIR);
  if (session->rank() == 0) fs::create_directories(folder);
  return (folder / name).string();
}

RunOptions options_for(const std::string& file) {
  RunOptions options;
  options.output_file = file;
  options.communicator = &session->communicator();
  return options;
}

TEST(RunOnRanks, AFailureOnOneRankStopsEveryRankAndTheFileNamesTheReplica) {
  ASSERT_EQ(session->size(), 2);
  const std::string file = work_file("failure.h5");
  std::filesystem::remove(file);
  const RunConfig config = parse_run_config(kConfig);
  // Rank 1 holds rows 2 and 3 (point 1); only its replicas fail, before the first checkpoint.
  // (A kappa beyond the config range would overflow the energy, but a rank's rows holding it are
  // refused as damaged when they reach rank 0: the failure file must be a valid one.)
  RunOptions options = options_for(file);
  if (session->rank() == 1) options.fail_at_step = 50;
  std::string what;
  try {
    run_simulation(config, options);
  } catch (const RunFailure& failure) {
    what = failure.what();
  }
  EXPECT_FALSE(what.empty()) << "rank " << session->rank() << " did not stop";
  if (session->rank() != 0) return;
  EXPECT_NE(what.find("replica 2"), std::string::npos) << what;
  EXPECT_NE(what.find("rank 1"), std::string::npos) << what;
  const RunRecord record = read_results_file(file);
  EXPECT_EQ(record.status, "failed");
  EXPECT_NE(record.message.find("replica 2"), std::string::npos) << record.message;
  EXPECT_NE(record.message.find("failure injected at step 50"), std::string::npos) << record.message;
  EXPECT_EQ(record.replicas.size(), 4u);  // every rank's rows, up to the last good state
}

// Rank 1 fails at step 250, where rank 0 has just taken a sample and the last checkpoint was at
// 200: both stop, and the file holds what the checkpoint at 200 wrote, with status failed.
TEST(RunOnRanks, AFailureBetweenCheckpointsLeavesTheLastCheckpointMarkedFailed) {
  const std::string file = work_file("failure_mid_run.h5");
  std::filesystem::remove(file);
  RunOptions options = options_for(file);
  if (session->rank() == 1) options.fail_at_step = 250;
  EXPECT_THROW(run_simulation(parse_run_config(kConfig), options), RunFailure) << "rank " << session->rank();
  if (session->rank() != 0) return;
  const RunRecord record = read_results_file(file);
  EXPECT_EQ(record.status, "failed");
  EXPECT_NE(record.message.find("replica 2: failure injected at step 250"), std::string::npos)
      << record.message;
  EXPECT_NE(record.message.find("rank 1"), std::string::npos) << record.message;
  EXPECT_EQ(record.chain.step, 200);
  ASSERT_FALSE(record.series.step.empty());
  EXPECT_EQ(record.series.step.back(), 200);
  EXPECT_EQ(record.replicas.size(), 4u);
}

TEST(RunOnRanks, AnErrorOnlyRankZeroSeesIsAConfigErrorOnEveryRank) {
  const std::string file = work_file("missing.h5");
  std::filesystem::remove(file);
  RunOptions options = options_for(file);
  options.resume = true;  // rank 0 reads the file: there is none
  EXPECT_THROW(run_simulation(parse_run_config(kConfig), options), ConfigError) << "rank " << session->rank();
}

TEST(RunOnRanks, MoreRanksThanReplicasIsAConfigError) {
  std::string text = kConfig;
  text.replace(text.find("count = [0, 2]"), 14, "count = [0]");
  text.replace(text.find("replicas = 2"), 12, "replicas = 1");
  EXPECT_THROW(run_simulation(parse_run_config(text), options_for(work_file("one_replica.h5"))), ConfigError);
}

}  // namespace
}  // namespace memtube

int main(int argc, char** argv) {
  memtube::MpiSession mpi(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  // Rank 0 reports; the other ranks' failures still fail the job through their exit code.
  if (mpi.rank() != 0)
    delete ::testing::UnitTest::GetInstance()->listeners().Release(
        ::testing::UnitTest::GetInstance()->listeners().default_result_printer());
  memtube::session = &mpi;
  int code = 0;
  {
    memtube::KokkosRuntime runtime(1, mpi.local_rank());
    code = RUN_ALL_TESTS();
  }
  return code;
}
