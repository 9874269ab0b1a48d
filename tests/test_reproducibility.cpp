// Bitwise reproducibility: every backend (and, through ctest, 1 and 2 OpenMP threads) gives the
// same bits as Serial, and a replica computes the same in a batch as alone.
#include <cstring>

#include "geometry_fixture.hpp"

namespace memtube {
namespace {

std::vector<ReplicaSetup> mixed_replicas() {
  std::vector<ReplicaSetup> replicas;
  const Real link_lengths[] = {1.25, 1.3, 1.35};
  for (int r = 0; r < 3; ++r) {
    LatticeSpec spec;
    spec.nx = 20;
    spec.ny = 16;
    spec.link_length = link_lengths[r];
    spec.z_noise = 0.15;
    spec.seed = 1234 + r;
    ReplicaSetup setup{build_hexagonal_lattice(spec), MembraneParameters{}, {}};
    setup.parameters.c0 = 0.5 + 0.1 * r;
    setup.parameters.kappa = 10 + 5 * r;
    setup.parameters.sigma_bare = 0.01 * r;
    setup.parameters.link_length = spec.link_length;
    for (int p = 0; p < 4 + 3 * r; ++p) setup.protein_vertices.push_back((37 * p + 11 * r) % 320);
    replicas.push_back(setup);
  }
  return replicas;
}

bool same_bits(const std::vector<Real>& a, const std::vector<Real>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Real)) == 0;
}

void expect_bitwise_equal(const HostGeometry& a, const HostGeometry& b) {
  EXPECT_TRUE(same_bits(a.vertex_area, b.vertex_area));
  EXPECT_TRUE(same_bits(a.vertex_normal, b.vertex_normal));
  EXPECT_TRUE(same_bits(a.principal_curvatures, b.principal_curvatures));
  EXPECT_TRUE(same_bits(a.mean_curvature, b.mean_curvature));
  EXPECT_TRUE(same_bits(a.spontaneous_curvature, b.spontaneous_curvature));
  EXPECT_TRUE(same_bits(a.vertex_energy, b.vertex_energy));
  EXPECT_TRUE(same_bits(a.total_energy, b.total_energy));
}

template <class Space>
class Reproducibility : public ::testing::Test {};
TYPED_TEST_SUITE(Reproducibility, testing_support::ExecutionSpaces);

TYPED_TEST(Reproducibility, SameBitsAsSerial) {
  const auto replicas = mixed_replicas();
  const HostGeometry reference = testing_support::geometry_of<Kokkos::Serial>(replicas);
  const HostGeometry here = testing_support::geometry_of<TypeParam>(replicas);
  ASSERT_GT(reference.total_energy[2], 0.0);
  expect_bitwise_equal(reference, here);
}

TYPED_TEST(Reproducibility, BatchEqualsReplicasOneAtATime) {
  const auto replicas = mixed_replicas();
  const HostGeometry batch = testing_support::geometry_of<TypeParam>(replicas);
  const int n = batch.vertex_count;
  for (int r = 0; r < static_cast<int>(replicas.size()); ++r) {
    const HostGeometry alone =
        testing_support::geometry_of<TypeParam>(std::vector<ReplicaSetup>{replicas[r]});
    EXPECT_TRUE(std::memcmp(&batch.vertex_energy[r * n], alone.vertex_energy.data(), n * sizeof(Real)) == 0);
    EXPECT_TRUE(std::memcmp(&batch.principal_curvatures[2 * r * n], alone.principal_curvatures.data(),
                            2 * n * sizeof(Real)) == 0);
    EXPECT_EQ(std::memcmp(&batch.total_energy[r], &alone.total_energy[0], sizeof(Real)), 0);
  }
}

}  // namespace
}  // namespace memtube
