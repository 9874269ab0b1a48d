#pragma once
// Frame tension by the test-area method (Gloor et al., J. Chem. Phys. 123, 134703, 2005) from the
// per-sample energy changes dE(+-) of the frozen state when x, y and the box are scaled by
// 1 +- epsilon (kernels/test_area.hpp; docs/analysis.md), dE = +inf where the scaled state breaks
// a hard constraint (a fraction f(+-) of the samples):
//   dF(+-) = -2N ln(1 +- eps) - ln <exp(-dE(+-))>_finite - ln(1 - f(+-)) + ln(1 - f(-+)),
//   gamma = (dF(+) - dF(-)) / (2 dA),  dA = 2 eps A_p.
// The first term is the Jacobian of the scaled x, y coordinates. The last one is the fraction of
// the scaled frame's states that are invalid at A_p (two-sided tether bounds: growing the frame
// repairs too short bonds, shrinking too long ones), which one-sided averages over A_p's states
// miss; without it the hard-constraint (contact) term comes out half its size (docs/analysis.md).
// Pure C++.
#include <limits>
#include <vector>

namespace memtube {

struct TestAreaTension {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  double gamma = nan, gamma_err = nan;      // kT / a0^2
  double energy = nan, energy_err = nan;    // the bending and field part (samples with weight)
  double contact = nan, contact_err = nan;  // the hard-constraint part: 2 [ln(1 - f-) - ln(1 - f+)] / 2dA
  // gamma = -2N [ln(1 + eps) - ln(1 - eps)] / 2dA (the Jacobian, about -N / A_p) + energy + contact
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
