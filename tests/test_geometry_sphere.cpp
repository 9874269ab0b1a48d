// Shape-operator curvature on a closed icosphere (docs/method.md section 2 reference values).
#include <cmath>
#include <numeric>

#include "geometry_fixture.hpp"
#include "memtube/closed_meshes.hpp"
#include "memtube/topology_validator.hpp"

namespace memtube {
namespace {

using testing_support::c1_of;
using testing_support::c2_of;

template <class Space>
class SphereGeometry : public ::testing::Test {};
TYPED_TEST_SUITE(SphereGeometry, testing_support::ExecutionSpaces);

constexpr Real kRadius = 6.0;
constexpr int kRelaxSweeps = 30;

// Icosphere relaxed by umbrella smoothing projected back onto the sphere: the plain icosphere's
// triangles are sheared along the 30 edges of the icosahedron, which makes C1 and C2 at those
// midpoints split by +-6% (H stays within 0.3%).
Mesh relaxed_icosphere(Real radius, int subdivisions, int sweeps) {
  Mesh mesh = build_icosphere(radius, subdivisions);
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    auto next = mesh.positions;
    for (int v = 0; v < mesh.vertex_count(); ++v) {
      std::array<Real, 3> centroid{0, 0, 0};
      for (const int u : mesh.rings[v]) {
        for (int a = 0; a < 3; ++a) centroid[a] += mesh.positions[u][a] / mesh.rings[v].size();
      }
      const Real norm = std::hypot(centroid[0], centroid[1], centroid[2]);
      for (int a = 0; a < 3; ++a) next[v][a] = radius * centroid[a] / norm;
    }
    mesh.positions = next;
  }
  return mesh;
}

// The shape operator with the barycentric vertex area (docs/method.md) is exact only for six-fold
// fans: a regular d-fan on a sphere gives C = 3 / (4 cos^2(pi/d)) / R (docs/geometry.md), so the
// 12 five-fold vertices of an icosphere read 14.6% high. Those and their rings are checked
// against that law; every other vertex against 1/R.
Real regular_fan_factor(int degree) {
  const Real c = std::cos(kPi / degree);
  return 3.0 / (4.0 * c * c);
}

TYPED_TEST(SphereGeometry, PrincipalCurvaturesAreOneOverRadius) {
  const Mesh sphere = relaxed_icosphere(kRadius, 4, kRelaxSweeps);  // 2562 vertices
  ASSERT_EQ(sphere.vertex_count(), 2562);
  const HostGeometry g = testing_support::geometry_of<TypeParam>(sphere);
  std::vector<bool> near_five_fold(sphere.vertex_count(), false);
  for (int v = 0; v < sphere.vertex_count(); ++v) {
    if (sphere.rings[v].size() != 5) continue;
    near_five_fold[v] = true;
    for (const int u : sphere.rings[v]) near_five_fold[u] = true;
  }
  Real c1_sum = 0, c2_sum = 0;
  int regular = 0;
  for (int v = 0; v < g.vertex_count; ++v) {
    const Real c1 = c1_of(g, 0, v), c2 = c2_of(g, 0, v);
    EXPECT_GE(c1, c2);
    c1_sum += c1;
    c2_sum += c2;
    if (sphere.rings[v].size() == 5) {
      EXPECT_NEAR(c1 * kRadius / regular_fan_factor(5), 1.0, 0.01) << "five-fold vertex " << v;
      EXPECT_NEAR(c2 * kRadius / regular_fan_factor(5), 1.0, 0.01) << "five-fold vertex " << v;
    } else if (near_five_fold[v]) {
      EXPECT_NEAR(c1 * kRadius, 1.0, 0.08) << "vertex " << v << " next to a five-fold vertex";
      EXPECT_NEAR(c2 * kRadius, 1.0, 0.08) << "vertex " << v << " next to a five-fold vertex";
    } else {
      ++regular;
      EXPECT_NEAR(c1 * kRadius, 1.0, 0.05) << "vertex " << v;
      EXPECT_NEAR(c2 * kRadius, 1.0, 0.05) << "vertex " << v;
    }
  }
  EXPECT_EQ(regular, 2562 - 12 * 6);
  EXPECT_NEAR(c1_sum / g.vertex_count * kRadius, 1.0, 0.01);
  EXPECT_NEAR(c2_sum / g.vertex_count * kRadius, 1.0, 0.01);
}

TYPED_TEST(SphereGeometry, AreaNormalsAndBendingEnergy) {
  const Mesh sphere = relaxed_icosphere(kRadius, 4, kRelaxSweeps);
  MembraneParameters parameters;
  parameters.kappa = 20.0;
  parameters.c0 = 0.0;
  const HostGeometry g = testing_support::geometry_of<TypeParam>(sphere, parameters);
  const Real area = std::accumulate(g.vertex_area.begin(), g.vertex_area.end(), 0.0);
  EXPECT_NEAR(area / (4 * kPi * kRadius * kRadius), 1.0, 0.005);
  for (int v = 0; v < g.vertex_count; ++v) {  // outward unit normals
    const auto& p = sphere.positions[v];
    const Real radial = (g.vertex_normal[3 * v] * p[0] + g.vertex_normal[3 * v + 1] * p[1] +
                         g.vertex_normal[3 * v + 2] * p[2]) /
                        kRadius;
    ASSERT_GT(radial, 0.999) << "vertex " << v;
  }
  EXPECT_NEAR(g.total_energy[0] / (8 * kPi * parameters.kappa), 1.0, 0.02);
  // The energy does not depend on the radius (scale invariance of the bending energy).
  const HostGeometry large =
      testing_support::geometry_of<TypeParam>(relaxed_icosphere(4 * kRadius, 4, kRelaxSweeps), parameters);
  EXPECT_NEAR(large.total_energy[0] / g.total_energy[0], 1.0, 1e-9);
}

TYPED_TEST(SphereGeometry, ReversedOrientationFlipsBothSigns) {
  Mesh sphere = relaxed_icosphere(kRadius, 3, kRelaxSweeps);
  for (auto& ring : sphere.rings) std::reverse(ring.begin(), ring.end());
  TopologyRules rules;
  rules.euler_characteristic = 2;
  ASSERT_TRUE(validate_topology(sphere, rules).ok());  // consistently reversed is still valid
  const HostGeometry g = testing_support::geometry_of<TypeParam>(sphere);
  for (int v = 0; v < g.vertex_count; ++v) {
    const Real expected = -regular_fan_factor(static_cast<int>(sphere.rings[v].size())) / kRadius;
    EXPECT_NEAR(c1_of(g, 0, v) / expected, 1.0, 0.05) << "vertex " << v;
    EXPECT_NEAR(c2_of(g, 0, v) / expected, 1.0, 0.05) << "vertex " << v;
  }
}

TYPED_TEST(SphereGeometry, CotangentMeanCurvatureAgrees) {
  const Mesh sphere = relaxed_icosphere(kRadius, 4, kRelaxSweeps);
  const HostGeometry g = testing_support::geometry_of<TypeParam>(sphere);
  const auto cotangent = testing_support::cotangent_curvature_of<TypeParam>(sphere);
  for (int v = 0; v < g.vertex_count; ++v) {
    EXPECT_NEAR(cotangent[v] * kRadius, 1.0, 0.02) << "vertex " << v;
    if (sphere.rings[v].size() == 6) {
      EXPECT_NEAR(cotangent[v] / g.mean_curvature[v], 1.0, 0.02) << "vertex " << v;
    }
  }
}

}  // namespace
}  // namespace memtube
