#include "memtube/mbar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace memtube {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

double log_sum_exp(const Eigen::VectorXd& x) {
  const double top = x.maxCoeff();
  if (!std::isfinite(top)) return top;
  return top + std::log((x.array() - top).exp().sum());
}

// ln sum_k N_k exp(f_k - u_kn) for every sample: one contiguous column of u per sample.
Eigen::VectorXd log_denominators(const Eigen::MatrixXd& u, const Eigen::VectorXd& log_counts,
                                 const Eigen::VectorXd& f) {
  const Eigen::Index states = u.rows();
  Eigen::VectorXd out(u.cols());
  Eigen::VectorXd offset = log_counts + f;
  Eigen::ArrayXd terms(states);
  for (Eigen::Index n = 0; n < u.cols(); ++n) {
    terms = offset.array() - u.col(n).array();
    const double top = terms.maxCoeff();
    out(n) = std::isfinite(top) ? top + std::log((terms - top).exp().sum()) : top;  // Eigen's vector exp
  }
  return out;
}

// f_k = -ln sum_n exp(-u_kn - L_n), shifted so that f_0 = 0. Two passes over the columns of u
// (contiguous in memory): the largest exponent of every state, then the sums.
Eigen::VectorXd self_consistent_update(const Eigen::MatrixXd& u, const Eigen::VectorXd& log_denominator) {
  const Eigen::Index states = u.rows();
  Eigen::VectorXd top = Eigen::VectorXd::Constant(states, -kInfinity), sum = Eigen::VectorXd::Zero(states);
  for (Eigen::Index n = 0; n < u.cols(); ++n)
    top = top.cwiseMax(-u.col(n) - Eigen::VectorXd::Constant(states, log_denominator(n)));
  // States without a finite exponent contribute nothing (their f is +-inf below).
  const Eigen::ArrayXd shift = top.array().isFinite().select(top.array(), 0.0);
  for (Eigen::Index n = 0; n < u.cols(); ++n)
    sum.array() += (-u.col(n).array() - log_denominator(n) - shift).exp();
  Eigen::VectorXd f(states);
  for (Eigen::Index k = 0; k < states; ++k)
    f(k) = std::isfinite(top(k)) ? -(top(k) + std::log(sum(k))) : -top(k);
  return f.array() - f(0);
}

// MBAR objective sum_n L_n - sum_k N_k f_k (convex in f; minimal at the solution).
double objective(const Eigen::VectorXd& log_denominator, const Eigen::VectorXd& counts,
                 const Eigen::VectorXd& f) {
  return log_denominator.sum() - counts.dot(f);
}

// W (N x K): W_nk = exp(f_k - u_kn - L_n).
Eigen::MatrixXd weight_matrix(const Eigen::MatrixXd& u, const Eigen::VectorXd& f,
                              const Eigen::VectorXd& log_denominator) {
  Eigen::MatrixXd w(u.cols(), u.rows());
  for (Eigen::Index n = 0; n < u.cols(); ++n)
    for (Eigen::Index k = 0; k < u.rows(); ++k) w(n, k) = std::exp(f(k) - u(k, n) - log_denominator(n));
  return w;
}

}  // namespace

