#pragma once
// Pure-C++ face of the Kokkos runtime for host code that must not include Kokkos headers
// (the CLI, config and I/O translation units).
#include <string>

namespace memtube {

// Initialises Kokkos for the lifetime of the object (threads <= 0: Kokkos' default). On a device
// backend, `local_rank` (the MPI rank among those of its node) picks device local_rank mod devices.
class KokkosRuntime {
 public:
  explicit KokkosRuntime(int threads = 0, int local_rank = 0);
  ~KokkosRuntime();
  KokkosRuntime(const KokkosRuntime&) = delete;
  KokkosRuntime& operator=(const KokkosRuntime&) = delete;
};

std::string version_string();        // "memtube 0.1.0 (Kokkos 5.0.2, backends: ...)"
std::string default_backend_name();  // "OpenMP", "Cuda", "Serial"
int default_backend_concurrency();

// Builds a lattice, validates it, computes its geometry on the default backend and reports;
// returns false (with the reason in `report`) if anything is off.
bool run_self_check(int nx, int ny, double link_length, std::string& report);

}  // namespace memtube
