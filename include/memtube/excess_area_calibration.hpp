#pragma once
// Excess area A/A_p of the tensionless 30 x 30 membrane (kappa = 20, no proteins) against the
// initial link length l (docs/validation.md section 1). From l = 1.292 to 1.35: long runs with
// collective undulation moves (1.2e5-1.5e5 steps, 2-6 replicas each, averaged after their
// plateau), configs/validation/excess_area_*.toml. From l = 1.40 on: the validation run
// (tests/validate_membrane.cpp; 2e4 + 1e5 steps), which the long runs confirm at l = 1.35. At
// l = 1.25 the membrane buckles and A/A_p still drifts. Between l = 1.296 and 1.31 A/A_p falls
// steeply (1.039 -> 1.020; the buckling point) and fluctuates by +- 0.006 between replicas:
// measure A/A_p in the run for targets above 1.02. Configs may name a target excess area
// instead of l.
#include <vector>

#include "memtube/types.hpp"

namespace memtube {

struct ExcessAreaPoint {
  Real link_length;
  Real excess_area;
};

// Sorted by link length; the excess area falls monotonically along it.
inline const std::vector<ExcessAreaPoint>& excess_area_calibration() {
  static const std::vector<ExcessAreaPoint> table{
      {1.25, 1.0804}, {1.292, 1.0422}, {1.296, 1.0388}, {1.30, 1.0284}, {1.304, 1.0280}, {1.31, 1.0205},
      {1.32, 1.0173}, {1.33, 1.0153},  {1.35, 1.0132},  {1.40, 1.0114}, {1.50, 1.0098},  {1.60, 1.0081}};
  return table;
}

}  // namespace memtube
