#include "memtube/run_communicator.hpp"

namespace memtube {

namespace {

class SingleProcess final : public RunCommunicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::vector<Bytes> gather(const Bytes& bytes) override { return {bytes}; }
  Bytes scatter(const std::vector<Bytes>& parts) override { return parts.at(0); }
  std::vector<Bytes> all_gather(const Bytes& bytes) override { return {bytes}; }
};

}  // namespace

std::unique_ptr<RunCommunicator> single_process_communicator() { return std::make_unique<SingleProcess>(); }

}  // namespace memtube
