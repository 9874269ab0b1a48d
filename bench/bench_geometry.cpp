// Full geometry + field + energy recomputation (memtube::vertex_geometry) over R replicas of the
// 30 x 30 membrane with 14 fields: vertices per second.
#include <benchmark/benchmark.h>

#include <chrono>

#include "memtube/geometry.hpp"
#include "memtube/lattice.hpp"

namespace {

using Exec = Kokkos::DefaultExecutionSpace;

void Geometry(benchmark::State& state) {
  const int replicas = static_cast<int>(state.range(0));
  std::vector<memtube::ReplicaSetup> setups;
  for (int r = 0; r < replicas; ++r) {
    memtube::LatticeSpec spec;
    spec.z_noise = 0.1;
    spec.seed = r;
    memtube::ReplicaSetup setup{memtube::build_hexagonal_lattice(spec), {}, {}};
    for (int p = 0; p < 14; ++p) setup.protein_vertices.push_back(61 * p + 13);
    setups.push_back(setup);
  }
  const Exec exec;
  const auto batch = memtube::make_replica_batch(exec, setups);
  memtube::compute_geometry(exec, batch);  // warm-up
  exec.fence();
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    memtube::compute_geometry(exec, batch);
    exec.fence();
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const double vertices = static_cast<double>(replicas) * batch.vertex_count;
  state.counters["vertices_per_s"] =
      benchmark::Counter(vertices, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["replicas"] = replicas;
}

BENCHMARK(Geometry)->Arg(1)->Arg(16)->Arg(256)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace
