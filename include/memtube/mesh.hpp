#pragma once
// Host-side description of one triangulated surface: positions, counter-clockwise 1-rings and the
// simulation box. Pure C++ (no Kokkos): built by lattice/mesh builders, checked by the topology
// validator, uploaded into a ReplicaBatch.
#include <array>
#include <vector>

#include "memtube/types.hpp"

namespace memtube {

// Box of the membrane. An axis that is not periodic is never wrapped (closed meshes, cylinders).
// z is never periodic.
struct Box {
  std::array<Real, 2> length{0.0, 0.0};
  std::array<bool, 2> periodic{false, false};
};

struct Mesh {
  std::vector<std::array<Real, 3>> positions;
  // rings[v] lists the neighbours of v counter-clockwise seen from the side the normals point to.
  std::vector<std::vector<int>> rings;
  Box box;

  int vertex_count() const { return static_cast<int>(positions.size()); }
};

// Displacement a - b with the minimum-image convention on the periodic axes of the box.
std::array<Real, 3> minimum_image_difference(const Box& box, const std::array<Real, 3>& a,
                                             const std::array<Real, 3>& b);

}  // namespace memtube
