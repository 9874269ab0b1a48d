#pragma once
// Closed (non-periodic) meshes: geometry tests now, vesicles later.
#include <vector>

#include "memtube/mesh.hpp"

namespace memtube {

// Rings from a triangle list whose triangles are all ccw seen from the outside. Throws
// std::invalid_argument if a vertex's triangles do not close into one fan (open boundary,
// non-manifold vertex, inconsistent orientation).
Mesh mesh_from_triangles(std::vector<std::array<Real, 3>> positions,
                         const std::vector<std::array<int, 3>>& triangles, Box box);

// Icosahedron subdivided `subdivisions` times, projected onto the sphere of the given radius:
// 10 * 4^s + 2 vertices (s = 4: 2562), outward ccw rings, no periodic axis.
Mesh build_icosphere(Real radius, int subdivisions);

}  // namespace memtube
