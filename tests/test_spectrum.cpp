#include <gtest/gtest.h>

#include <complex>
#include <random>

#include <cmath>
#include <cstdio>
#include <numeric>

#include "memtube/lattice.hpp"
#include "memtube/undulation_spectrum.hpp"

namespace memtube {
namespace {

TEST(UndulationSpectrum, WaveVectorsAreHalfPlaneAndCommensurate) {
  LatticeSpec spec;
  const Mesh mesh = build_hexagonal_lattice(spec);
  const auto q = wave_vectors(mesh.box, 1.0);
  ASSERT_FALSE(q.empty());
  for (std::size_t i = 0; i < q.size(); ++i) {
    EXPECT_GT(q[i].q, 0.0);
    EXPECT_LE(q[i].q, 1.0);
    EXPECT_TRUE(q[i].m > 0 || q[i].n > 0);
    if (i > 0) EXPECT_GE(q[i].q, q[i - 1].q);
  }
  EXPECT_NEAR(q.front().q, 2 * kPi / mesh.box.length[0], 1e-12);  // Lx > Ly: smallest is (1, 0)
}

TEST(UndulationSpectrum, ProjectedAreasSumToTheBox) {
  LatticeSpec spec;
  spec.z_noise = 0.3;
  spec.seed = 4;
  const Mesh mesh = build_hexagonal_lattice(spec);
  const auto area = projected_vertex_areas(mesh);
  EXPECT_NEAR(std::accumulate(area.begin(), area.end(), 0.0), projected_area(spec), 1e-9);
}

// A rough hexagonal membrane with every vertex shifted in x and y by up to +-shift (wrapped into
// the box): irregular vertex areas and positions off the lattice.
Mesh rough_irregular_membrane(int nx, int ny, std::uint64_t seed, double shift) {
  LatticeSpec spec;
  spec.nx = nx;
  spec.ny = ny;
  spec.z_noise = 0.3;
  spec.seed = seed;
  Mesh mesh = build_hexagonal_lattice(spec);
  std::mt19937_64 rng(seed + 2);
  std::uniform_real_distribution<double> offset(-shift, shift);
  for (auto& p : mesh.positions)
    for (int axis = 0; axis < 2; ++axis)
      p[axis] = std::fmod(p[axis] + offset(rng) + mesh.box.length[axis], mesh.box.length[axis]);
  return mesh;
}

// The separable evaluation equals the direct sum of f_v a_v exp(-i q.r_v) / A_p over the vertices,
// on a rough, irregular periodic membrane and every wave vector up to q_max = 2.
TEST(UndulationSpectrum, AmplitudesEqualTheDirectSum) {
  const Mesh mesh = rough_irregular_membrane(24, 20, 3, 0.3);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> shift(-0.3, 0.3);
  std::vector<Real> values;
  for (int v = 0; v < mesh.vertex_count(); ++v) values.push_back(shift(rng));
  const auto q = wave_vectors(mesh.box, 2.0);
  ASSERT_GT(q.size(), 100u);
  const auto fast = fourier_amplitudes(mesh, values, q);
  const std::vector<Real> area = projected_vertex_areas(mesh);
  const double projected = mesh.box.length[0] * mesh.box.length[1];
  for (std::size_t i = 0; i < q.size(); ++i) {
    std::complex<double> direct = 0;
    for (int v = 0; v < mesh.vertex_count(); ++v)
      direct += area[v] * values[v] *
                std::polar(1.0, -(q[i].qx * mesh.positions[v][0] + q[i].qy * mesh.positions[v][1]));
    direct /= projected;
    EXPECT_NEAR(fast[i].real(), direct.real(), 1e-12) << "mode " << q[i].n << ", " << q[i].m;
    EXPECT_NEAR(fast[i].imag(), direct.imag(), 1e-12) << "mode " << q[i].n << ", " << q[i].m;
  }
}

// The gridded nonuniform FFT (large membranes) against the direct sum on every mode of a rough,
// sheared 60 x 52 membrane up to q = 2.5 (1134 modes in a bounding grid of 2900, past kDirectSpectrumModes).
TEST(UndulationSpectrum, GriddedAmplitudesEqualTheDirectSum) {
  const Mesh mesh = rough_irregular_membrane(60, 52, 8, 0.4);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> shift(-0.4, 0.4);
  std::vector<Real> values;
  double scale = 0;
  for (int v = 0; v < mesh.vertex_count(); ++v) values.push_back(shift(rng));
  const auto q = wave_vectors(mesh.box, 2.5);
  const std::vector<Real> area = projected_vertex_areas(mesh);
  for (int v = 0; v < mesh.vertex_count(); ++v) scale += std::abs(area[v] * values[v]);
  scale /= mesh.box.length[0] * mesh.box.length[1];
  const auto direct = fourier_amplitudes_direct(mesh, values, q);
  const auto gridded = fourier_amplitudes_gridded(mesh, values, q);
  const auto chosen = fourier_amplitudes(mesh, values, q);
  ASSERT_GT(q.size(), 1000u);
  double worst = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    worst = std::max(worst, std::abs(gridded[i] - direct[i]) / scale);
    EXPECT_EQ(chosen[i], gridded[i]);  // this many modes take the gridded path
  }
  EXPECT_LT(worst, 1e-9) << "largest error over sum |a f| / A_p";
  std::printf("gridded vs direct: largest error %.2e of sum |a f| / A_p over %zu modes\n", worst, q.size());
  // A single mode in heights that are exactly cos(q.r) comes out at 1/2 in the gridded path too.
  std::vector<Real> wave;
  const WaveVector w = q[q.size() / 2];
  for (const auto& p : mesh.positions) wave.push_back(std::cos(w.qx * p[0] + w.qy * p[1]));
  const auto single = fourier_amplitudes_gridded(mesh, wave, q);
  const auto single_direct = fourier_amplitudes_direct(mesh, wave, q);
  EXPECT_NEAR(std::abs(single[q.size() / 2] - single_direct[q.size() / 2]), 0, 1e-9);
}

TEST(UndulationSpectrum, SingleModeIsRecovered) {
  LatticeSpec spec;
  Mesh mesh = build_hexagonal_lattice(spec);
  const Real qx = 2 * kPi * 2 / mesh.box.length[0], qy = 2 * kPi * 1 / mesh.box.length[1], a = 0.4;
  for (auto& p : mesh.positions) p[2] = a * std::cos(qx * p[0] + qy * p[1] + 0.3);
  SpectrumAccumulator spectrum(mesh.box, 1.0);
  spectrum.add(mesh, {});
  for (std::size_t i = 0; i < spectrum.q.size(); ++i) {
    const bool target = spectrum.q[i].n == 2 && spectrum.q[i].m == 1;
    // cos = (e^{i phi} + e^{-i phi}) / 2: |h_q|^2 = a^2 / 4 at the mode, 0 elsewhere.
    EXPECT_NEAR(spectrum.mean_hh(i), target ? a * a / 4 : 0.0, 1e-3 * a * a)
        << spectrum.q[i].n << "," << spectrum.q[i].m;
  }
}

// At constant frame tension the box moves. A frame of a scaled box contributes its own mode
// (n, m), weighted by its A_p over the reference A_p: two frames of the same mode shape in boxes
// scaled by 1.02 and 0.97 give mean_hh = (a^2 / 4) <A_p> / A_ref, and the copy at the mean box has
// q scaled by sqrt(A_ref / <A_p>) (the wave vector of the mean box). A frame in the reference box
// keeps weight 1 exactly.
TEST(UndulationSpectrum, FramesOfAMovingBoxAreWeightedByTheirArea) {
  LatticeSpec spec;
  const Mesh reference = build_hexagonal_lattice(spec);
  SpectrumAccumulator spectrum(reference.box, 1.0);
  const Real a = 0.3, area0 = reference.box.length[0] * reference.box.length[1];
  double mean_area = 0;
  for (Real scale : {1.02, 0.97}) {
    Mesh mesh = reference;
    mesh.box.length = {scale * reference.box.length[0], scale * reference.box.length[1]};
    for (auto& p : mesh.positions) {
      p[0] *= scale, p[1] *= scale;
      p[2] = a * std::cos(2 * kPi * (p[0] / mesh.box.length[0] + p[1] / mesh.box.length[1]));
    }
    spectrum.add(mesh, {});
    mean_area += mesh.box.length[0] * mesh.box.length[1] / 2;
  }
  std::size_t target = spectrum.q.size();
  for (std::size_t i = 0; i < spectrum.q.size(); ++i)
    if (spectrum.q[i].n == 1 && spectrum.q[i].m == 1) target = i;
  ASSERT_LT(target, spectrum.q.size());
  EXPECT_NEAR(spectrum.mean_hh(target), a * a / 4 * mean_area / area0, 1e-3 * a * a);
  EXPECT_GT(std::abs(spectrum.mean_hh(target) - a * a / 4), 1e-3 * a * a);  // the weight matters here
  const SpectrumAccumulator at_mean = spectrum_at_mean_box(spectrum, mean_area);
  EXPECT_NEAR(at_mean.q[target].q, spectrum.q[target].q * std::sqrt(area0 / mean_area), 1e-12);
  EXPECT_EQ(at_mean.hh, spectrum.hh);
  // The reference box itself: weight 1, the same bits as an accumulator without a reference.
  SpectrumAccumulator plain = SpectrumAccumulator(reference.box, 1.0), bare = plain;
  bare.reference_area = 0;
  Mesh bumpy = reference;
  for (auto& p : bumpy.positions) p[2] = 0.1 * std::sin(p[0]);
  plain.add(bumpy, {});
  bare.add(bumpy, {});
  EXPECT_EQ(plain.hh, bare.hh);
}

}  // namespace
}  // namespace memtube
