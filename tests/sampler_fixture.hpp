#pragma once
// Membranes and helpers for the sampler tests.
#include <cstdint>
#include <cstring>
#include <vector>

#include "geometry_fixture.hpp"
#include "memtube/sampler.hpp"

namespace memtube::testing_support {

// nx x ny membrane with z noise and `proteins` fields spread over the lattice.
inline ReplicaSetup membrane(int nx, int ny, Real link_length, int proteins, std::uint64_t seed,
                             Real z_noise = 0.05) {
  LatticeSpec spec;
  spec.nx = nx;
  spec.ny = ny;
  spec.link_length = link_length;
  spec.z_noise = z_noise;
  spec.seed = seed;
  ReplicaSetup setup{build_hexagonal_lattice(spec), MembraneParameters{}, {}};
  setup.parameters.link_length = link_length;
  const int n = nx * ny;
  for (int p = 0; p < proteins; ++p) setup.protein_vertices.push_back((p * 37 + 5) % n);
  return setup;
}

// 24 x 28 vertices (31.2 x 31.5), fields cut off at 1.5: cells of 7.8 x 7.9 hold a field's range
// twice plus the reach of a move, so the automatic decomposition of many_cells (cells >= 7.5
// wide) puts the vertex, flip and protein phases on 4 x 4 cells, four per colour.
inline ReplicaSetup wide_membrane(std::uint64_t seed, int fields) {
  ReplicaSetup setup = membrane(24, 28, 1.3, fields, seed, 0.1);
  setup.parameters.field_cutoff = 1.5;
  setup.parameters.epsilon2 = 1.0;
  return setup;
}

inline SamplerSettings many_cells(std::uint64_t seed, int team_size) {
  SamplerSettings settings;
  settings.seed = seed;
  settings.auto_cell_width = 7.5;
  settings.team_size = team_size;
  settings.energy_check_interval = 50;
  settings.energy_tolerance = 1e-11;
  return settings;
}

// `setup` with the current mesh and field sites of replica `replica` of a sampler's batch.
template <class Space>
ReplicaSetup state_of(const Space& exec, const ReplicaBatch<Space>& batch, const ReplicaSetup& setup,
                      int replica = 0) {
  ReplicaSetup now = setup;
  now.mesh = download_mesh(exec, batch, replica);
  now.protein_vertices = download_proteins(exec, batch, replica);
  return now;
}

// Full energy of a replica (geometry and fields recomputed from scratch), in vertex order.
template <class Space>
double total_energy(const ReplicaSetup& setup) {
  const HostGeometry g = geometry_of<Space>(std::vector<ReplicaSetup>{setup});
  double sum = 0;
  for (double e : g.vertex_energy) sum += e;
  return sum;
}

// FNV-1a over positions, rings and protein sites of every replica.
template <class Space>
std::uint64_t state_hash(const Space& exec, const ReplicaBatch<Space>& batch) {
  std::uint64_t hash = 1469598103934665603ull;
  auto mix = [&hash](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) hash = (hash ^ p[i]) * 1099511628211ull;
  };
  for (int r = 0; r < batch.replica_count; ++r) {
    const Mesh mesh = download_mesh(exec, batch, r);
    for (const auto& p : mesh.positions) mix(p.data(), sizeof(Real) * 3);
    for (const auto& ring : mesh.rings) mix(ring.data(), sizeof(int) * ring.size());
    const auto proteins = download_proteins(exec, batch, r);
    mix(proteins.data(), sizeof(int) * proteins.size());
  }
  return hash;
}

// Each replica run alone for `steps` has the positions and box it has as one of `setups` in a
// batch: its trajectory depends on its replica id only (docs/sampler.md, random numbers).
template <class Space>
void expect_replicas_alone_as_in_batch(const std::vector<ReplicaSetup>& setups,
                                       const SamplerSettings& settings, std::int64_t steps) {
  const Space exec;
  Sampler<Space> batch(exec, make_replica_batch(exec, setups), settings);
  batch.run(steps);
  for (std::size_t r = 0; r < setups.size(); ++r) {
    Sampler<Space> alone(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setups[r]}), settings);
    alone.run(steps);
    const Mesh alone_mesh = download_mesh(exec, alone.batch(), 0),
               batch_mesh = download_mesh(exec, batch.batch(), r);
    EXPECT_EQ(alone_mesh.positions, batch_mesh.positions) << "replica " << r;
    EXPECT_EQ(alone_mesh.box.length, batch_mesh.box.length) << "replica " << r;
  }
}

// Link flip on a host mesh, written independently of the kernel: a-b (b in ring slot `slot` of a)
// becomes c-d.
inline Mesh flipped(Mesh mesh, int a, int slot) {
  auto& ring_a = mesh.rings[a];
  const int degree = static_cast<int>(ring_a.size());
  const int b = ring_a[slot], c = ring_a[(slot + 1) % degree], d = ring_a[(slot + degree - 1) % degree];
  auto erase = [](std::vector<int>& ring, int v) { ring.erase(std::find(ring.begin(), ring.end(), v)); };
  auto insert_after = [](std::vector<int>& ring, int after, int v) {
    ring.insert(std::find(ring.begin(), ring.end(), after) + 1, v);
  };
  erase(mesh.rings[a], b);
  erase(mesh.rings[b], a);
  insert_after(mesh.rings[c], a, d);
  insert_after(mesh.rings[d], b, c);
  return mesh;
}

}  // namespace memtube::testing_support
