#pragma once
// The excess chemical potential from staged-insertion samples (docs/analysis.md, staged
// insertion): MBAR over the windows of one sweep point, pooled over its ladders, with
// - mu_ex = f_{K-1} - f_0 + ln(N / (N - n_P)): the last term connects the staged ensemble (test
//   field uniform over the N - n_P free vertices at lambda = 0) with Widom's (insertion sites
//   uniform over all N vertices, occupied ones weight 0);
// - mu_t = mu_ex - ln(<1_t>_1 / <F_t>_0), 1_t = [H at the test field's host >= cut] (geometry
//   only), F_t the fraction of all N vertices with H >= cut, and mu_p likewise with 1 - 1_t and
//   1 - F_t: exactly the paper's inhomogeneous Widom definition, where an insertion at an occupied
//   tubular site counts (weight 0) among the tubular insertions. (<1_t>_0, the tubular fraction
//   of the free vertices, in place of <F_t>_0 would be off by ln(<1_t>_0 / <F_t>_0) wherever the
//   fields prefer tubules, as they do.)
// - errors by a moving-block bootstrap over each replica's time series (blocks of
//   2 g + 1 samples, g the largest statistical inefficiency of the samples' window energy
//   differences), and the smallest neighbour overlap of the MBAR overlap matrix; converged only
//   with overlap >= 0.03 and at least 10 blocks in every replica's series. Pure C++.
#include <vector>

#include <Eigen/Dense>

#include "memtube/window_energy.hpp"

namespace memtube {

struct StagedSample {
  int window = 0;       // coupling index at the sample
  double a = 0, b = 0;  // E(lambda) = E_others + lambda^2 a - 2 lambda b
  double host_curvature = 0;
  double tubular_fraction = 0;  // of all N vertices with H >= cut, at the sample
};

struct StagedSettings {
  double curvature_cut = 0.5;
  int bootstrap_samples = 100;
  unsigned bootstrap_seed = 2008;
  int block_length = 0;  // 0: from the statistical inefficiency (2 g + 1 samples)
  // Threads that evaluate the bootstrap resamples (0: the machine's, at most 8). The result does
  // not depend on it: every resample is drawn before any is evaluated.
  int threads = 0;
};

struct StagedEstimate {
  double mu_ex = 0, mu_ex_err = 0, mu_p = 0, mu_p_err = 0, mu_t = 0, mu_t_err = 0;
  double exclusion = 0;         // ln(N / (N - n_P)), included in every mu
  double smallest_overlap = 0;  // min_k O_{k,k+1}
  bool converged = false;       // MBAR converged and smallest_overlap >= 0.03 (mu_ex)
  // Kish effective sample sizes of the end-state averages behind mu_p and mu_t (the smaller of
  // <1_x>_1 and <F_x>_0); mu_p, mu_t converged only with mu_ex and a support >= 50.
  double support_p = 0, support_t = 0;
  bool converged_p = false, converged_t = false;
  int block_length = 0, samples = 0;
  double blocks_per_replica = 0;  // the shortest replica series in blocks
  Eigen::VectorXd free_energies;  // f_k, f_0 = 0 (without the exclusion term)
  Eigen::MatrixXd overlap;
};

constexpr double kMinConvergedOverlap = 0.03;
constexpr double kMinBlocksPerReplica = 10;
constexpr double kMinEndStateSupport = 50;

// series[r]: the samples of ladder replica r in time order (windows change by replica exchange).
StagedEstimate staged_insertion_estimate(const std::vector<std::vector<StagedSample>>& series,
                                         const std::vector<double>& lambdas, int vertices, int other_fields,
                                         const StagedSettings& settings = {});

}  // namespace memtube
