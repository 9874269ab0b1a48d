#pragma once
// Meshes with known curvature for the geometry tests.
#include <functional>

#include "memtube/lattice.hpp"

namespace memtube::testing_support {

// Lattice topology rolled into a cylinder of the given radius around the x axis, periodic in x
// only, rings ccw seen from outside: C1 = 1/R, C2 = 0.
Mesh periodic_cylinder(Real radius, int nx, int n_around);

// Periodic lattice with heights z = height(x - x_c, y - y_c), (x_c, y_c) the position of the
// vertex nearest the box centre (returned in centre_vertex).
Mesh height_field_lattice(const LatticeSpec& spec, const std::function<Real(Real, Real)>& height,
                          int& centre_vertex);

// Mean curvature H = (C1 + C2)/2 of a Monge patch z = h(x) (normal +z): -h'' / (2 (1 + h'^2)^1.5).
Real monge_mean_curvature_1d(Real second_derivative, Real first_derivative);

}  // namespace memtube::testing_support
