#pragma once
// Correlated time series: the statistical inefficiency g = 1 + 2 sum_t (1 - t/N) C(t) (the
// integrated autocorrelation time in samples is (g - 1) / 2; effective samples N / g), summed
// until C(t) first drops to 0 after lag 3, and the automatic detection of the equilibrated part
// that maximises the effective samples of the rest (Chodera, J. Chem. Theory Comput. 12, 1799,
// 2016). The same definitions as pymbar.timeseries (statisticalInefficiency, detectEquilibration;
// tests/test_autocorrelation.cpp checks against it). Pure C++.
#include <cstddef>
#include <vector>

namespace memtube {

// g >= 1 of x (lags 1, 2, 3, ... ; `fast`: lags grow by 1, 2, 3, ... as in pymbar's fast mode).
// A constant series has g = 1 by convention here (pymbar raises).
double statistical_inefficiency(const std::vector<double>& x, bool fast = false);

struct Equilibration {
  std::size_t start = 0;         // first sample of the equilibrated part
  double inefficiency = 1;       // g of x[start:]
  double effective_samples = 0;  // (N - start + 1) / g, maximal over the candidates
};

// Candidates start = 0, skip, 2 skip, ... < N - 1 (skip >= 1).
Equilibration detect_equilibration(const std::vector<double>& x, std::size_t skip = 1, bool fast = true);

}  // namespace memtube
