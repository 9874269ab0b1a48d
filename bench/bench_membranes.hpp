#pragma once
// The benchmark membrane: R replicas of the 30 x 30 lattice (N = 900, l = 1.3) with z noise and
// `proteins` fields spread over it (61 p + 13), as the paper's n_P = 14 runs.
#include <vector>

#include "memtube/lattice.hpp"
#include "memtube/replica_setup.hpp"

namespace memtube::bench {

inline std::vector<ReplicaSetup> benchmark_membranes(int replicas, int proteins, double z_noise,
                                                     double field_cutoff = 0.0, int side = 30) {
  std::vector<ReplicaSetup> setups;
  for (int r = 0; r < replicas; ++r) {
    LatticeSpec spec;
    spec.nx = spec.ny = side;
    spec.link_length = 1.3;
    spec.z_noise = z_noise;
    spec.seed = r;
    ReplicaSetup setup{build_hexagonal_lattice(spec), {}, {}};
    setup.parameters.field_cutoff = field_cutoff;
    for (int p = 0; p < proteins; ++p) setup.protein_vertices.push_back(61 * p + 13);
    setups.push_back(setup);
  }
  return setups;
}

}  // namespace memtube::bench
