#include "memtube/mpi_session.hpp"

#include <mpi.h>

#include <climits>
#include <stdexcept>
#include <string>

namespace memtube {

namespace {

// Messages go in pieces below INT_MAX bytes (MPI counts are int).
constexpr std::size_t kPiece = std::size_t(1) << 30;

void check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

void send_bytes(const Bytes& bytes, int to) {
  std::uint64_t size = bytes.size();
  check(MPI_Send(&size, 1, MPI_UINT64_T, to, 0, MPI_COMM_WORLD), "send");
  for (std::size_t at = 0; at < bytes.size(); at += kPiece)
    check(MPI_Send(bytes.data() + at, static_cast<int>(std::min(kPiece, bytes.size() - at)), MPI_BYTE, to, 1,
                   MPI_COMM_WORLD),
          "send");
}

Bytes receive_bytes(int from) {
  std::uint64_t size = 0;
  check(MPI_Recv(&size, 1, MPI_UINT64_T, from, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "receive");
  Bytes bytes(size);
  for (std::size_t at = 0; at < bytes.size(); at += kPiece)
    check(MPI_Recv(bytes.data() + at, static_cast<int>(std::min(kPiece, bytes.size() - at)), MPI_BYTE, from,
                   1, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
          "receive");
  return bytes;
}

void broadcast_bytes(Bytes& bytes) {
  std::uint64_t size = bytes.size();
  check(MPI_Bcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD), "broadcast");
  bytes.resize(size);
  for (std::size_t at = 0; at < bytes.size(); at += kPiece)
    check(MPI_Bcast(bytes.data() + at, static_cast<int>(std::min(kPiece, bytes.size() - at)), MPI_BYTE, 0,
                    MPI_COMM_WORLD),
          "broadcast");
}

class WorldCommunicator final : public RunCommunicator {
 public:
  WorldCommunicator(int rank, int size) : rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::vector<Bytes> gather(const Bytes& bytes) override {
    if (rank_ != 0) {
      send_bytes(bytes, 0);
      return {};
    }
    std::vector<Bytes> all{bytes};
    for (int k = 1; k < size_; ++k) all.push_back(receive_bytes(k));
    return all;
  }
  Bytes scatter(const std::vector<Bytes>& parts) override {
    if (rank_ != 0) return receive_bytes(0);
    if (static_cast<int>(parts.size()) != size_)
      throw std::invalid_argument("scatter: not one part per rank");
    for (int k = 1; k < size_; ++k) send_bytes(parts[k], k);
    return parts[0];
  }
  std::vector<Bytes> all_gather(const Bytes& bytes) override {
    std::vector<Bytes> all = gather(bytes);
    // Rank 0 sends the concatenation with the sizes in front.
    Bytes joined;
    if (rank_ == 0) {
      for (const Bytes& b : all) {
        const std::uint64_t n = b.size();
        const auto* p = reinterpret_cast<const unsigned char*>(&n);
        joined.insert(joined.end(), p, p + sizeof n);
        joined.insert(joined.end(), b.begin(), b.end());
      }
    }
    broadcast_bytes(joined);
    if (rank_ == 0) return all;
    std::size_t at = 0;
    while (at + sizeof(std::uint64_t) <= joined.size()) {
      std::uint64_t n = 0;
      std::copy(joined.begin() + at, joined.begin() + at + sizeof n, reinterpret_cast<unsigned char*>(&n));
      at += sizeof n;
      all.emplace_back(joined.begin() + at, joined.begin() + at + n);
      at += n;
    }
    return all;
  }

 private:
  int rank_, size_;
};

}  // namespace

MpiSession::MpiSession(int& argc, char**& argv) {
  if (!launched_by_mpi()) {
    communicator_ = single_process_communicator();
    return;
  }
  // Only the main thread calls MPI (the OpenMP threads of Kokkos never do).
  int provided = 0;
  check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  initialised_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node);
  MPI_Comm_rank(node, &local_rank_);
  MPI_Comm_size(node, &local_size_);
  MPI_Comm_free(&node);
  // A failed message ends the whole job (MPI's default handler): a rank that threw instead would
  // leave the others waiting. The results file stays at the last checkpoint.
  if (size_ > 1)
    communicator_ = std::make_unique<WorldCommunicator>(rank_, size_);
  else
    communicator_ = single_process_communicator();
}

MpiSession::~MpiSession() {
  if (initialised_) MPI_Finalize();
}

void MpiSession::abort(int code) {
  if (initialised_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

bool mpi_enabled() { return true; }

}  // namespace memtube
