#include "test_meshes.hpp"

#include <cmath>

namespace memtube::testing_support {

Mesh periodic_cylinder(Real radius, int nx, int n_around) {
  LatticeSpec spec;
  spec.nx = nx;
  spec.ny = n_around;
  spec.link_length = 1.0;
  Mesh mesh = build_hexagonal_lattice(spec);
  const Real row_height = std::sqrt(3.0) / 2.0;
  const Real axial_spacing = 2.0 * kPi * radius / (n_around * row_height);  // near-equilateral
  for (auto& p : mesh.positions) {
    const Real row = p[1] / row_height;
    // The lattice's +y direction maps to -theta so that ccw-from-+z rings face outward.
    const Real theta = -2.0 * kPi * row / n_around;
    p = {p[0] * axial_spacing, radius * std::cos(theta), radius * std::sin(theta)};
  }
  mesh.box.length = {nx * axial_spacing, 0.0};
  mesh.box.periodic = {true, false};
  return mesh;
}

Mesh height_field_lattice(const LatticeSpec& spec, const std::function<Real(Real, Real)>& height,
                          int& centre_vertex) {
  Mesh mesh = build_hexagonal_lattice(spec);
  centre_vertex = spec.nx / 2 + spec.nx * (spec.ny / 2);
  const auto centre = mesh.positions[centre_vertex];
  for (auto& p : mesh.positions) p[2] = height(p[0] - centre[0], p[1] - centre[1]);
  return mesh;
}

Real monge_mean_curvature_1d(Real second_derivative, Real first_derivative) {
  return -second_derivative / (2.0 * std::pow(1.0 + first_derivative * first_derivative, 1.5));
}

}  // namespace memtube::testing_support
