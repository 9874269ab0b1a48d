#pragma once
// Excess area A/A_p of the tensionless 30 x 30 membrane (kappa = 20, no proteins) against the
// initial link length l, measured by the validation run (tests/validate_membrane.cpp; table and
// error bars in docs/validation.md; 2e4 + 1e5 steps). Configs may name a target excess area
// instead of l. At l = 1.25 the membrane buckles and A/A_p still drifts, so targets above ~1.02
// interpolate into a poorly converged regime (docs/validation.md).
#include <vector>

#include "memtube/types.hpp"

namespace memtube {

struct ExcessAreaPoint {
  Real link_length;
  Real excess_area;
};

// Sorted by link length; the excess area falls monotonically along it.
inline const std::vector<ExcessAreaPoint>& excess_area_calibration() {
  static const std::vector<ExcessAreaPoint> table{{1.25, 1.0804}, {1.30, 1.0193}, {1.35, 1.0134},
                                                  {1.40, 1.0114}, {1.50, 1.0098}, {1.60, 1.0081}};
  return table;
}

}  // namespace memtube
