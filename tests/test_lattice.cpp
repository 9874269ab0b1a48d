#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "memtube/lattice.hpp"
#include "memtube/topology_validator.hpp"

namespace memtube {
namespace {

TEST(Lattice, DefaultIsThirtyByThirtyTorus) {
  LatticeSpec spec;
  const Mesh mesh = build_hexagonal_lattice(spec);
  ASSERT_EQ(mesh.vertex_count(), 900);
  EXPECT_DOUBLE_EQ(mesh.box.length[0], 30 * spec.link_length);
  EXPECT_DOUBLE_EQ(mesh.box.length[1], 15 * std::sqrt(3.0) * spec.link_length);
  EXPECT_NEAR(projected_area(spec), 900 * std::sqrt(3.0) / 2 * spec.link_length * spec.link_length, 1e-9);
  TopologyRules rules;
  rules.check_tethers = true;
  const TopologyReport report = validate_topology(mesh, rules);
  EXPECT_TRUE(report.ok()) << report.summary();
  EXPECT_EQ(report.edges, 2700);  // N_L = 3N
  EXPECT_EQ(report.faces, 1800);  // 2N triangles
}

TEST(Lattice, VertexPlacementAndRingsFollowTheSpec) {
  LatticeSpec spec;
  spec.link_length = 1.2;
  const Mesh mesh = build_hexagonal_lattice(spec);
  const int v = 3 + 30 * 5;  // odd row
  EXPECT_DOUBLE_EQ(mesh.positions[v][0], 1.2 * 3.5);
  EXPECT_DOUBLE_EQ(mesh.positions[v][1], 1.2 * std::sqrt(3.0) / 2 * 5);
  const std::vector<int> odd_ring = {4 + 150, 4 + 180, 3 + 180, 2 + 150, 3 + 120, 4 + 120};
  EXPECT_EQ(mesh.rings[v], odd_ring);
  const std::vector<int> even_ring = {1, 30, 29 + 30, 29, 29 + 870, 870};  // vertex 0 wraps
  EXPECT_EQ(mesh.rings[0], even_ring);
  for (int u = 0; u < mesh.vertex_count(); ++u) {
    for (const int w : mesh.rings[u]) {
      const auto d = minimum_image_difference(mesh.box, mesh.positions[w], mesh.positions[u]);
      ASSERT_NEAR(std::hypot(d[0], d[1], d[2]), 1.2, 1e-12);
    }
  }
}

TEST(Lattice, NoiseIsSeededAndBounded) {
  LatticeSpec spec;
  spec.z_noise = 0.05;
  spec.seed = 7;
  const Mesh a = build_hexagonal_lattice(spec);
  const Mesh b = build_hexagonal_lattice(spec);
  spec.seed = 8;
  const Mesh c = build_hexagonal_lattice(spec);
  int differ = 0;
  double max_abs = 0;
  for (int v = 0; v < a.vertex_count(); ++v) {
    ASSERT_EQ(a.positions[v][2], b.positions[v][2]);
    differ += a.positions[v][2] != c.positions[v][2];
    max_abs = std::max(max_abs, std::abs(a.positions[v][2]));
  }
  EXPECT_EQ(differ, a.vertex_count());
  EXPECT_LE(max_abs, 0.05);
  EXPECT_GT(max_abs, 0.04);
}

TEST(Lattice, RejectsBadSpecs) {
  LatticeSpec odd;
  odd.ny = 29;
  EXPECT_THROW(build_hexagonal_lattice(odd), std::invalid_argument);
  LatticeSpec tiny;
  tiny.nx = 2;
  EXPECT_THROW(build_hexagonal_lattice(tiny), std::invalid_argument);
  LatticeSpec zero;
  zero.link_length = 0;
  EXPECT_THROW(build_hexagonal_lattice(zero), std::invalid_argument);
}

}  // namespace
}  // namespace memtube
