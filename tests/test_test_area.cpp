// Test-area perturbations (kernels/test_area.hpp): the energy changes of the frozen state when x,
// y and the box are scaled by 1 +- epsilon.
#include <algorithm>
#include <cmath>
#include <vector>

#include "sampler_fixture.hpp"

namespace memtube {
namespace {

using testing_support::membrane;

template <class Space>
class TestArea : public ::testing::Test {};
TYPED_TEST_SUITE(TestArea, testing_support::ExecutionSpaces);

Mesh scaled_in_plane(Mesh mesh, double scale) {
  for (auto& p : mesh.positions) {
    p[0] *= scale;
    p[1] *= scale;
  }
  mesh.box.length[0] *= scale;
  mesh.box.length[1] *= scale;
  return mesh;
}

// A flat membrane has energy sigma_bare A exactly, so the energy part of the test-area tension,
// (dE+ - dE-) / (2 dA) with dA = 2 epsilon A_p, is sigma_bare.
TYPED_TEST(TestArea, AFlatMembraneHasItsBareTension) {
  const TypeParam exec;
  ReplicaSetup flat = membrane(12, 12, 1.3, 0, 1, 0.0);
  flat.parameters.sigma_bare = 0.7;
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{flat}), {});
  const double epsilon = 1e-3, area = flat.mesh.box.length[0] * flat.mesh.box.length[1];
  const auto changes = sampler.test_area_energies(epsilon);
  EXPECT_NEAR(changes[0], 0.7 * area * ((1 + epsilon) * (1 + epsilon) - 1), 1e-9 * area);
  EXPECT_NEAR(changes[1], 0.7 * area * ((1 - epsilon) * (1 - epsilon) - 1), 1e-9 * area);
  const double energy_part = (changes[0] - changes[1]) / (2 * 2 * epsilon * area);
  EXPECT_NEAR(energy_part, 0.7, 1e-6 * 0.7);
}

// On a fluctuating membrane with fields, each change equals the full energy of the scaled mesh
// (geometry and fields recomputed from scratch) minus that of the mesh.
template <class TypeParam>
void check_scaled_energies(Real cutoff) {
  const TypeParam exec;
  ReplicaSetup setup = membrane(12, 12, 1.3, 6, 3);
  setup.parameters.sigma_bare = 0.2;
  setup.parameters.field_cutoff = cutoff;
  SamplerSettings settings;
  settings.seed = 5;
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setup}), settings);
  sampler.run(200);
  const ReplicaSetup now = testing_support::state_of(exec, sampler.batch(), setup);
  const double epsilon = 2e-3;
  const auto changes = sampler.test_area_energies(epsilon);
  const double reference = testing_support::total_energy<TypeParam>(now);
  int compared = 0;
  for (int k = 0; k < 2; ++k) {
    ReplicaSetup scaled = now;
    scaled.mesh = scaled_in_plane(now.mesh, k == 0 ? 1 + epsilon : 1 - epsilon);
    // A bond the shrink takes to length <= 1 (a tether) gives weight 0, checked independently.
    double shortest = INFINITY, longest = 0;
    for (int v = 0; v < scaled.mesh.vertex_count(); ++v)
      for (int u : scaled.mesh.rings[v]) {
        const auto d =
            minimum_image_difference(scaled.mesh.box, scaled.mesh.positions[u], scaled.mesh.positions[v]);
        shortest = std::min(shortest, d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        longest = std::max(longest, d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      }
    if (!(shortest > 1.0) || !(longest < 3.0)) {  // a grow can stretch a bond past sqrt 3 as well
      EXPECT_TRUE(std::isinf(changes[k])) << "a bond of length^2 " << shortest << " or " << longest;
      continue;
    }
    const double expected = testing_support::total_energy<TypeParam>(scaled) - reference;
    EXPECT_NEAR(changes[k], expected, 1e-9 * std::abs(reference)) << (k == 0 ? "+" : "-");
    EXPECT_GT(std::abs(changes[k]), 1e-3);  // a real change, not zero
    ++compared;
  }
  EXPECT_GE(compared, 1);
  // The trajectory does not depend on having measured it.
  Sampler<TypeParam> twin(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{setup}), settings);
  twin.run(200);
  sampler.run(50);
  twin.run(50);
  EXPECT_EQ(testing_support::state_hash(exec, sampler.batch()),
            testing_support::state_hash(exec, twin.batch()));
}

// Exact field sums, and a cutoff (the fields then come from the host index).
TYPED_TEST(TestArea, ChangesEqualTheFullEnergyOfTheScaledMembrane) {
  for (const Real cutoff : {0.0, 3.0}) check_scaled_energies<TypeParam>(cutoff);
}

// A shrink that takes a bond below its tether length has weight 0 (dE = +inf); growing is fine.
TYPED_TEST(TestArea, AScaledStateThatBreaksATetherHasNoWeight) {
  const TypeParam exec;
  ReplicaSetup tight = membrane(12, 12, 1.0004, 0, 1, 0.0);
  Sampler<TypeParam> sampler(exec, make_replica_batch(exec, std::vector<ReplicaSetup>{tight}), {});
  const auto changes = sampler.test_area_energies(1e-3);
  EXPECT_TRUE(std::isfinite(changes[0]));
  EXPECT_TRUE(std::isinf(changes[1]) && changes[1] > 0);
  EXPECT_THROW(sampler.test_area_energies(0.0), std::invalid_argument);
  EXPECT_THROW(sampler.test_area_energies(0.02), std::invalid_argument);
}

}  // namespace
}  // namespace memtube
