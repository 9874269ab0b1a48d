#pragma once
// Staged-insertion estimates of every sweep point of a results file: the point's ladders, their
// production samples pooled, MBAR and the block bootstrap (staged_estimate.hpp), with the exchange
// statistics. Used by `memtube analyze` and `memtube info`. Pure C++.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "memtube/estimate_agreement.hpp"
#include "memtube/harmonic_insertion.hpp"
#include "memtube/replica_flow.hpp"
#include "memtube/run_record.hpp"
#include "memtube/staged_estimate.hpp"

namespace memtube {

// The staged samples an analysis uses: those at steps after max(equilibration steps, from) and at
// or before `until` (0: to the end). A span ending early gives the estimate a shorter run of the
// same seeds would have given from its samples (the run's cumulative exchange counters excepted),
// so runs of different lengths compare at equal length.
struct StagedSpan {
  std::int64_t from = 0, until = 0;
  StagedSpan(std::int64_t first = 0, std::int64_t last = 0) : from(first), until(last) {}
  bool holds(std::int64_t step, std::int64_t equilibration_steps) const {
    return step > std::max(equilibration_steps, from) && (until <= 0 || step <= until);
  }
};

struct StagedPoint {
  int point = 0;
  int protein_count = 0;  // n_P of the point (without the test field)
  std::vector<int> ladders;
  std::vector<double> lambdas;              // (K), shared by the point's ladders
  std::vector<double> exchange_acceptance;  // (K - 1), mean over the ladders
  std::int64_t round_trips = 0;             // summed over the ladders' replicas
  ReplicaFlow flow;  // of the analysed samples (after first_step), one series per replica, ladder by ladder
  // Round trips in the analysed samples (replica_flow.hpp), summed over the ladders, and whether
  // every ladder has one; if not, every mu of the point is unconverged.
  std::int64_t analysed_round_trips = 0;
  bool ladders_crossed = false;
  StagedEstimate estimate;
  // Forward/backward check: mu_ex from the first and from the second half of production alone
  // (no bootstrap). Halves that differ by much more than the error mean a drifting estimate.
  double mu_ex_first_half = 0, mu_ex_second_half = 0;
  // mu_ex of each ladder alone (independent chains; no bootstrap), in the order of `ladders`.
  std::vector<double> ladder_mu_ex;
  // Whether the ladders and the two halves agree with mu_ex_err (estimate_agreement.hpp); if
  // either does not, every mu of the point is unconverged.
  EstimateAgreement ladder_agreement, halves_agreement;
  // Forward/backward convergence (alchemlyb's forward_backward_convergence): mu_ex from the first
  // (forward) and from the last (backward) 10 %, 20 %, ..., 100 % of every replica's production
  // series, no bootstrap; entry i is the fraction (i + 1) / 10.
  std::vector<double> forward_mu_ex, backward_mu_ex;
  // <du/dlambda> = <2 lambda_k a - 2 b> over the samples in window k (K), and its standard error
  // from blocks of the point's block length (thermodynamic integration; NaN under two blocks).
  std::vector<double> du_dlambda_mean, du_dlambda_err;
  // Steps between independent samples of each window's own series (at each sample time the
  // replica that holds the window; window_autocorrelation.hpp): g of b and of du/dlambda times the
  // staged sample interval, mean over the ladders (K; empty for a quick estimate).
  std::vector<double> b_correlation_steps, du_dlambda_correlation_steps;
  // BAR summed over neighbouring windows (bar.hpp), with the exclusion term: each pair's asymptotic
  // error times sqrt(g), g = (block_length - 1) / 2 the point's statistical inefficiency, summed in
  // quadrature (NaN when a window has no sample).
  double bar_mu_ex = std::numeric_limits<double>::quiet_NaN(),
         bar_mu_ex_err = std::numeric_limits<double>::quiet_NaN();
  // Thermodynamic integration of du_dlambda_mean (thermodynamic_integration.hpp) with the exclusion
  // term: its statistical and its quadrature error (trapezoid - Simpson).
  double ti_mu_ex = std::numeric_limits<double>::quiet_NaN(),
         ti_mu_ex_err = std::numeric_limits<double>::quiet_NaN(),
         ti_quadrature_error = std::numeric_limits<double>::quiet_NaN();
  // The convergence standard beyond MBAR's own checks (docs/analysis.md): BAR and TI within
  // kEstimatorAgreementSigmas combined errors of MBAR; the last half of the forward/backward table
  // (fractions 0.5 ... 0.9) within kEstimatorAgreementSigmas sd of its difference to the full
  // estimate, mu_ex_err sqrt(1/f - 1); at least kMinConvergedLadders ladders. Each one failed
  // leaves the point unconverged with its reason; a quick estimate checks the ladders only.
  bool estimators_agree = true, forward_backward_settled = true;
  // A quick estimate (staged_points_quick): no bootstrap error, no ladder or halves checks, and
  // every `thinning`-th sample only.
  bool quick = false;
  std::size_t thinning = 1;
  // The Gaussian (second-cumulant) estimate from the lambda = 0 couplings (harmonic_insertion.hpp),
  // with the exclusion term; its var_0(b) is the bare membrane's response to a field.
  GaussianInsertion gaussian;
};

// The convergence standard's thresholds (StagedPoint).
constexpr double kEstimatorAgreementSigmas = 3;
constexpr std::size_t kMinConvergedLadders = 4;

// One entry per sweep point (in point order); empty when the run has no staged insertion.
// span: the samples analysed (a later start where the high-lambda windows were still relaxing
// at the start of production, an earlier end to compare runs of different lengths).
std::vector<StagedPoint> staged_points(const RunRecord& record, StagedSpan span = {});

// The point estimates alone, for `memtube info`: every replica's series thinned to at most about
// `sample_limit` samples per point in all, MBAR without the bootstrap, and without the ladder and
// halves checks (they need the error); overlap, blocks and round trips are judged as in
// staged_points. Seconds on any file length; `memtube analyze` gives the full analysis.
std::vector<StagedPoint> staged_points_quick(const RunRecord& record, std::size_t sample_limit = 100000);

// Why a point's mu_ex is unconverged, joined by `separator` ("" when it is converged): "overlap",
// "blocks", "no round trip", "ladders disagree", "halves disagree", or "MBAR".
std::string unconverged_reasons(const StagedPoint& p, const std::string& separator = ", ");

// Lines for `memtube info`: the quick staged estimate of every point (staged_points_quick) with its
// convergence measures ("" without staged insertion).
std::string describe_staged(const RunRecord& record);

}  // namespace memtube
