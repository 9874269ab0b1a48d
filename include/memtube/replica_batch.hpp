#pragma once
// State of R replicas of the same vertex count as a struct of Kokkos Views. Replica index
// outermost and LayoutRight everywhere, so indexing, HDF5 order and benchmarks agree on every
// backend. Host code reaches the data only through mirrors (download_* functions).
#include <Kokkos_Core.hpp>
#include <cstdint>
#include <vector>

#include "memtube/replica_setup.hpp"

namespace memtube {

// Largest max_proteins x N with a per-field cache (2 MB per replica).
inline constexpr long kCachedFieldEntries = 1L << 18;

template <class ExecutionSpace>
struct ReplicaBatch {
  using execution_space = ExecutionSpace;
  using memory_space = typename ExecutionSpace::memory_space;
  template <class DataType>
  using View = Kokkos::View<DataType, Kokkos::LayoutRight, memory_space>;

  int replica_count = 0;
  int vertex_count = 0;
  int max_proteins = 0;

  // Configuration.
  View<Real** [3]> positions;     // (R, N, 3)
  View<int***> neighbors;         // (R, N, kMaxDegree) ccw 1-rings, unused slots -1
  View<int**> degree;             // (R, N)
  View<int**> protein_vertex;     // (R, max_proteins) host vertex of each field
  View<int*> protein_count;       // (R)
  View<int**> vertex_protein;     // (R, N) field hosted by the vertex, -1 if none
  View<Real**> protein_strength;  // (R, max_proteins) coupling of each field (amplitude strength * C0)
  View<int*> test_field;          // (R) index of the staged-insertion test field, -1 if none

  View<std::uint32_t*> replica_id;  // (R) keys the random numbers of each replica

  // Per-replica parameters: one batch can hold a whole sweep.
  View<Real*> kappa, sigma_bare, c0, epsilon2, field_cutoff, link_length;
  View<Real*> frame_tension;  // (R) tau of the box moves

  View<Real* [2]> box_length;  // (R, 2) Lx, Ly
  // (R, 2) the box of the starting lattice (ReplicaSetup::reference_box): box moves size the
  // checkerboard for its floor, so a resumed run at another box decomposes alike.
  View<Real* [2]> reference_box;
  View<int* [2]> box_periodic;  // (R, 2) 1 if the axis is periodic

  // Cached per-vertex geometry and energy (written by compute_geometry).
  View<Real**> vertex_area;               // (R, N) A_v
  View<Real** [3]> vertex_normal;         // (R, N, 3)
  View<Real** [2]> principal_curvatures;  // (R, N, 2) C1 >= C2
  View<Real**> mean_curvature;            // (R, N) H = (C1 + C2)/2
  View<Real**> spontaneous_curvature;     // (R, N) H0 of the protein fields
  // Small batches keep the value of each field at each vertex, (R, max_proteins, N), so a field
  // move needs one exponential per vertex instead of two (the same bits either way); above
  // kCachedFieldEntries per replica (large membranes) it is empty and the old values are
  // recomputed, which keeps memory linear in N.
  bool cached_field_contributions = false;
  View<Real***> field_contributions;
  View<Real**> vertex_energy;  // (R, N)
  View<Real*> total_energy;    // (R) sum of vertex_energy in vertex order, as of the last energy check or
                               // collective move
};

// Allocates a batch and copies the replicas in. All meshes must have the same vertex count and
// degrees <= kMaxDegree, protein vertices must be distinct and in range; throws
// std::invalid_argument otherwise. Geometry is not computed here (see compute_geometry).
// `cache_decision_fields` decides the per-field cache (which sets the summation order of field
// values, so it is part of the trajectory): the largest field count of the whole run, so that an
// MPI rank's share of the replicas decides as the whole run does; -1: this batch's largest.
template <class ExecutionSpace>
ReplicaBatch<ExecutionSpace> make_replica_batch(const ExecutionSpace& exec,
                                                const std::vector<ReplicaSetup>& replicas,
                                                int cache_decision_fields = -1);

// Host copies of a batch, indexed like the device views.
struct HostGeometry {
  int replica_count = 0, vertex_count = 0;
  std::vector<Real> vertex_area, vertex_normal, principal_curvatures, mean_curvature, spontaneous_curvature,
      vertex_energy, total_energy;
  std::vector<Real> box_length;  // (R, 2)
};

template <class ExecutionSpace>
HostGeometry download_geometry(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch);

// Mesh of one replica as it is now (positions and rings), for validation and output.
template <class ExecutionSpace>
Mesh download_mesh(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch, int replica);

// Host vertex of each field of one replica, in field order.
template <class ExecutionSpace>
std::vector<int> download_proteins(const ExecutionSpace& exec, const ReplicaBatch<ExecutionSpace>& batch,
                                   int replica);

// Every replica's mesh and field hosts in one transfer (one fence, one mirror per view): what an
// output event (checkpoint, snapshot, spectrum) downloads, instead of a fence and a copy per replica.
struct HostConfigurations {
  std::vector<Mesh> meshes;
  std::vector<std::vector<int>> proteins;
};
template <class ExecutionSpace>
HostConfigurations download_configurations(const ExecutionSpace& exec,
                                           const ReplicaBatch<ExecutionSpace>& batch);

}  // namespace memtube
