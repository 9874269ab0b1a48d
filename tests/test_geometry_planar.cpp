// Shape-operator curvature on periodic and open-axis meshes: flat lattice, sinusoid, dome,
// saddle, cylinder (docs/method.md section 2 signs and values).
#include <algorithm>
#include <cmath>

#include "geometry_fixture.hpp"
#include "memtube/topology_validator.hpp"
#include "test_meshes.hpp"

namespace memtube {
namespace {

using testing_support::c1_of;
using testing_support::c2_of;

template <class Space>
class PlanarGeometry : public ::testing::Test {};
TYPED_TEST_SUITE(PlanarGeometry, testing_support::ExecutionSpaces);

TYPED_TEST(PlanarGeometry, FlatLatticeHasZeroCurvatureAndExactArea) {
  LatticeSpec spec;
  spec.link_length = 1.3;
  const HostGeometry g = testing_support::geometry_of<TypeParam>(build_hexagonal_lattice(spec));
  const Real hexagon_share = spec.link_length * spec.link_length * std::sqrt(3.0) / 2.0;
  for (int v = 0; v < g.vertex_count; ++v) {
    ASSERT_LE(std::abs(c1_of(g, 0, v)), 1e-12) << "vertex " << v;
    ASSERT_LE(std::abs(c2_of(g, 0, v)), 1e-12) << "vertex " << v;
    ASSERT_NEAR(g.vertex_area[v], hexagon_share, 1e-12);
    ASSERT_NEAR(g.vertex_normal[3 * v + 2], 1.0, 1e-15);
    ASSERT_EQ(g.vertex_normal[3 * v], 0.0);
  }
  EXPECT_LE(std::abs(g.total_energy[0]), 1e-18);
}

TYPED_TEST(PlanarGeometry, SinusoidMatchesMongeMeanCurvature) {
  LatticeSpec spec;
  spec.nx = 60;
  spec.ny = 60;
  spec.link_length = 1.0;
  const Real length_x = spec.nx * spec.link_length;
  const Real q = 2 * kPi * 3 / length_x, amplitude = 0.8;  // q a0 = 0.31, q a = 0.25
  Mesh mesh = build_hexagonal_lattice(spec);
  for (auto& p : mesh.positions) p[2] = amplitude * std::sin(q * p[0]);
  const HostGeometry g = testing_support::geometry_of<TypeParam>(mesh);
  const auto cotangent = testing_support::cotangent_curvature_of<TypeParam>(mesh);
  const Real peak = amplitude * q * q / 2;
  Real worst = 0, worst_cotangent = 0;
  for (int v = 0; v < g.vertex_count; ++v) {
    const Real x = mesh.positions[v][0];
    const Real expected = testing_support::monge_mean_curvature_1d(-amplitude * q * q * std::sin(q * x),
                                                                   amplitude * q * std::cos(q * x));
    worst = std::max(worst, std::abs(g.mean_curvature[v] - expected));
    worst_cotangent = std::max(worst_cotangent, std::abs(cotangent[v] - g.mean_curvature[v]));
    EXPECT_NEAR(c2_of(g, 0, v), std::min(0.0, 2 * expected), 0.03 * 2 * peak);
  }
  EXPECT_LT(worst / peak, 0.03) << "largest deviation from the analytic H, relative to its peak";
  EXPECT_LT(worst_cotangent / peak, 0.02) << "shape operator vs cotangent Laplacian";
}

TYPED_TEST(PlanarGeometry, DomeHasPositiveAndSaddleHasMixedCurvatures) {
  LatticeSpec spec;
  spec.link_length = 1.0;
  const Real radius = 20.0;
  int centre = -1;
  const Mesh dome = testing_support::height_field_lattice(
      spec, [radius](Real x, Real y) { return -(x * x + y * y) / (2 * radius); }, centre);
  const HostGeometry gd = testing_support::geometry_of<TypeParam>(dome);
  EXPECT_NEAR(c1_of(gd, 0, centre) * radius, 1.0, 0.02);
  EXPECT_NEAR(c2_of(gd, 0, centre) * radius, 1.0, 0.02);

  const Mesh saddle = testing_support::height_field_lattice(
      spec, [radius](Real x, Real y) { return (x * x - y * y) / (2 * radius); }, centre);
  const HostGeometry gs = testing_support::geometry_of<TypeParam>(saddle);
  EXPECT_NEAR(c1_of(gs, 0, centre) * radius, 1.0, 0.02);
  EXPECT_NEAR(c2_of(gs, 0, centre) * radius, -1.0, 0.02);
  EXPECT_NEAR(gs.mean_curvature[centre] * radius, 0.0, 0.02);

  // A bump pushed up (a protrusion) has H > 0; the same bump pushed down has H < 0.
  const Mesh dip = testing_support::height_field_lattice(
      spec, [radius](Real x, Real y) { return (x * x + y * y) / (2 * radius); }, centre);
  EXPECT_LT(testing_support::geometry_of<TypeParam>(dip).mean_curvature[centre], 0.0);
}

TYPED_TEST(PlanarGeometry, PeriodicCylinder) {
  const Real radius = 4.0;
  const Mesh cylinder = testing_support::periodic_cylinder(radius, 24, 30);
  ASSERT_TRUE(validate_topology(cylinder).ok()) << validate_topology(cylinder).summary();
  const HostGeometry g = testing_support::geometry_of<TypeParam>(cylinder);
  const auto cotangent = testing_support::cotangent_curvature_of<TypeParam>(cylinder);
  for (int v = 0; v < g.vertex_count; ++v) {
    EXPECT_NEAR(c1_of(g, 0, v) * radius, 1.0, 0.02) << "vertex " << v;
    EXPECT_NEAR(c2_of(g, 0, v) * radius, 0.0, 0.02) << "vertex " << v;
    EXPECT_NEAR(cotangent[v] / g.mean_curvature[v], 1.0, 0.02) << "vertex " << v;
  }
}

}  // namespace
}  // namespace memtube
