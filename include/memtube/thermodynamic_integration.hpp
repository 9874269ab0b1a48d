#pragma once
// Thermodynamic integration of <du/dlambda> over the couplings of a ladder (docs/analysis.md,
// staged insertion): Delta F = int_0^1 <du/dlambda> dlambda by the trapezoid rule on the windows'
// lambdas, its statistical error from the windows' independent errors. Pure C++.
#include <vector>

namespace memtube {

struct TrapezoidIntegral {
  double value = 0;  // NaN when a mean is not a number or there are fewer than two points
  double error = 0;  // sqrt(sum_k (w_k err_k)^2), w_k the trapezoid weights; NaN when an error is
};

// x strictly increasing; y and y_err of the same length.
TrapezoidIntegral trapezoid_integral(const std::vector<double>& x, const std::vector<double>& y,
                                     const std::vector<double>& y_err);

}  // namespace memtube