MbarResult solve_mbar(const Eigen::MatrixXd& reduced_energies, const std::vector<int>& samples_per_state,
                      double tolerance, int max_iterations, const Eigen::VectorXd* start) {
  const Eigen::Index states = reduced_energies.rows(), samples = reduced_energies.cols();
  if (states < 1 || static_cast<Eigen::Index>(samples_per_state.size()) != states)
    throw std::invalid_argument("MBAR: " + std::to_string(samples_per_state.size()) + " sample counts for " +
                                std::to_string(states) + " states");
  Eigen::VectorXd counts(states), log_counts(states);
  long total = 0;
  for (Eigen::Index k = 0; k < states; ++k) {
    if (samples_per_state[k] < 0) throw std::invalid_argument("MBAR: a negative sample count");
    counts(k) = samples_per_state[k];
    log_counts(k) = samples_per_state[k] > 0 ? std::log(counts(k)) : -kInfinity;
    total += samples_per_state[k];
  }
  if (total != samples || samples == 0)
    throw std::invalid_argument("MBAR: sample counts add up to " + std::to_string(total) + ", not " +
                                std::to_string(samples));
  if (reduced_energies.array().isNaN().any()) throw std::invalid_argument("MBAR: NaN reduced energies");
  // Samples of a state are columns [offset_k, offset_k + N_k); their own energy must be finite.
  for (Eigen::Index k = 0, offset = 0; k < states; offset += samples_per_state[k], ++k)
    for (Eigen::Index n = offset; n < offset + samples_per_state[k]; ++n)
      if (!std::isfinite(reduced_energies(k, n)))
        throw std::invalid_argument("MBAR: sample " + std::to_string(n) + " of state " + std::to_string(k) +
                                    " has no finite energy in its own state");

  MbarResult result;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(states);
  if (start) {
    if (start->size() != states) throw std::invalid_argument("MBAR: a start with the wrong number of states");
    f = start->array() - (*start)(0);
  }
  Eigen::VectorXd log_denominator = log_denominators(reduced_energies, log_counts, f);
  // Self-consistent iteration until the change is small, then Newton (quadratic convergence).
  for (; result.iterations < max_iterations; ++result.iterations) {
    const Eigen::VectorXd next = self_consistent_update(reduced_energies, log_denominator);
    const double change = (next - f).cwiseAbs().maxCoeff();
    f = next;
    log_denominator = log_denominators(reduced_energies, log_counts, f);
    // Newton takes over early: the iteration converges linearly, slowly where overlap is poor, and
    // the line-searched Newton steps below converge from any start (the objective is convex).
    if (change < 1e-2 || result.iterations >= 10 || states == 1) break;
  }
  // Newton on the sampled states but the first (its f fixed); the unsampled ones do not enter the
  // denominators and follow from the solution.
  std::vector<Eigen::Index> free_states;
  for (Eigen::Index k = 0, first = -1; k < states; ++k)
    if (samples_per_state[k] > 0) {
      if (first < 0) {
        first = k;
      } else {
        free_states.push_back(k);
      }
    }
  const Eigen::Index m = static_cast<Eigen::Index>(free_states.size());
  for (int newton = 0; newton < 100 && m > 0; ++newton, ++result.iterations) {
    const Eigen::MatrixXd w = weight_matrix(reduced_energies, f, log_denominator);
    const Eigen::VectorXd column_sums = w.colwise().sum().transpose();
    const Eigen::VectorXd gradient = counts.cwiseProduct(column_sums) - counts;
    Eigen::MatrixXd hessian = -(counts.asDiagonal() * (w.transpose() * w) * counts.asDiagonal());
    hessian.diagonal() += counts.cwiseProduct(column_sums);
    Eigen::MatrixXd reduced_hessian(m, m);
    Eigen::VectorXd reduced_gradient(m);
    for (Eigen::Index i = 0; i < m; ++i) {
      reduced_gradient(i) = gradient(free_states[i]);
      for (Eigen::Index j = 0; j < m; ++j) reduced_hessian(i, j) = hessian(free_states[i], free_states[j]);
    }
    const Eigen::VectorXd step = reduced_hessian.ldlt().solve(reduced_gradient);
    if (!step.allFinite()) break;
    const double start = objective(log_denominator, counts, f);
    double scale = 1;
    bool improved = false;
    for (int halving = 0; halving < 40; ++halving, scale *= 0.5) {
      Eigen::VectorXd trial = f;
      for (Eigen::Index i = 0; i < m; ++i) trial(free_states[i]) -= scale * step(i);
      const Eigen::VectorXd trial_denominator = log_denominators(reduced_energies, log_counts, trial);
      if (objective(trial_denominator, counts, trial) <= start) {
        f = trial;
        log_denominator = trial_denominator;
        improved = true;
        break;
      }
    }
    if (!improved || (scale * step).cwiseAbs().maxCoeff() < tolerance) break;
  }
  // Every state (unsampled ones included) from the converged denominators, f_0 = 0.
  f = self_consistent_update(reduced_energies, log_denominator);
  log_denominator = log_denominators(reduced_energies, log_counts, f);
  const Eigen::MatrixXd w = weight_matrix(reduced_energies, f, log_denominator);
  result.max_gradient = (counts.cwiseProduct(w.colwise().sum().transpose()) - counts).cwiseAbs().maxCoeff();
  result.converged = result.max_gradient < 1e-8 * std::max(1.0, static_cast<double>(samples));
  result.free_energies = f;
  result.log_denominator = log_denominator;
  result.overlap = (w.transpose() * w) * counts.asDiagonal();
  return result;
}

Eigen::VectorXd mbar_weights(const MbarResult& result, const Eigen::VectorXd& state_energies,
                             double* free_energy) {
  if (state_energies.size() != result.log_denominator.size())
    throw std::invalid_argument("MBAR weights: energies for " + std::to_string(state_energies.size()) +
                                " samples, the solution has " +
                                std::to_string(result.log_denominator.size()));
  const Eigen::VectorXd log_w = -state_energies - result.log_denominator;
  const double f = -log_sum_exp(log_w);
  if (free_energy) *free_energy = f;
  return (log_w.array() + f).exp();
}

double smallest_neighbour_overlap(const MbarResult& result) {
  double smallest = 1;
  for (Eigen::Index k = 0; k + 1 < result.overlap.rows(); ++k)
    smallest = std::min(smallest, result.overlap(k, k + 1));
  return smallest;
}

}  // namespace memtube
