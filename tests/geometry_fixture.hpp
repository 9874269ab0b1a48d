#pragma once
// Runs compute_geometry for a list of replicas on one execution space and returns host copies.
#include <vector>

#include "backend_types.hpp"
#include "memtube/geometry.hpp"
#include "memtube/lattice.hpp"

namespace memtube::testing_support {

template <class Space>
HostGeometry geometry_of(const std::vector<ReplicaSetup>& replicas) {
  const Space exec;
  const auto batch = make_replica_batch(exec, replicas);
  compute_geometry(exec, batch);
  return download_geometry(exec, batch);
}

template <class Space>
HostGeometry geometry_of(const Mesh& mesh, const MembraneParameters& parameters = {},
                         const std::vector<int>& proteins = {}) {
  return geometry_of<Space>(std::vector<ReplicaSetup>{ReplicaSetup{mesh, parameters, proteins}});
}

template <class Space>
std::vector<Real> cotangent_curvature_of(const Mesh& mesh) {
  const Space exec;
  const auto batch = make_replica_batch(exec, std::vector<ReplicaSetup>{ReplicaSetup{mesh, {}, {}}});
  const auto curvature = compute_cotangent_mean_curvature(exec, batch);
  const auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), curvature);
  return std::vector<Real>(host.data(), host.data() + host.size());
}

// C1 and C2 of vertex v of replica r.
inline Real c1_of(const HostGeometry& g, int r, int v) {
  return g.principal_curvatures[2 * (r * g.vertex_count + v)];
}
inline Real c2_of(const HostGeometry& g, int r, int v) {
  return g.principal_curvatures[2 * (r * g.vertex_count + v) + 1];
}

}  // namespace memtube::testing_support
