#pragma once
// Excess area A/A_p of the tensionless 30 x 30 membrane (kappa = 20, no proteins) against the
// initial link length l, measured by the validation run (tests/validate_membrane.cpp; table and
// error bars in docs/validation.md). Configs may name a target excess area instead of l.
#include <vector>

#include "memtube/types.hpp"

namespace memtube {

struct ExcessAreaPoint {
  Real link_length;
  Real excess_area;
};

// Sorted by link length; the excess area falls monotonically along it.
inline const std::vector<ExcessAreaPoint>& excess_area_calibration() {
  static const std::vector<ExcessAreaPoint> table{{1.25, 1.035}, {1.30, 1.020}, {1.35, 1.013},
                                                  {1.40, 1.011}, {1.50, 1.010}, {1.60, 1.008}};
  return table;
}

}  // namespace memtube
