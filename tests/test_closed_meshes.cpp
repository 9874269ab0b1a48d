#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "memtube/closed_meshes.hpp"
#include "memtube/topology_validator.hpp"

namespace memtube {
namespace {

TEST(Icosphere, IsAValidClosedSphere) {
  for (int s = 0; s <= 4; ++s) {
    const Mesh mesh = build_icosphere(3.0, s);
    EXPECT_EQ(mesh.vertex_count(), 10 * (1 << (2 * s)) + 2);
    TopologyRules rules;
    rules.euler_characteristic = 2;
    const TopologyReport report = validate_topology(mesh, rules);
    EXPECT_TRUE(report.ok()) << report.summary();
    for (const auto& p : mesh.positions) ASSERT_NEAR(std::hypot(p[0], p[1], p[2]), 3.0, 1e-12);
  }
}

TEST(Icosphere, TrianglesFaceOutward) {
  const Mesh mesh = build_icosphere(1.0, 2);
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const auto& ring = mesh.rings[v];
    const auto& c = mesh.positions[v];
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const auto& a = mesh.positions[ring[k]];
      const auto& b = mesh.positions[ring[(k + 1) % ring.size()]];
      const double u[3] = {a[0] - c[0], a[1] - c[1], a[2] - c[2]};
      const double w[3] = {b[0] - c[0], b[1] - c[1], b[2] - c[2]};
      const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
      ASSERT_GT(n[0] * c[0] + n[1] * c[1] + n[2] * c[2], 0.0) << "vertex " << v;
    }
  }
}

TEST(MeshFromTriangles, RejectsOpenAndInconsistentSurfaces) {
  std::vector<std::array<Real, 3>> points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<std::array<int, 3>> tetrahedron = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  EXPECT_NO_THROW(mesh_from_triangles(points, tetrahedron, Box{}));
  const std::vector<std::array<int, 3>> open = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}};
  EXPECT_THROW(mesh_from_triangles(points, open, Box{}), std::invalid_argument);
  const std::vector<std::array<int, 3>> flipped = {{0, 1, 2}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  EXPECT_THROW(mesh_from_triangles(points, flipped, Box{}), std::invalid_argument);
}

}  // namespace
}  // namespace memtube
