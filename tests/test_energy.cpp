// Helfrich energy with protein fields (docs/method.md section 3 exact values).
#include <cmath>

#include "geometry_fixture.hpp"

namespace memtube {
namespace {

template <class Space>
class FieldEnergy : public ::testing::Test {};
TYPED_TEST_SUITE(FieldEnergy, testing_support::ExecutionSpaces);

Mesh flat_lattice(Real link_length) {
  LatticeSpec spec;
  spec.link_length = link_length;
  return build_hexagonal_lattice(spec);
}

TYPED_TEST(FieldEnergy, OneFieldOnFlatLatticeMatchesContinuumIntegral) {
  // (kappa/2) C0^2 sum_v A_v exp(-r^2/eps^2) = (pi/2) kappa C0^2 eps^2 on a flat membrane.
  const struct { Real c0, expected; } cases[] = {{0.8, 126.67}, {0.7, 97.0}, {0.6, 71.3}, {0.5, 49.5}};
  for (const Real link_length : {1.25, 1.3, 1.35}) {
    for (const auto& c : cases) {
      MembraneParameters p;
      p.kappa = 20;
      p.c0 = c.c0;
      p.epsilon2 = 6.3;
      const HostGeometry g = testing_support::geometry_of<TypeParam>(flat_lattice(link_length), p, {465});
      const Real continuum = kPi / 2 * p.kappa * p.c0 * p.c0 * p.epsilon2;
      EXPECT_NEAR(g.total_energy[0] / continuum, 1.0, 2e-4) << "l = " << link_length << " C0 = " << c.c0;
      EXPECT_NEAR(g.total_energy[0], c.expected, 0.06) << "l = " << link_length << " C0 = " << c.c0;
      EXPECT_DOUBLE_EQ(g.spontaneous_curvature[465], p.c0);  // the host vertex carries C0
    }
  }
}

TYPED_TEST(FieldEnergy, FieldsAddAndWrapAcrossTheBox) {
  MembraneParameters p;
  const Mesh mesh = flat_lattice(1.3);
  // Vertex 0 sits at the box corner: its field must reach vertices across both periodic edges.
  const HostGeometry corner = testing_support::geometry_of<TypeParam>(mesh, p, {0});
  const HostGeometry middle = testing_support::geometry_of<TypeParam>(mesh, p, {465});
  EXPECT_NEAR(corner.total_energy[0], middle.total_energy[0], 1e-9 * middle.total_energy[0]);
  const int across_x = 29, across_y = 30 * 29;  // left and lower neighbours through the boundary
  EXPECT_NEAR(corner.spontaneous_curvature[across_x], p.c0 * std::exp(-1.3 * 1.3 / (2 * p.epsilon2)), 1e-14);
  EXPECT_NEAR(corner.spontaneous_curvature[across_y], p.c0 * std::exp(-1.3 * 1.3 / (2 * p.epsilon2)), 1e-14);

  // Two fields: H0 is the sum of both Gaussians.
  const HostGeometry both = testing_support::geometry_of<TypeParam>(mesh, p, {0, 465});
  for (int v = 0; v < both.vertex_count; ++v) {
    ASSERT_NEAR(both.spontaneous_curvature[v],
                corner.spontaneous_curvature[v] + middle.spontaneous_curvature[v], 1e-14);
  }
}

TYPED_TEST(FieldEnergy, TensionAddsSigmaTimesArea) {
  MembraneParameters p;
  p.c0 = 0;
  p.sigma_bare = 0.25;
  const HostGeometry g = testing_support::geometry_of<TypeParam>(flat_lattice(1.3), p);
  const Real area = 900 * 1.3 * 1.3 * std::sqrt(3.0) / 2;
  EXPECT_NEAR(g.total_energy[0], 0.25 * area, 1e-9);
}

TYPED_TEST(FieldEnergy, CutoffTruncatesTheField) {
  MembraneParameters exact, truncated;
  truncated.field_cutoff = 4.3 * std::sqrt(exact.epsilon2);
  const Mesh mesh = flat_lattice(1.3);
  const HostGeometry a = testing_support::geometry_of<TypeParam>(mesh, exact, {465});
  const HostGeometry b = testing_support::geometry_of<TypeParam>(mesh, truncated, {465});
  EXPECT_NEAR(b.total_energy[0] / a.total_energy[0], 1.0, 1e-4);  // docs/method.md: r_c = 4.3 eps
  int zeroed = 0;
  for (int v = 0; v < a.vertex_count; ++v) zeroed += (b.spontaneous_curvature[v] == 0.0);
  EXPECT_GT(zeroed, 0);
}

}  // namespace
}  // namespace memtube
