#pragma once
// Type-1 nonuniform FFT in 2D by Gaussian gridding (Greengard and Lee, SIAM Review 46, 443
// (2004)): sums over N points at arbitrary angles in O(N w^2 + M log M) instead of the direct
// O(N M), exact to about 1e-10 of sum |c_j| (w = 2 x 10 spreading points per axis, grid
// oversampled twice). Used by the undulation spectrum of large membranes. Pure C++ (FFTW).
#include <complex>
#include <vector>

#include "memtube/types.hpp"

namespace memtube {

// F(n, m) = sum_j c_j exp(-i (n theta_x_j + m theta_y_j)) for -n_max <= n <= n_max and
// 0 <= m <= m_max, angles in [0, 2 pi); row-major (m_max + 1) x (2 n_max + 1), n + n_max fastest.
std::vector<std::complex<Real>> nonuniform_fourier_sums(const std::vector<Real>& theta_x,
                                                        const std::vector<Real>& theta_y,
                                                        const std::vector<Real>& weights, int n_max,
                                                        int m_max);

}  // namespace memtube
