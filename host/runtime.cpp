#include "memtube/runtime.hpp"

#include <Kokkos_Core.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "memtube/geometry.hpp"
#include "memtube/lattice.hpp"
#include "memtube/topology_validator.hpp"

namespace memtube {

KokkosRuntime::KokkosRuntime(int threads, int local_rank) {
  Kokkos::InitializationSettings settings;
  if (threads > 0) settings.set_num_threads(threads);
  // num_devices() may be called before initialize; it is -1 without a device backend.
  const int devices = Kokkos::num_devices();
  if (devices > 0 && local_rank > 0) settings.set_device_id(local_rank % devices);
  // The OpenMP runtime has read its environment when the program loaded, so this changes no
  // binding; it keeps Kokkos from printing its 5-line OMP_PROC_BIND advice before a one-line
  // refusal (docs/cli.md: bad input gets one line).
  ::setenv("OMP_PROC_BIND", "false", 0);
  Kokkos::initialize(settings);
}

KokkosRuntime::~KokkosRuntime() { Kokkos::finalize(); }

std::string default_backend_name() { return Kokkos::DefaultExecutionSpace::name(); }

int default_backend_concurrency() { return Kokkos::DefaultExecutionSpace().concurrency(); }

std::string version_string() {
  std::ostringstream out;
  out << "memtube " << MEMTUBE_VERSION << " (Kokkos " << KOKKOS_VERSION_MAJOR << "." << KOKKOS_VERSION_MINOR
      << "." << KOKKOS_VERSION_PATCH << ", backends: Serial";
#if defined(KOKKOS_ENABLE_OPENMP)
  out << ", OpenMP";
#endif
#if defined(KOKKOS_ENABLE_CUDA)
  out << ", Cuda";
#endif
  out << ")";
  return out.str();
}

bool run_self_check(int nx, int ny, double link_length, std::string& report) {
  std::ostringstream out;
  LatticeSpec spec;
  spec.nx = nx;
  spec.ny = ny;
  spec.link_length = link_length;
  const Mesh mesh = build_hexagonal_lattice(spec);
  TopologyRules rules;
  rules.check_tethers = true;
  const TopologyReport topology = validate_topology(mesh, rules);
  out << "lattice " << nx << " x " << ny << ", l = " << link_length << ": " << topology.summary() << "\n";
  if (!topology.ok()) {
    report = out.str();
    return false;
  }
  using Exec = Kokkos::DefaultExecutionSpace;
  const Exec exec;
  ReplicaSetup setup{mesh, MembraneParameters{}, {0}};
  setup.parameters.link_length = link_length;
  const auto batch = make_replica_batch(exec, std::vector<ReplicaSetup>{setup});
  const auto start = std::chrono::steady_clock::now();
  compute_geometry(exec, batch);
  const HostGeometry geometry = download_geometry(exec, batch);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const MembraneParameters& p = setup.parameters;
  const double expected = kPi / 2 * p.kappa * p.c0 * p.c0 * p.epsilon2;
  out << "one protein field on the flat lattice (" << default_backend_name()
      << "): E = " << geometry.total_energy[0] << " kT, continuum (pi/2) kappa C0^2 eps^2 = " << expected
      << " kT (" << seconds * 1e3 << " ms)\n";
  report = out.str();
  return std::isfinite(geometry.total_energy[0]) &&
         std::abs(geometry.total_energy[0] - expected) < 0.01 * expected;
}

}  // namespace memtube
