#pragma once
// The tubulation transition from Widom chemical potentials along n_P at fixed (kappa, C0,
// epsilon^2, A/A_p) (METHOD.md sections 5 and 8). Pure C++.
#include <vector>

namespace memtube {

struct ChemicalPotentialPoint {
  int n_p = 0;
  double mu_ex = 0, mu_ex_err = 0, mu_p = 0, mu_p_err = 0, mu_t = 0, mu_t_err = 0;
};

struct Transition {
  // The paper's criterion: the smallest n_P with mu_p - mu_t > mu_ex (-1: none in the range).
  int n_p_crit = -1;
  double mu_max = 0, mu_max_err = 0;              // mu_ex at the point before n_p_crit
  double dmu_pt_after = 0, dmu_pt_after_err = 0;  // mu_p - mu_t at n_p_crit
  // The drop: first n_P after the maximum of mu_ex where mu_ex lies more than two combined
  // standard errors below that maximum (-1: none).
  int n_p_drop = -1;
};

// Points in any order; they are sorted by n_P. Infinite mu_t (no tubular insertions) never
// satisfies the criterion.
Transition find_transition(std::vector<ChemicalPotentialPoint> points);

}  // namespace memtube
