#pragma once
// Periodic planar hexagonal lattice, the starting configuration of every planar membrane.
#include <cstdint>

#include "memtube/mesh.hpp"

namespace memtube {

struct LatticeSpec {
  int nx = 30;             // vertices per row
  int ny = 30;             // rows (even, so the row offset pattern is periodic)
  Real link_length = 1.3;  // l, in units of the bead diameter a0
  Real z_noise = 0.0;      // heights drawn uniformly from [-z_noise, z_noise]
  std::uint64_t seed = 0;  // seed of the z noise (Philox, so independent of the platform)
};

// Vertex (i, j) has index i + nx j and sits at (l (i + (j mod 2)/2), l sqrt(3)/2 j, noise); the
// box is nx l by ny l sqrt(3)/2, periodic in x and y. Rings are ccw seen from +z.
// Throws std::invalid_argument for nx < 3, ny < 4, odd ny or l <= 0.
Mesh build_hexagonal_lattice(const LatticeSpec& spec);

// The periodic box build_hexagonal_lattice gives the lattice (without building it).
Box hexagonal_lattice_box(const LatticeSpec& spec);

// Projected area of the lattice box, A_p = N l^2 sqrt(3)/2.
Real projected_area(const LatticeSpec& spec);

}  // namespace memtube
