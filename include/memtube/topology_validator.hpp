#pragma once
// Checks a mesh for the invariants every move must preserve. Used by tests and debug builds.
#include <string>
#include <vector>

#include "memtube/mesh.hpp"

namespace memtube {

struct TopologyRules {
  int min_degree = 3;
  int max_degree = kMaxDegree;
  int euler_characteristic = 0;  // V - E + F: 0 for the periodic membrane (torus), 2 for a sphere
  bool check_tethers = false;    // every bond a0^2 < l^2 < 3 a0^2 under the minimum image
  Real min_tether_sq = 1.0;
  Real max_tether_sq = 3.0;
};

struct TopologyReport {
  std::vector<std::string> problems;  // empty when the mesh is valid; first few problems only
  int vertices = 0, edges = 0, faces = 0;
  bool ok() const { return problems.empty(); }
  std::string summary() const;
};

// Every ring has distinct valid neighbours and a degree within bounds; adjacency is symmetric;
// every triangle (v, n_k, n_k+1) appears in the rings of its three corners with the same
// orientation (so every edge borders exactly two consistently oriented triangles); V - E + F
// matches; optionally the tether lengths are within bounds.
TopologyReport validate_topology(const Mesh& mesh, const TopologyRules& rules = {});

}  // namespace memtube
