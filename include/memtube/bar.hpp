#pragma once
// Bennett's acceptance ratio (Bennett, J. Comput. Phys. 22, 245 (1976); Shirts, Bair, Hooker and
// Pande, PRL 91, 140601 (2003)): Delta F = F_1 - F_0 (kT) from forward work values w_F = u_1 - u_0
// on samples of state 0 and reverse ones w_R = u_0 - u_1 on samples of state 1 (equilibrium
// samples of neighbouring windows, or the work of nonequilibrium switches 0 -> 1 and 1 -> 0 by
// Crooks' theorem). The root of sum_F f(M + w_F - dF) = sum_R f(-M + w_R + dF), f(x) = 1/(1 + e^x),
// M = ln(n_F / n_R), by bisection to machine precision; the asymptotic error is pymbar's "BAR"
// formula for uncorrelated samples. Pure C++ (tests/test_bar.cpp against pymbar.BAR).
#include <vector>

namespace memtube {

struct BarEstimate {
  double delta_f = 0;  // kT
  double error = 0;    // asymptotic standard error for independent samples (NaN when undefined)
};

// Throws std::invalid_argument when either side is empty or holds a value that is not finite.
BarEstimate bar_free_energy(const std::vector<double>& forward_work, const std::vector<double>& reverse_work);

}  // namespace memtube
