#pragma once
// Snapshots of all replicas at one step, each in its own HDF5 file written once and atomically,
// and an XDMF sidecar that ParaView opens as a time series (docs/output.md). Periodic images are
// unwrapped per triangle (three points of its own per triangle, the minimum image of its first
// corner), so triangles that cross the box edge do not stretch across the picture. Pure C++.
#include <cstdint>
#include <string>
#include <vector>

#include "memtube/mesh.hpp"

namespace memtube {

struct SnapshotFrame {
  std::int64_t step = 0;
  std::vector<Mesh> meshes;                              // one per replica, same vertex count
  std::vector<std::vector<int>> proteins;                // host vertices of the fields, per replica
  std::vector<std::vector<Real>> mean_curvature;         // H per vertex, per replica
  std::vector<std::vector<Real>> spontaneous_curvature;  // H0 per vertex, per replica
};

// Returns the FNV-1a hash of the file's bytes (hdf5::file_hash), which the results file lists.
std::uint64_t write_snapshot_file(const std::string& path, const SnapshotFrame& frame);

// The hash write_snapshot_file returned for this file, recomputed from its bytes.
std::uint64_t snapshot_file_hash(const std::string& path);

// Reads meshes and protein sites back (tests, analysis).
SnapshotFrame read_snapshot_file(const std::string& path);

// Triangles of a closed or periodic mesh, each once, corners ccw: (v, ring[k], ring[k+1]) with v
// the smallest index.
std::vector<std::array<int, 3>> mesh_triangles(const Mesh& mesh);

// Writes `xdmf_path` (atomically) listing every snapshot file (paths relative to the XDMF file)
// as one time step holding one grid per replica.
void write_xdmf(const std::string& xdmf_path, const std::vector<std::int64_t>& steps,
                const std::vector<std::string>& files, int replica_count, int triangle_count);

}  // namespace memtube
