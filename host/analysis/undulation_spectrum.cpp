#include "memtube/undulation_spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "memtube/nonuniform_fft.hpp"

namespace memtube {

std::vector<WaveVector> wave_vectors(const Box& box, Real q_max) {
  if (!box.periodic[0] || !box.periodic[1]) throw std::invalid_argument("spectrum needs a periodic box");
  const Real dqx = 2 * kPi / box.length[0], dqy = 2 * kPi / box.length[1];
  const int n_max = static_cast<int>(q_max / dqx), m_max = static_cast<int>(q_max / dqy);
  std::vector<WaveVector> out;
  for (int m = 0; m <= m_max; ++m) {
    for (int n = -n_max; n <= n_max; ++n) {
      if (m == 0 && n <= 0) continue;  // half plane without q = 0
      WaveVector w{n, m, n * dqx, m * dqy, std::hypot(n * dqx, m * dqy)};
      if (w.q <= q_max) out.push_back(w);
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const WaveVector& a, const WaveVector& b) { return a.q < b.q; });
  return out;
}

std::vector<Real> projected_vertex_areas(const Mesh& mesh) {
  std::vector<Real> area(mesh.vertex_count(), 0.0);
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const auto& ring = mesh.rings[v];
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const auto a = minimum_image_difference(mesh.box, mesh.positions[ring[k]], mesh.positions[v]);
      const auto b =
          minimum_image_difference(mesh.box, mesh.positions[ring[(k + 1) % ring.size()]], mesh.positions[v]);
      area[v] += (a[0] * b[1] - a[1] * b[0]) / 6.0;  // (1/3) of the signed projected triangle area
    }
  }
  return area;
}

std::vector<Real> centred_heights(const Mesh& mesh) {
  std::vector<Real> h(mesh.vertex_count());
  Real mean = 0;
  for (const auto& p : mesh.positions) mean += p[2];
  mean /= mesh.vertex_count();
  for (int v = 0; v < mesh.vertex_count(); ++v) h[v] = mesh.positions[v][2] - mean;
  return h;
}

namespace {

// Bounding grid of the wave vectors: |n| <= n_max, 0 <= m <= m_max.
void mode_bounds(const std::vector<WaveVector>& q, int& n_max, int& m_max) {
  n_max = m_max = 0;
  for (const WaveVector& w : q) n_max = std::max(n_max, std::abs(w.n)), m_max = std::max(m_max, w.m);
}

// The amplitudes of q from the bounding grid (row-major, n + n_max fastest), over A_p.
std::vector<std::complex<Real>> amplitudes_of(const std::vector<std::complex<Real>>& grid,
                                              const std::vector<WaveVector>& q, int n_max, Real projected) {
  std::vector<std::complex<Real>> out(q.size());
  const int row = 2 * n_max + 1;
  for (std::size_t i = 0; i < q.size(); ++i)
    out[i] = grid[static_cast<std::size_t>(q[i].m) * row + q[i].n + n_max] / projected;
  return out;
}

}  // namespace

std::vector<std::complex<Real>> fourier_amplitudes(const Mesh& mesh, const std::vector<Real>& values,
                                                   const std::vector<WaveVector>& q) {
  int n_max, m_max;
  mode_bounds(q, n_max, m_max);
  // The direct sum costs N per mode, the gridded one about (2 x 10)^2 per vertex plus the FFT.
  const std::size_t modes = static_cast<std::size_t>(2 * n_max + 1) * (m_max + 1);
  return modes > kDirectSpectrumModes ? fourier_amplitudes_gridded(mesh, values, q)
                                      : fourier_amplitudes_direct(mesh, values, q);
}

std::vector<std::complex<Real>> fourier_amplitudes_gridded(const Mesh& mesh, const std::vector<Real>& values,
                                                           const std::vector<WaveVector>& q) {
  int n_max, m_max;
  mode_bounds(q, n_max, m_max);
  const std::vector<Real> area = projected_vertex_areas(mesh);
  const int n = mesh.vertex_count();
  std::vector<Real> theta_x(n), theta_y(n), weights(n);
  for (int v = 0; v < n; ++v) {
    for (int axis = 0; axis < 2; ++axis) {
      Real t = std::fmod(2 * kPi * mesh.positions[v][axis] / mesh.box.length[axis], 2 * kPi);
      (axis == 0 ? theta_x : theta_y)[v] = t < 0 ? t + 2 * kPi : t;
    }
    weights[v] = area[v] * values[v];
  }
  return amplitudes_of(nonuniform_fourier_sums(theta_x, theta_y, weights, n_max, m_max), q, n_max,
                       mesh.box.length[0] * mesh.box.length[1]);
}

