#include "memtube/nonuniform_fft.hpp"

#include <fftw3.h>

#include <cmath>
#include <memory>
#include <stdexcept>

namespace memtube {

namespace {

constexpr int kSpread = 10;       // Greengard-Lee M_sp: grid points each side of a point
constexpr int kOversampling = 2;  // R: grid points per mode

// Gaussian of one axis: M modes (even, >= 2 n_max + 1), a grid of R M points, the width tau of
// Greengard and Lee for R = 2, and the spreading weights of a point at angle theta.
struct AxisGrid {
  int modes, points;
  Real tau, spacing;

  explicit AxisGrid(int n_max)
      : modes(2 * n_max + 2),
        points(kOversampling * modes),
        tau(kPi * kSpread / (Real(modes) * modes * kOversampling * (kOversampling - 0.5))),
        spacing(2 * kPi / points) {}

  // Grid index of the first of the 2 kSpread points and their weights exp(-d^2 / (4 tau)).
  int weights(Real theta, Real (&w)[2 * kSpread]) const {
    const int nearest = static_cast<int>(std::floor(theta / spacing));
    const int first = nearest - kSpread + 1;
    for (int l = 0; l < 2 * kSpread; ++l) {
      const Real d = theta - (first + l) * spacing;
      w[l] = std::exp(-d * d / (4 * tau));
    }
    return first;
  }
  int wrap(int index) const {
    const int i = index % points;
    return i < 0 ? i + points : i;
  }
  // 1 / (Fourier coefficient of the periodic Gaussian) at mode k, over the grid size.
  Real deconvolution(int k) const { return std::sqrt(kPi / tau) * std::exp(k * k * tau) / points; }
};

struct FftwFree {
  void operator()(fftw_complex* p) const { fftw_free(p); }
};

}  // namespace

std::vector<std::complex<Real>> nonuniform_fourier_sums(const std::vector<Real>& theta_x,
                                                        const std::vector<Real>& theta_y,
                                                        const std::vector<Real>& weights, int n_max,
                                                        int m_max) {
  if (theta_x.size() != weights.size() || theta_y.size() != weights.size() || n_max < 0 || m_max < 0)
    throw std::invalid_argument("nonuniform_fourier_sums: inconsistent arguments");
  const AxisGrid gx(n_max), gy(m_max);
  const std::size_t cells = static_cast<std::size_t>(gx.points) * gy.points;
  std::unique_ptr<fftw_complex, FftwFree> grid(
      static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * cells)));
  if (!grid) throw std::bad_alloc();
  for (std::size_t i = 0; i < cells; ++i) grid.get()[i][0] = grid.get()[i][1] = 0;
  // Spreading: each point onto the 2 kSpread x 2 kSpread grid points around it (periodic).
  int columns[2 * kSpread];
  for (std::size_t j = 0; j < weights.size(); ++j) {
    if (weights[j] == 0) continue;
    Real wx[2 * kSpread], wy[2 * kSpread];
    const int first_x = gx.weights(theta_x[j], wx), first_y = gy.weights(theta_y[j], wy);
    for (int l = 0; l < 2 * kSpread; ++l) columns[l] = gx.wrap(first_x + l);
    for (int k = 0; k < 2 * kSpread; ++k) {
      fftw_complex* row = grid.get() + static_cast<std::size_t>(gy.wrap(first_y + k)) * gx.points;
      const Real c = weights[j] * wy[k];
      for (int l = 0; l < 2 * kSpread; ++l) row[columns[l]][0] += c * wx[l];
    }
  }
  // FFTW_ESTIMATE plans without touching the data; rows are y, so the x mode runs fastest.
  const fftw_plan plan =
      fftw_plan_dft_2d(gy.points, gx.points, grid.get(), grid.get(), FFTW_FORWARD, FFTW_ESTIMATE);
  if (!plan) throw std::runtime_error("nonuniform_fourier_sums: no FFTW plan");
  fftw_execute(plan);
  fftw_destroy_plan(plan);
  const int row = 2 * n_max + 1;
  std::vector<std::complex<Real>> out(static_cast<std::size_t>(row) * (m_max + 1));
  for (int m = 0; m <= m_max; ++m) {
    const fftw_complex* source = grid.get() + static_cast<std::size_t>(m) * gx.points;
    const Real scale_y = gy.deconvolution(m);
    for (int n = -n_max; n <= n_max; ++n) {
      const fftw_complex& value = source[gx.wrap(n)];
      out[static_cast<std::size_t>(m) * row + n + n_max] =
          std::complex<Real>(value[0], value[1]) * (scale_y * gx.deconvolution(n));
    }
  }
  return out;
}

}  // namespace memtube
