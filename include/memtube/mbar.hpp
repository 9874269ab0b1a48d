#pragma once
// The multistate Bennett acceptance ratio (MBAR; Shirts & Chodera, J. Chem. Phys. 129, 124105,
// 2008): dimensionless free energies f_k of K states from N samples pooled over the states that
// drew them, each sample's reduced energy u_k(x_n) known in every state. Self-consistent
// iteration in log space, then Newton steps on the convex MBAR objective. Pure C++ (Eigen).
#include <Eigen/Dense>
#include <vector>

namespace memtube {

struct MbarResult {
  Eigen::VectorXd free_energies;    // f_k, f_0 = 0
  Eigen::VectorXd log_denominator;  // per sample: ln sum_k N_k exp(f_k - u_k(x_n))
  Eigen::MatrixXd overlap;          // O_ij = sum_n W_ni W_nj N_j (rows sum to 1)
  int iterations = 0;
  bool converged = false;
  double max_gradient = 0;  // largest |N_i (sum_n W_ni - 1)| at the solution
};

// reduced_energies: K x N, entry (k, n) = u_k(x_n); samples_per_state: N_k (sum = N; a state
// with N_k = 0 is evaluated, not sampled). Throws std::invalid_argument on inconsistent sizes or
// non-finite energies of sampled states' own samples.
// `start` (optional, K values): initial f, e.g. the full solution when bootstrapping.
MbarResult solve_mbar(const Eigen::MatrixXd& reduced_energies, const std::vector<int>& samples_per_state,
                      double tolerance = 1e-12, int max_iterations = 100000,
                      const Eigen::VectorXd* start = nullptr);

// Normalised MBAR weights W_n of the samples in a state with reduced energies u(x_n) (one of the
// K states or any other): W_n = exp(f - u_n - log_denominator_n), f from the normalisation.
// Returns the weights; `free_energy` (if given) receives f of that state.
Eigen::VectorXd mbar_weights(const MbarResult& result, const Eigen::VectorXd& state_energies,
                             double* free_energy = nullptr);

// The smallest overlap between neighbouring states, min_k O_{k,k+1} (1 for K = 1).
double smallest_neighbour_overlap(const MbarResult& result);

}  // namespace memtube
