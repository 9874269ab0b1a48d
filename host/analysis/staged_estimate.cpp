#include "memtube/staged_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include "memtube/autocorrelation.hpp"
#include "memtube/mbar.hpp"

namespace memtube {

namespace {

struct PointValues {
  double mu_ex = 0, mu_p = 0, mu_t = 0;
  double support_p = 0, support_t = 0;  // smallest Kish ESS of the two end-state averages
  MbarResult mbar;
};

// Kish effective sample size (sum c)^2 / sum c^2 of the non-negative contributions c_n to an
// average: ~1 when one reweighted sample carries it.
struct Support {
  double sum = 0, square = 0;
  void add(double c) {
    sum += c;
    square += c * c;
  }
  double effective() const { return square > 0 ? sum * sum / square : 0.0; }
};

// mu_ex, mu_p, mu_t (without the exclusion term) of a pool of samples.
PointValues evaluate(const std::vector<const StagedSample*>& pool, const std::vector<double>& lambdas,
                     double cut, const Eigen::VectorXd* start = nullptr) {
  const int windows = static_cast<int>(lambdas.size());
  std::vector<const StagedSample*> ordered;
  std::vector<int> counts(windows, 0);
  for (int k = 0; k < windows; ++k)
    for (const StagedSample* s : pool)
      if (s->window == k) {
        ordered.push_back(s);
        ++counts[k];
      }
  Eigen::MatrixXd u(windows, ordered.size());
  for (int k = 0; k < windows; ++k)
    for (std::size_t n = 0; n < ordered.size(); ++n)
      u(k, n) = window_energy(ordered[n]->a, ordered[n]->b, lambdas[k]);
  PointValues v;
  v.mbar = solve_mbar(u, counts, 1e-12, 100000, start);
  v.mu_ex = v.mbar.free_energies(windows - 1) - v.mbar.free_energies(0);
  // <1_t> in the end states from the MBAR weights.
  const Eigen::VectorXd first = mbar_weights(v.mbar, u.row(0).transpose());
  const Eigen::VectorXd last = mbar_weights(v.mbar, u.row(windows - 1).transpose());
  // <F_t>_0, <F_p>_0 and <1_t>_1, <1_p>_1, each summed directly (1 - x loses a tiny share).
  double tubular_first = 0, planar_first = 0, tubular_last = 0, planar_last = 0;
  Support tf, pf, tl, pl;
  for (std::size_t n = 0; n < ordered.size(); ++n) {
    tubular_first += first(n) * ordered[n]->tubular_fraction;
    planar_first += first(n) * (1 - ordered[n]->tubular_fraction);
    (ordered[n]->host_curvature >= cut ? tubular_last : planar_last) += last(n);
    tf.add(first(n) * ordered[n]->tubular_fraction);
    pf.add(first(n) * (1 - ordered[n]->tubular_fraction));
    (ordered[n]->host_curvature >= cut ? tl : pl).add(last(n));
  }
  v.support_t = std::min(tf.effective(), tl.effective());
  v.support_p = std::min(pf.effective(), pl.effective());
  const double infinity = std::numeric_limits<double>::infinity();
  v.mu_t =
      tubular_first > 0 && tubular_last > 0 ? v.mu_ex - std::log(tubular_last / tubular_first) : infinity;
  v.mu_p = planar_first > 0 && planar_last > 0 ? v.mu_ex - std::log(planar_last / planar_first) : infinity;
  return v;
}

double sd_of(const std::vector<double>& x) {
  if (x.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  double mean = 0, square = 0;
  for (double v : x) mean += v / x.size();
  for (double v : x) square += (v - mean) * (v - mean);
  return std::sqrt(square / (x.size() - 1));
}

}  // namespace

StagedEstimate staged_insertion_estimate(const std::vector<std::vector<StagedSample>>& series,
                                         const std::vector<double>& lambdas, int vertices, int other_fields,
                                         const StagedSettings& settings) {
  const int windows = static_cast<int>(lambdas.size());
  if (windows < 2) throw std::invalid_argument("staged insertion needs at least two windows");
  if (!(other_fields >= 0 && other_fields < vertices))
    throw std::invalid_argument("staged insertion: " + std::to_string(other_fields) + " fields on " +
                                std::to_string(vertices) + " vertices");
  std::vector<const StagedSample*> pool;
  for (const auto& s : series)
    for (const auto& x : s) {
      if (x.window < 0 || x.window >= windows)
        throw std::invalid_argument("staged insertion: a sample of window " + std::to_string(x.window) +
                                    " of " + std::to_string(windows));
      pool.push_back(&x);
    }
  StagedEstimate e;
  e.samples = static_cast<int>(pool.size());
  e.exclusion = std::log(static_cast<double>(vertices) / (vertices - other_fields));
  const PointValues all = evaluate(pool, lambdas, settings.curvature_cut);
  e.free_energies = all.mbar.free_energies;
  e.overlap = all.mbar.overlap;
  e.smallest_overlap = smallest_neighbour_overlap(all.mbar);
  e.converged = all.mbar.converged && e.smallest_overlap >= kMinConvergedOverlap;
  e.support_p = all.support_p;
  e.support_t = all.support_t;
  e.mu_ex = all.mu_ex + e.exclusion;
  e.mu_p = all.mu_p + e.exclusion;
  e.mu_t = all.mu_t + e.exclusion;

  // Block length from the correlation of each replica's energy difference between the end states.
  e.block_length = settings.block_length;
  if (e.block_length <= 0) {
    double g = 1;
    for (const auto& s : series) {
      std::vector<double> difference;
      for (const auto& x : s)
        difference.push_back(window_energy(x.a, x.b, lambdas.back()) -
                             window_energy(x.a, x.b, lambdas.front()));
      g = std::max(g, statistical_inefficiency(difference));
    }
    e.block_length = static_cast<int>(std::ceil(2 * g + 1));
  }
  std::size_t shortest = std::numeric_limits<std::size_t>::max();
  for (const auto& s : series)
    if (!s.empty()) shortest = std::min(shortest, s.size());
  e.blocks_per_replica =
      shortest == std::numeric_limits<std::size_t>::max() ? 0.0 : double(shortest) / e.block_length;
  // A bootstrap over a handful of blocks cannot measure the error: unconverged.
  e.converged = e.converged && e.blocks_per_replica >= kMinBlocksPerReplica;
  // Moving-block bootstrap: each replica's series rebuilt from blocks drawn with replacement.
  // Every block start is drawn first, in one engine's order, so the resamples and their results
  // do not depend on how many threads evaluate them.
  std::mt19937_64 engine(settings.bootstrap_seed);
  const int resamples = std::max(settings.bootstrap_samples, 0);
  std::vector<std::vector<std::size_t>> starts(resamples);
  for (auto& drawn : starts)
    for (const auto& s : series) {
      if (s.empty()) continue;
      const std::size_t length = std::min<std::size_t>(e.block_length, s.size());
      std::uniform_int_distribution<std::size_t> start(0, s.size() - length);
      for (std::size_t taken = 0; taken < s.size(); taken += length) drawn.push_back(start(engine));
    }
  // Only the three mu of each resample are kept (its MBAR solution holds N values).
  struct Mus {
    double ex, p, t;
  };
  std::vector<Mus> values(resamples);
  auto evaluate_resample = [&](int b) {
    std::vector<const StagedSample*> resample;
    std::size_t next = 0;
    for (const auto& s : series) {
      if (s.empty()) continue;
      const std::size_t length = std::min<std::size_t>(e.block_length, s.size());
      for (std::size_t taken = 0; taken < s.size();) {
        const std::size_t first = starts[b][next++];
        for (std::size_t i = first; i < first + length && taken < s.size(); ++i, ++taken)
          resample.push_back(&s[i]);
      }
    }
    const PointValues v = evaluate(resample, lambdas, settings.curvature_cut, &all.mbar.free_energies);
    values[b] = Mus{v.mu_ex, v.mu_p, v.mu_t};
  };
  const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
  const int workers =
      std::min(resamples, settings.threads > 0 ? settings.threads : static_cast<int>(std::min(hardware, 8u)));
  std::vector<std::exception_ptr> failures(std::max(workers, 1));
  std::vector<std::thread> workers_running;
  for (int w = 0; w < workers; ++w)
    workers_running.emplace_back([&, w] {
      try {
        for (int b = w; b < resamples; b += workers) evaluate_resample(b);
      } catch (...) {
        failures[w] = std::current_exception();
      }
    });
  for (std::thread& t : workers_running) t.join();
  for (const std::exception_ptr& failure : failures)
    if (failure) std::rethrow_exception(failure);
  std::vector<double> mu_ex, mu_p, mu_t;
  for (const Mus& v : values) {
    mu_ex.push_back(v.ex);
    if (std::isfinite(v.p)) mu_p.push_back(v.p);
    if (std::isfinite(v.t)) mu_t.push_back(v.t);
  }
  // mu_p, mu_t rest on end-state averages that can be carried by a few reweighted samples.
  e.converged_p = e.converged && std::isfinite(e.mu_p) && e.support_p >= kMinEndStateSupport;
  e.converged_t = e.converged && std::isfinite(e.mu_t) && e.support_t >= kMinEndStateSupport;
  e.mu_ex_err = sd_of(mu_ex);
  e.mu_p_err = mu_p.size() == mu_ex.size() ? sd_of(mu_p) : std::numeric_limits<double>::quiet_NaN();
  e.mu_t_err = mu_t.size() == mu_ex.size() ? sd_of(mu_t) : std::numeric_limits<double>::quiet_NaN();
  return e;
}

}  // namespace memtube
