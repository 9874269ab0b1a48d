#include "memtube/lattice.hpp"

#include <Random123/philox.h>
#include <Random123/u01fixedpt.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace memtube {

namespace {

// Uniform in [-1, 1] for vertex v, from Philox keyed by the seed: platform independent.
Real symmetric_uniform(std::uint64_t seed, int vertex) {
  r123::Philox4x32 generator;
  const r123::Philox4x32::key_type key = {
      {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}};
  const r123::Philox4x32::ctr_type counter = {
      {static_cast<std::uint32_t>(vertex), 0x1a77u /* purpose: lattice noise */, 0u, 0u}};
  const auto bits = generator(counter, key);
  return 2.0 * u01fixedpt_open_open_32_double(bits[0]) - 1.0;
}

}  // namespace

Real projected_area(const LatticeSpec& spec) {
  return spec.nx * spec.ny * spec.link_length * spec.link_length * std::sqrt(3.0) / 2.0;
}

Box hexagonal_lattice_box(const LatticeSpec& spec) {
  const Real l = spec.link_length;
  Box box;
  box.length = {spec.nx * l, spec.ny * (l * std::sqrt(3.0) / 2.0)};
  box.periodic = {true, true};
  return box;
}

Mesh build_hexagonal_lattice(const LatticeSpec& spec) {
  if (spec.nx < 3) throw std::invalid_argument("lattice nx must be >= 3, got " + std::to_string(spec.nx));
  if (spec.ny < 4 || spec.ny % 2 != 0) {
    throw std::invalid_argument("lattice ny must be even and >= 4, got " + std::to_string(spec.ny));
  }
  if (!(spec.link_length > 0.0)) throw std::invalid_argument("lattice link_length must be > 0");

  const int nx = spec.nx, ny = spec.ny;
  const Real l = spec.link_length;
  const Real row_height = l * std::sqrt(3.0) / 2.0;
  Mesh mesh;
  mesh.box = hexagonal_lattice_box(spec);
  mesh.positions.resize(static_cast<std::size_t>(nx) * ny);
  mesh.rings.resize(mesh.positions.size());

  auto index = [nx, ny](int i, int j) { return ((i % nx + nx) % nx) + nx * ((j % ny + ny) % ny); };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int v = index(i, j);
      const Real noise = spec.z_noise > 0.0 ? spec.z_noise * symmetric_uniform(spec.seed, v) : 0.0;
      mesh.positions[v] = {l * (i + 0.5 * (j % 2)), row_height * j, noise};
      if (j % 2 == 0) {
        mesh.rings[v] = {index(i + 1, j), index(i, j + 1),     index(i - 1, j + 1),
                         index(i - 1, j), index(i - 1, j - 1), index(i, j - 1)};
      } else {
        mesh.rings[v] = {index(i + 1, j), index(i + 1, j + 1), index(i, j + 1),
                         index(i - 1, j), index(i, j - 1),     index(i + 1, j - 1)};
      }
    }
  }
  return mesh;
}

}  // namespace memtube
