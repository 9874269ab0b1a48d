#pragma once
// The tubulation transition from Widom chemical potentials along n_P at fixed (kappa, C0,
// epsilon^2, A/A_p) (docs/method.md sections 5 and 8). Pure C++.
#include <limits>
#include <vector>

namespace memtube {

struct ChemicalPotentialPoint {
  int n_p = 0;
  double mu_ex = 0, mu_ex_err = 0, mu_p = 0, mu_p_err = 0, mu_t = 0, mu_t_err = 0;
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();  // "not defined here"

struct Transition {
  // The paper's criterion: the smallest n_P with mu_p - mu_t > mu_ex (-1: none in the range).
  int n_p_crit = -1;
  // The grid step below n_p_crit: the transition lies in (n_p_crit - resolution, n_p_crit]
  // (0 when n_p_crit is the first point).
  int n_p_crit_resolution = 0;
  double mu_max = kNaN, mu_max_err = kNaN;  // mu_ex at the point just before n_p_crit
  // [S] Table I's <mu_p - mu_t>: the mean over every n_P > n_p_crit with a finite mu_p - mu_t,
  // the standard deviation over those points, and their number (NaN, 0: no such point).
  double dmu_pt_after = kNaN, dmu_pt_after_sd = kNaN;
  int dmu_pt_after_points = 0;
  double dmu_pt_at_crit = kNaN, dmu_pt_at_crit_err = kNaN;  // mu_p - mu_t at n_p_crit
  // The drop: first n_P after the maximum of mu_ex where mu_ex lies more than two combined
  // standard errors below that maximum (-1: none).
  int n_p_drop = -1;
};

// Points in any order; they are sorted by n_P. Infinite mu_t (no tubular insertions) never
// satisfies the criterion.
Transition find_transition(std::vector<ChemicalPotentialPoint> points);

}  // namespace memtube
