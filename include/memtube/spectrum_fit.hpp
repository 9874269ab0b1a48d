#pragma once
// Undulation spectrum analysis (docs/analysis.md, tension.csv): |q| binning of the accumulated mode
// averages and fits of kappa and sigma by
//  - "simple": kT = A_p <|h_q|^2> (kappa q^4 + sigma q^2) (no fields);
//  - "exact": the conditional Gaussian relation with fields h0_q,
//    A_p (kappa q^4 + sigma q^2) <|h_q - c h0_q|^2> = 1, c = kappa / (kappa q^2 + sigma), i.e.
//    A_p (kappa q^4 + sigma q^2) (S_hh - 2 c X + c^2 S_00) = 1 (nonlinear: Levenberg-Marquardt);
//  - "paper": [S] Eq. 9, A_p {kappa [q^4 S_hh - 2 q^2 X + S_00] + sigma q^2 S_hh} = 1, exact only
//    at sigma = 0 (its left side is 1 + A_p kappa sigma S_00 / (kappa q^2 + sigma));
// and a second estimate of the height spectrum from snapshots: heights interpolated onto a grid,
// FFT (FFTW). Pure C++.
#include <string>
#include <vector>

#include "memtube/undulation_spectrum.hpp"

namespace memtube {

struct SpectrumBin {
  double q = 0;               // mean |q| of the modes in the bin
  double hh = 0, hh_err = 0;  // <|h_q|^2>: mean over replicas of the bin average, its standard error
  double h_h0 = 0, h0h0 = 0;  // <Re h_q h0_q*>, <|h0_q|^2>
  int modes = 0, replicas = 0;
  // Per mode of the bin (means over replicas): the exact relation is nonlinear in q, so it is
  // evaluated mode by mode and then averaged (a bin's S_hh - 2 c X + c^2 S_00 is a small
  // difference of large terms, and c varies within a bin).
  std::vector<double> mode_q, mode_hh, mode_h_h0, mode_h0h0;
};

// Replicas of one point share the box and so the mode set. Bins [k w, (k+1) w) up to q_max; the
// error is the standard error over replicas, or over the modes of the bin for one replica.
std::vector<SpectrumBin> bin_spectrum(const std::vector<SpectrumAccumulator>& replicas, double bin_width,
                                      double q_max);

struct TensionFit {
  std::string method;  // "simple", "exact" or "paper" (+ "_planar" for the tubule-free part)
  double kappa = 0, kappa_err = 0, sigma = 0, sigma_err = 0;
  double reduced_chi2 = 0;
  int bins = 0;
  double q_max = 0;
  bool ok = false;   // a fit that is usable: finite, kappa > 0, reduced chi^2 <= kMaxReducedChi2
  std::string flag;  // why not ok ("too few bins", "kappa <= 0", "chi2_r > 5", "no convergence")
};

// Fits beyond this reduced chi^2 do not describe the spectrum and are flagged.
constexpr double kMaxReducedChi2 = 5.0;

// Weighted least squares over the bins with q <= q_max (>= 3 bins with data needed); errors from
// the covariance, scaled by the reduced chi^2 when it exceeds 1. The bins' weights are their
// pooled relative errors (spectrum_fit.cpp).
TensionFit fit_simple(const std::vector<SpectrumBin>& bins, double projected_area, double q_max);
TensionFit fit_exact(const std::vector<SpectrumBin>& bins, double projected_area, double q_max);
TensionFit fit_paper(const std::vector<SpectrumBin>& bins, double projected_area, double q_max);

// The three fits at each q_max of `q_max_values` (fits against the fit range), in that order.
std::vector<TensionFit> fits_against_q_max(const std::vector<SpectrumBin>& bins, double projected_area,
                                           const std::vector<double>& q_max_values);

// Heights z - mean z interpolated linearly (on the triangle containing each grid point in the xy
// projection, periodic images unwrapped) onto a grid_x by grid_y grid over the box.
std::vector<double> grid_heights(const Mesh& mesh, int grid_x, int grid_y);

// |h_q|^2 of a periodic grid field, h_q = (1/G) sum_g h_g exp(-i q . r_g) with G = grid_x
// grid_y, by FFTW; returned for the same wave vectors as `q` (their (n, m) must fit the grid).
std::vector<double> grid_power(const std::vector<double>& heights, int grid_x, int grid_y,
                               const std::vector<WaveVector>& q);
// The same by a direct sum (the test reference).
std::vector<double> grid_power_direct(const std::vector<double>& heights, int grid_x, int grid_y,
                                      const std::vector<WaveVector>& q);

}  // namespace memtube
