#pragma once
// Do independent parts of a run agree with the error of the pooled estimate? (docs/analysis.md,
// staged insertion). The parts are the point's ladders (independent Markov chains) or the two
// halves of production. If the pooled error sigma is right, n parts of equal size each carry an
// error of about sqrt(n) sigma, the standard error s / sqrt(n) of their mean (s: their standard
// deviation) estimates sigma, and (s / sqrt(n))^2 / sigma^2 follows chi^2_{n-1} / (n - 1). A ratio
// above its 99 % quantile says the pooled error is too small: the parts sample different
// populations (ladders stuck in different shapes) or the estimate drifts (halves). This is what
// the block bootstrap cannot see when each part looks stationary on its own. Pure C++.
#include <limits>
#include <vector>

namespace memtube {

struct EstimateAgreement {
  int parts = 0;
  double standard_error = std::numeric_limits<double>::quiet_NaN();  // s / sqrt(n) (NaN: n < 2)
  double ratio = std::numeric_limits<double>::quiet_NaN();           // (standard_error / pooled error)^2
  double limit = std::numeric_limits<double>::quiet_NaN();  // chi^2_{n-1} quantile at `level`, / (n - 1)
  // ratio <= limit; true when it cannot be judged (n < 2, or no positive finite pooled error);
  // false when a part has no finite value (a ladder without an estimate cannot agree).
  bool agree = true;
};

constexpr double kAgreementLevel = 0.99;

// The quantile of chi^2 with `dof` degrees of freedom at `probability` (Wilson-Hilferty; within
// 1 % of the exact value at 0.99 for every dof >= 1).
double chi_square_quantile(int dof, double probability);

// values: one estimate per part; pooled_error: the error of the estimate from all parts.
EstimateAgreement agreement_of_parts(const std::vector<double>& values, double pooled_error,
                                     double level = kAgreementLevel);

}  // namespace memtube
