#pragma once
// Undulation spectrum of a planar membrane by Fourier sums (docs/method.md section 6):
// h_q = (1/A_p) sum_v a_v h_v exp(-i q . r_v), a_v the projected area share of vertex v
// (sums to A_p), h_v = z_v - mean z, q = 2 pi (n/Lx, m/Ly) != 0 on a half plane.
// The same operator on H0 gives h0_q. Pure C++.
#include <complex>
#include <vector>

#include "memtube/mesh.hpp"

namespace memtube {

struct WaveVector {
  int n = 0, m = 0;
  Real qx = 0, qy = 0, q = 0;
};

// Wave vectors with 0 < |q| <= q_max, one of each +-q pair, sorted by |q|.
std::vector<WaveVector> wave_vectors(const Box& box, Real q_max);

// Projected (xy) area share of each vertex: a third of the signed projected area of each face.
std::vector<Real> projected_vertex_areas(const Mesh& mesh);

// Fourier amplitudes of a per-vertex field f_v (heights: z - mean z) on the given wave vectors:
// the direct sum up to kDirectSpectrumModes modes of the bounding (n, m) grid (every 30 x 30
// spectrum of the paper), else the gridded nonuniform FFT, O(N + M log M) (large membranes;
// equal to the direct sum within about 1e-10 of sum |a_v f_v| / A_p).
inline constexpr std::size_t kDirectSpectrumModes = 800;
std::vector<std::complex<Real>> fourier_amplitudes(const Mesh& mesh, const std::vector<Real>& values,
                                                   const std::vector<WaveVector>& q);
std::vector<std::complex<Real>> fourier_amplitudes_direct(const Mesh& mesh, const std::vector<Real>& values,
                                                          const std::vector<WaveVector>& q);
std::vector<std::complex<Real>> fourier_amplitudes_gridded(const Mesh& mesh, const std::vector<Real>& values,
                                                           const std::vector<WaveVector>& q);

// Running sums of |h_q|^2, Re(h_q h0_q*), |h0_q|^2 over frames. The modes are those (n, m) of
// the reference box (the run's starting box). At constant frame tension the box moves: each frame
// contributes its own box's mode (n, m), with the products weighted by A_p(frame) / A_p(reference),
// so that A_ref * mean_hh is <A_p |h_q|^2> (the quantity the spectrum fit models), and the fit
// takes q at the mean box (spectrum_at_mean_box).
struct SpectrumAccumulator {
  std::vector<WaveVector> q;
  std::vector<Real> hh, h_h0, h0h0;
  long frames = 0;
  Real reference_area = 0;  // A_p of the box the modes belong to (0: every frame's weight is 1)

  SpectrumAccumulator() = default;
  SpectrumAccumulator(const Box& box, Real q_max);
  // Adds one frame; spontaneous_curvature may be empty (no proteins).
  void add(const Mesh& mesh, const std::vector<Real>& spontaneous_curvature);
  // Adds one frame of given per-vertex heights and field (e.g. with tubule vertices set to 0 to
  // keep the planar part only), each product multiplied by `weight`; field may be empty.
  void add_values(const Mesh& mesh, const std::vector<Real>& heights, const std::vector<Real>& field,
                  Real weight = 1);
  // Adds the planar part of a frame: vertices with removed[v] = 1 (tubules and necks) take no
  // height and no field, heights are measured from the mean of the others, and the frame is
  // weighted by A_p / A_planar (projected areas) so that a masked Gaussian membrane keeps its
  // <|h_q|^2> (a mask of area fraction f scales it by ~f).
  void add_planar(const Mesh& mesh, const std::vector<char>& removed, const std::vector<Real>& field);
  Real mean_hh(std::size_t i) const { return hh[i] / frames; }
};

// A copy whose wave vectors are those of the mean box of a frame-tension run, q scaled by
// sqrt(reference_area / mean_projected_area) (isotropic box moves keep the aspect ratio).
SpectrumAccumulator spectrum_at_mean_box(SpectrumAccumulator s, Real mean_projected_area);

// Heights z_v - mean z of a mesh.
std::vector<Real> centred_heights(const Mesh& mesh);

}  // namespace memtube
