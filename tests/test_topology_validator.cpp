#include <gtest/gtest.h>

#include <algorithm>

#include "memtube/lattice.hpp"
#include "memtube/topology_validator.hpp"

namespace memtube {
namespace {

Mesh lattice(Real link_length = 1.3) {
  LatticeSpec spec;
  spec.nx = 12;
  spec.ny = 12;
  spec.link_length = link_length;
  return build_hexagonal_lattice(spec);
}

TEST(TopologyValidator, AcceptsTheLattice) {
  const TopologyReport report = validate_topology(lattice());
  EXPECT_TRUE(report.ok()) << report.summary();
  EXPECT_EQ(report.vertices - report.edges + report.faces, 0);
}

TEST(TopologyValidator, RejectsADuplicatedEdge) {
  Mesh mesh = lattice();
  mesh.rings[5][2] = mesh.rings[5][0];
  const TopologyReport report = validate_topology(mesh);
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.problems.front().find("twice"), std::string::npos) << report.summary();
}

TEST(TopologyValidator, RejectsAWrongRingOrder) {
  Mesh swapped = lattice();
  std::swap(swapped.rings[40][1], swapped.rings[40][2]);
  EXPECT_FALSE(validate_topology(swapped).ok());

  Mesh reversed = lattice();  // one ring clockwise: orientation inconsistent with its neighbours
  std::reverse(reversed.rings[17].begin(), reversed.rings[17].end());
  const TopologyReport report = validate_topology(reversed);
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.summary().find("reversed"), std::string::npos) << report.summary();
}

TEST(TopologyValidator, RejectsAsymmetricAdjacencyAndDegreeViolations) {
  Mesh asymmetric = lattice();
  asymmetric.rings[3].pop_back();  // 3 forgets a neighbour that still lists 3
  EXPECT_FALSE(validate_topology(asymmetric).ok());

  TopologyRules strict;
  strict.max_degree = 5;
  EXPECT_FALSE(validate_topology(lattice(), strict).ok());

  TopologyRules sphere_rules;
  sphere_rules.euler_characteristic = 2;
  const TopologyReport report = validate_topology(lattice(), sphere_rules);
  ASSERT_FALSE(report.ok());
  EXPECT_NE(report.summary().find("V - E + F"), std::string::npos);
}

TEST(TopologyValidator, ChecksTetherLengthsUnderTheMinimumImage) {
  TopologyRules rules;
  rules.check_tethers = true;
  EXPECT_TRUE(validate_topology(lattice(1.3), rules).ok());    // includes bonds across the box
  EXPECT_FALSE(validate_topology(lattice(1.0), rules).ok());   // l^2 = 1 is not > 1
  EXPECT_FALSE(validate_topology(lattice(1.75), rules).ok());  // l^2 > 3
  Mesh stretched = lattice(1.3);
  stretched.positions[50][2] = 1.5;
  EXPECT_FALSE(validate_topology(stretched, rules).ok());
}

}  // namespace
}  // namespace memtube
