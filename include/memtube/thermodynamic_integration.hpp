#pragma once
// Thermodynamic integration of <du/dlambda> over the couplings of a ladder (docs/analysis.md,
// staged insertion): Delta F = int_0^1 <du/dlambda> dlambda by the trapezoid rule on the windows'
// lambdas, its statistical error from the windows' independent errors, and its quadrature error
// from the difference to Simpson's rule. Pure C++.
#include <vector>

namespace memtube {

struct TrapezoidIntegral {
  double value = 0;  // NaN when a mean is not a number or there are fewer than two points
  double error = 0;  // sqrt(sum_k (w_k err_k)^2), w_k the trapezoid weights; NaN when an error is
  // |trapezoid - Simpson| of the same points (Simpson's rule for irregular spacing, its last
  // interval from the parabola through the last three points when their number is even): the
  // estimate of the trapezoid's quadrature error, which `error` leaves out. NaN under 3 points.
  double quadrature_error = 0;
};

// Simpson's rule on irregularly spaced points (exact for quadratics); NaN under 3 points.
double simpson_integral(const std::vector<double>& x, const std::vector<double>& y);

// x strictly increasing; y and y_err of the same length.
TrapezoidIntegral trapezoid_integral(const std::vector<double>& x, const std::vector<double>& y,
                                     const std::vector<double>& y_err);

}  // namespace memtube