// exp(-i q.r) = exp(-i n dqx x) exp(-i m dqy y): per vertex the powers of exp(-i dqx x) and
// exp(-i dqy y) by recurrence (no trigonometry per mode), then every (n, m) of the bounding grid of
// the wave vectors by one complex multiply-add each, in contiguous rows. The recurrence is exact up
// to about n roundoffs (n <= L q_max / 2 pi).
std::vector<std::complex<Real>> fourier_amplitudes_direct(const Mesh& mesh, const std::vector<Real>& values,
                                                          const std::vector<WaveVector>& q) {
  using Complex = std::complex<Real>;
  const std::vector<Real> area = projected_vertex_areas(mesh);
  const Real projected = mesh.box.length[0] * mesh.box.length[1];
  int n_max, m_max;
  mode_bounds(q, n_max, m_max);
  const int row = 2 * n_max + 1;
  const Real dqx = 2 * kPi / mesh.box.length[0], dqy = 2 * kPi / mesh.box.length[1];
  std::vector<Complex> grid(static_cast<std::size_t>(row) * (m_max + 1), Complex(0, 0));
  std::vector<Complex> ex(row), ey(m_max + 1);
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const Real weight = area[v] * values[v];
    if (weight == 0) continue;
    const Complex step_x = std::polar(Real(1), -dqx * mesh.positions[v][0]);
    const Complex step_y = std::polar(Real(1), -dqy * mesh.positions[v][1]);
    ex[n_max] = 1;
    for (int n = 1; n <= n_max; ++n) {
      ex[n_max + n] = ex[n_max + n - 1] * step_x;
      ex[n_max - n] = std::conj(ex[n_max + n]);
    }
    ey[0] = weight;
    for (int m = 1; m <= m_max; ++m) ey[m] = ey[m - 1] * step_y;
    for (int m = 0; m <= m_max; ++m) {
      Complex* out = grid.data() + static_cast<std::size_t>(m) * row;
      const Complex t = ey[m];
      for (int k = 0; k < row; ++k) out[k] += t * ex[k];
    }
  }
  return amplitudes_of(grid, q, n_max, projected);
}

SpectrumAccumulator::SpectrumAccumulator(const Box& box, Real q_max)
    : q(wave_vectors(box, q_max)),
      hh(q.size(), 0.0),
      h_h0(q.size(), 0.0),
      h0h0(q.size(), 0.0),
      reference_area(box.length[0] * box.length[1]) {}

SpectrumAccumulator spectrum_at_mean_box(SpectrumAccumulator s, Real mean_projected_area) {
  if (!(s.reference_area > 0) || !(mean_projected_area > 0)) return s;
  const Real scale = std::sqrt(s.reference_area / mean_projected_area);
  for (WaveVector& w : s.q) w.qx *= scale, w.qy *= scale, w.q *= scale;
  return s;
}

void SpectrumAccumulator::add(const Mesh& mesh, const std::vector<Real>& spontaneous_curvature) {
  add_values(mesh, centred_heights(mesh), spontaneous_curvature);
}

void SpectrumAccumulator::add_planar(const Mesh& mesh, const std::vector<char>& removed,
                                     const std::vector<Real>& field) {
  const int n = mesh.vertex_count();
  const std::vector<Real> area = projected_vertex_areas(mesh);
  Real mean = 0, planar_area = 0, total_area = 0;
  int planar = 0;
  for (int v = 0; v < n; ++v) {
    total_area += area[v];
    if (removed[v]) continue;
    mean += mesh.positions[v][2];
    planar_area += area[v];
    ++planar;
  }
  if (planar == 0 || !(planar_area > 0)) return;  // nothing planar: no frame
  mean /= planar;
  std::vector<Real> heights(n, 0.0), planar_field(n, 0.0);
  for (int v = 0; v < n; ++v)
    if (!removed[v]) {
      heights[v] = mesh.positions[v][2] - mean;
      if (!field.empty()) planar_field[v] = field[v];
    }
  // Removed vertices: the harmonic continuation of the planar heights around them (each the mean
  // of its ring, Gauss-Seidel), so the hole leaves no step that would spread power to high q.
  for (int sweep = 0; sweep < 500; ++sweep) {
    Real change = 0;
    for (int v = 0; v < n; ++v) {
      if (!removed[v]) continue;
      Real sum = 0;
      for (int u : mesh.rings[v]) sum += heights[u];
      const Real value = sum / mesh.rings[v].size();
      change = std::max(change, std::abs(value - heights[v]));
      heights[v] = value;
    }
    if (change < 1e-10) break;
  }
  add_values(mesh, heights, planar_field, total_area / planar_area);
}

void SpectrumAccumulator::add_values(const Mesh& mesh, const std::vector<Real>& heights,
                                     const std::vector<Real>& spontaneous_curvature, Real weight) {
  // The transforms use the mesh's own box for (n, m) and for the 1 / A_p normalization.
  const Real frame_area = mesh.box.length[0] * mesh.box.length[1];
  if (reference_area > 0 && frame_area != reference_area) weight *= frame_area / reference_area;
  const auto h = fourier_amplitudes(mesh, heights, q);
  std::vector<std::complex<Real>> h0(q.size());
  if (!spontaneous_curvature.empty()) h0 = fourier_amplitudes(mesh, spontaneous_curvature, q);
  for (std::size_t i = 0; i < q.size(); ++i) {
    hh[i] += weight * std::norm(h[i]);
    h_h0[i] += weight * (h[i] * std::conj(h0[i])).real();
    h0h0[i] += weight * std::norm(h0[i]);
  }
  ++frames;
}

}  // namespace memtube
