#include "memtube/closed_meshes.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

namespace memtube {

Mesh mesh_from_triangles(std::vector<std::array<Real, 3>> positions,
                         const std::vector<std::array<int, 3>>& triangles, Box box) {
  const int n = static_cast<int>(positions.size());
  // For each vertex v, the ccw triangle (v, a, b) says "b follows a" in v's ring.
  std::vector<std::map<int, int>> successor(n);
  for (const auto& t : triangles) {
    for (int corner = 0; corner < 3; ++corner) {
      const int v = t[corner], a = t[(corner + 1) % 3], b = t[(corner + 2) % 3];
      if (v < 0 || v >= n || a < 0 || a >= n || b < 0 || b >= n) {
        throw std::invalid_argument("triangle references a vertex outside the mesh");
      }
      if (!successor[v].emplace(a, b).second) {
        throw std::invalid_argument("vertex " + std::to_string(v) +
                                    ": two triangles share an oriented edge (inconsistent orientation)");
      }
    }
  }
  Mesh mesh;
  mesh.positions = std::move(positions);
  mesh.box = box;
  mesh.rings.resize(n);
  for (int v = 0; v < n; ++v) {
    const auto& next = successor[v];
    if (next.empty()) throw std::invalid_argument("vertex " + std::to_string(v) + " is in no triangle");
    auto& ring = mesh.rings[v];
    int current = next.begin()->first;
    for (std::size_t step = 0; step < next.size(); ++step) {
      ring.push_back(current);
      const auto it = next.find(current);
      if (it == next.end()) {
        throw std::invalid_argument("vertex " + std::to_string(v) + " lies on an open boundary");
      }
      current = it->second;
    }
    if (current != ring.front()) {
      throw std::invalid_argument("vertex " + std::to_string(v) + ": triangles do not form one fan");
    }
  }
  return mesh;
}

Mesh build_icosphere(Real radius, int subdivisions) {
  if (!(radius > 0.0) || subdivisions < 0 || subdivisions > 7) {
    throw std::invalid_argument("icosphere needs radius > 0 and 0 <= subdivisions <= 7");
  }
  const Real phi = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<std::array<Real, 3>> points = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
                                             {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
                                             {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
  std::vector<std::array<int, 3>> triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                               {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                               {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                               {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  auto project = [radius](std::array<Real, 3> p) {
    const Real norm = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    return std::array<Real, 3>{radius * p[0] / norm, radius * p[1] / norm, radius * p[2] / norm};
  };
  for (auto& p : points) p = project(p);
  for (int level = 0; level < subdivisions; ++level) {
    std::map<std::pair<int, int>, int> midpoint_of;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto found = midpoint_of.find(key);
      if (found != midpoint_of.end()) return found->second;
      const auto& pa = points[a];
      const auto& pb = points[b];
      points.push_back(project({(pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2, (pa[2] + pb[2]) / 2}));
      const int index = static_cast<int>(points.size()) - 1;
      midpoint_of.emplace(key, index);
      return index;
    };
    std::vector<std::array<int, 3>> finer;
    finer.reserve(triangles.size() * 4);
    for (const auto& t : triangles) {
      const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      finer.push_back({t[0], ab, ca});
      finer.push_back({t[1], bc, ab});
      finer.push_back({t[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    triangles = std::move(finer);
  }
  return mesh_from_triangles(std::move(points), triangles, Box{});
}

}  // namespace memtube
