#pragma once
// Frame tension by the test-area method (Gloor et al., J. Chem. Phys. 123, 134703, 2005) from the
// per-sample energy changes dE(+-) of the frozen state when x, y and the box are scaled by
// 1 +- epsilon (kernels/test_area.hpp; docs/analysis.md):
//   dF(+-) = -2N ln(1 +- epsilon) - ln <exp(-dE(+-))>,  gamma = (dF(+) - dF(-)) / (2 dA),
//   dA = 2 epsilon A_p;
// the first term is the Jacobian of the scaled x, y coordinates. The energy part leaves it out.
// Pure C++.
#include <limits>
#include <vector>

namespace memtube {

struct TestAreaTension {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  double gamma = nan, gamma_err = nan;                     // kT / a0^2
  double energy = nan, energy_err = nan;                   // the part without the Jacobian term
  double zero_weight_plus = nan, zero_weight_minus = nan;  // fraction of samples with dE = +inf
  long samples = 0;                                        // per sign, over all replicas
};

// dE per replica (production samples only, in time order). Point estimate from the pooled
// log-sum-exp over every replica's samples; error = standard error over 5 blocks in time (each
// pooling all replicas). NaN where no sample has weight.
TestAreaTension test_area_tension(const std::vector<std::vector<double>>& plus,
                                  const std::vector<std::vector<double>>& minus, int vertices,
                                  double projected_area, double epsilon);

}  // namespace memtube
