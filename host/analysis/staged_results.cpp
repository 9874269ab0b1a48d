#include "memtube/staged_results.hpp"

#include "memtube/bar.hpp"
#include "memtube/harmonic_insertion.hpp"
#include "memtube/thermodynamic_integration.hpp"
#include "memtube/window_autocorrelation.hpp"
#include "memtube/window_energy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <sstream>
#include <stdexcept>

namespace memtube {

namespace {

// The production samples of each batch replica of the given ladders, in time order.
std::vector<std::vector<StagedSample>> staged_series(const RunRecord& record, const std::vector<int>& ladders,
                                                     StagedSpan span) {
  const StagedRecord& s = record.staged;
  const std::size_t R = record.replicas.size(), K = s.windows;
  std::vector<std::vector<StagedSample>> series;
  for (int l : ladders)
    for (std::size_t k = 0; k < K; ++k) {
      const int r = s.members[l * K + k];
      series.emplace_back();
      for (std::size_t i = 0; i < s.samples(); ++i) {
        if (!span.holds(s.step[i], record.equilibration_steps)) continue;
        const std::size_t j = i * R + r;
        series.back().push_back({s.window[j], s.a[j], s.b[j], s.host_curvature[j], s.tubular_fraction[j]});
      }
    }
  return series;
}

// Every `stride`-th sample of each series (the first kept).
std::vector<std::vector<StagedSample>> thinned(const std::vector<std::vector<StagedSample>>& series,
                                               std::size_t stride) {
  std::vector<std::vector<StagedSample>> out(series.size());
  for (std::size_t r = 0; r < series.size(); ++r)
    for (std::size_t i = 0; i < series[r].size(); i += stride) out[r].push_back(series[r][i]);
  return out;
}

// <du/dlambda> per window over every sample held in it, with a block standard error (blocks of
// `block_length` consecutive samples of one replica while it stays in the window count as one).
void window_derivatives(const std::vector<std::vector<StagedSample>>& series,
                        const std::vector<double>& lambdas, int block_length, std::vector<double>& mean,
                        std::vector<double>& err) {
  const std::size_t K = lambdas.size();
  std::vector<double> sum(K, 0), count(K, 0);
  std::vector<std::vector<double>> blocks(K);
  const std::size_t length = static_cast<std::size_t>(std::max(block_length, 1));
  for (const auto& one : series)
    for (std::size_t start = 0; start < one.size(); start += length) {
      std::vector<double> block_sum(K, 0), block_count(K, 0);
      for (std::size_t i = start; i < std::min(one.size(), start + length); ++i) {
        const StagedSample& x = one[i];
        const double d = window_energy_slope(x.a, x.b, lambdas[x.window]);
        sum[x.window] += d;
        count[x.window] += 1;
        block_sum[x.window] += d;
        block_count[x.window] += 1;
      }
      for (std::size_t k = 0; k < K; ++k)
        if (block_count[k] > 0) blocks[k].push_back(block_sum[k] / block_count[k]);
    }
  mean.assign(K, std::nan(""));
  err.assign(K, std::nan(""));
  for (std::size_t k = 0; k < K; ++k) {
    if (count[k] > 0) mean[k] = sum[k] / count[k];
    const std::size_t n = blocks[k].size();
    if (n < 2) continue;
    double m = 0, square = 0;
    for (double v : blocks[k]) m += v / n;
    for (double v : blocks[k]) square += (v - m) * (v - m);
    err[k] = std::sqrt(square / (n - 1) / n);
  }
}

// BAR between every pair of neighbouring windows from the samples each holds, summed.
void neighbour_bar(const std::vector<std::vector<StagedSample>>& series, const std::vector<double>& lambdas,
                   int block_length, double& value, double& error) {
  const std::size_t K = lambdas.size();
  std::vector<std::vector<const StagedSample*>> held(K);
  for (const auto& one : series)
    for (const StagedSample& x : one) held[x.window].push_back(&x);
  const double inefficiency = std::max(1.0, (block_length - 1) / 2.0);
  value = 0;
  double variance = 0;
  for (std::size_t k = 0; k + 1 < K; ++k) {
    if (held[k].empty() || held[k + 1].empty()) {
      value = error = std::nan("");
      return;
    }
    std::vector<double> forward, reverse;
    for (const StagedSample* x : held[k])
      forward.push_back(window_energy(x->a, x->b, lambdas[k + 1]) - window_energy(x->a, x->b, lambdas[k]));
    for (const StagedSample* x : held[k + 1])
      reverse.push_back(window_energy(x->a, x->b, lambdas[k]) - window_energy(x->a, x->b, lambdas[k + 1]));
    const BarEstimate pair = bar_free_energy(forward, reverse);
    value += pair.delta_f;
    variance += pair.error * pair.error * inefficiency;
  }
  error = std::sqrt(variance);
}

// Exchange acceptance per window pair (mean over the point's ladders) and round trips.
void ladder_statistics(const StagedRecord& s, int K, StagedPoint& p) {
  p.exchange_acceptance.assign(K - 1, 0.0);
  for (int l : p.ladders) {
    for (int k = 0; k + 1 < K; ++k) {
      const auto tried = s.attempts[l * (K - 1) + k];
      p.exchange_acceptance[k] +=
          (tried > 0 ? double(s.accepts[l * (K - 1) + k]) / tried : 0.0) / p.ladders.size();
    }
    for (int k = 0; k < K; ++k) p.round_trips += s.round_trips[l * K + k];
  }
}

// TI beside MBAR and BAR, whether the three agree, and whether the last half of the
// forward/backward table has settled (StagedPoint::estimators_agree, forward_backward_settled).
void check_standard(StagedPoint& p) {
  const double mu = p.estimate.mu_ex, err = p.estimate.mu_ex_err, z = kEstimatorAgreementSigmas;
  if (p.du_dlambda_mean.size() == p.lambdas.size()) {
    const TrapezoidIntegral ti = trapezoid_integral(p.lambdas, p.du_dlambda_mean, p.du_dlambda_err);
    p.ti_mu_ex = ti.value + p.estimate.exclusion;
    p.ti_mu_ex_err = ti.error;
    p.ti_quadrature_error = ti.quadrature_error;
  }
  // A NaN error term (too few blocks, two windows) drops out; a NaN estimate cannot agree.
  auto square = [](double x) { return std::isfinite(x) ? x * x : 0.0; };
  auto agrees = [&](double other, std::initializer_list<double> errors) {
    double variance = square(err);
    for (double e : errors) variance += square(e);
    return std::isfinite(other) && std::abs(other - mu) <= z * std::sqrt(variance);
  };
  p.estimators_agree = std::isfinite(mu) && agrees(p.bar_mu_ex, {p.bar_mu_ex_err}) &&
                       agrees(p.ti_mu_ex, {p.ti_mu_ex_err, p.ti_quadrature_error});
  p.forward_backward_settled = true;
  for (std::size_t i = 4; i + 1 < p.forward_mu_ex.size() && std::isfinite(err); ++i) {
    const double f = double(i + 1) / 10, allowed = z * err * std::sqrt(1 / f - 1);
    p.forward_backward_settled = p.forward_backward_settled && std::abs(p.forward_mu_ex[i] - mu) <= allowed &&
                                 std::abs(p.backward_mu_ex[i] - mu) <= allowed;
  }
}

// What the full analysis adds to a point's estimate: the halves, each ladder alone, the forward
// and backward convergence, <du/dlambda> per window, BAR over neighbours, the Gaussian estimate;
// ladders or halves that disagree leave the point unconverged.
void check_estimate(const std::vector<std::vector<StagedSample>>& series, int vertices,
                    const StagedSettings& settings, StagedPoint& p) {
  const int K = static_cast<int>(p.lambdas.size()), n_p = p.protein_count;
  StagedSettings point_only = settings;
  point_only.bootstrap_samples = 0;
  std::size_t shortest = series.empty() ? 0 : series.front().size();
  for (const auto& one : series) shortest = std::min(shortest, one.size());
  for (int half = 0; half < 2 && shortest >= 4; ++half) {
    std::vector<std::vector<StagedSample>> part;
    for (const auto& one : series) {
      const std::size_t middle = one.size() / 2;
      part.emplace_back(half == 0 ? one.begin() : one.begin() + middle,
                        half == 0 ? one.begin() + middle : one.end());
    }
    const double mu = staged_insertion_estimate(part, p.lambdas, vertices, n_p, point_only).mu_ex;
    (half == 0 ? p.mu_ex_first_half : p.mu_ex_second_half) = mu;
  }
  // Independent ladders, and the halves, must agree within the pooled error: the block bootstrap
  // cannot see ladders stuck in different shapes, each stationary on its own.
  for (std::size_t l = 0; l < p.ladders.size(); ++l) {
    const std::vector<std::vector<StagedSample>> one(series.begin() + l * K, series.begin() + (l + 1) * K);
    p.ladder_mu_ex.push_back(staged_insertion_estimate(one, p.lambdas, vertices, n_p, point_only).mu_ex);
  }
  p.ladder_agreement = agreement_of_parts(p.ladder_mu_ex, p.estimate.mu_ex_err);
  // Fraction 1 in both directions is the pooled estimate itself: no solve for it.
  for (int tenth = 1; tenth <= 10 && shortest >= 10; ++tenth)
    for (int backward = 0; backward < 2; ++backward) {
      if (tenth == 10) {
        (backward ? p.backward_mu_ex : p.forward_mu_ex).push_back(p.estimate.mu_ex);
        continue;
      }
      std::vector<std::vector<StagedSample>> part;
      for (const auto& one : series) {
        const std::size_t length = one.size() * tenth / 10;
        part.emplace_back(backward ? one.end() - length : one.begin(),
                          backward ? one.end() : one.begin() + length);
      }
      const double mu = staged_insertion_estimate(part, p.lambdas, vertices, n_p, point_only).mu_ex;
      (backward ? p.backward_mu_ex : p.forward_mu_ex).push_back(mu);
    }
  window_derivatives(series, p.lambdas, p.estimate.block_length, p.du_dlambda_mean, p.du_dlambda_err);
  neighbour_bar(series, p.lambdas, p.estimate.block_length, p.bar_mu_ex, p.bar_mu_ex_err);
  p.bar_mu_ex += p.estimate.exclusion;
  {
    // The Gaussian (second-cumulant) estimate from the couplings sampled at lambda = 0.
    std::vector<double> a, b;
    for (const auto& one : series)
      for (const StagedSample& x : one)
        if (x.window == 0) {
          a.push_back(x.a);
          b.push_back(x.b);
        }
    p.gaussian = gaussian_insertion(a, b, p.estimate.exclusion);
  }
  if (shortest >= 4)
    p.halves_agreement = agreement_of_parts({p.mu_ex_first_half, p.mu_ex_second_half}, p.estimate.mu_ex_err);
  check_standard(p);
  if (!p.ladder_agreement.agree || !p.halves_agreement.agree || !p.estimators_agree ||
      !p.forward_backward_settled)
    p.estimate.converged = p.estimate.converged_p = p.estimate.converged_t = false;
}

// quick: thinned to about sample_limit samples per point, no bootstrap, no ladder or halves checks.
std::vector<StagedPoint> points_of(const RunRecord& record, StagedSpan span, bool quick,
                                   std::size_t sample_limit) {
  const StagedRecord& s = record.staged;
  std::vector<StagedPoint> points;
  if (s.windows == 0) return points;
  const int K = s.windows;
  points.resize(record.point_count);
  for (int p = 0; p < record.point_count; ++p) points[p].point = p;
  for (const ReplicaInfo& info : record.replicas)
    if (info.window == 0) {
      if (info.ladder < 0 || info.ladder >= s.ladders() || info.point < 0 || info.point >= record.point_count)
        throw std::runtime_error("replicas/ladder or replicas/point out of range");
      points[info.point].ladders.push_back(info.ladder);
    }
  for (StagedPoint& p : points) {
    if (p.ladders.empty()) continue;
    const int first = p.ladders.front();
    p.lambdas.assign(s.lambdas.begin() + first * K, s.lambdas.begin() + (first + 1) * K);
    // Rows are laid out ladder by ladder (row = ladder x K + window; checked on reading).
    p.protein_count = record.replicas[static_cast<std::size_t>(first) * K].protein_count;
    const int n_p = p.protein_count;
    StagedSettings settings;
    settings.curvature_cut = record.widom_settings.curvature_cut;
    // Every ladder of a point carries the same couplings (the pilot spaces them per point).
    for (int l : p.ladders)
      if (!std::equal(s.lambdas.begin() + l * K, s.lambdas.begin() + (l + 1) * K, p.lambdas.begin()))
        throw std::runtime_error("staged/lambdas: the ladders of point " + std::to_string(p.point) +
                                 " differ");
    ladder_statistics(s, K, p);
    auto series = staged_series(record, p.ladders, span);
    std::vector<std::vector<int>> windows;
    for (const auto& one : series) {
      windows.emplace_back();
      for (const StagedSample& sample : one) windows.back().push_back(sample.window);
    }
    p.flow = replica_flow(windows, K);
    std::size_t pooled = 0;
    for (const auto& one : series) pooled += one.size();
    if (quick) {
      p.quick = true;
      settings.bootstrap_samples = 0;
      p.thinning =
          std::max<std::size_t>(1, (pooled + sample_limit - 1) / std::max<std::size_t>(sample_limit, 1));
      if (p.thinning > 1) series = thinned(series, p.thinning);
    }
    p.mu_ex_first_half = p.mu_ex_second_half = std::nan("");
    if (pooled == 0) {  // no sample in the span: no estimate
      StagedEstimate& e = p.estimate;
      e.mu_ex = e.mu_ex_err = e.mu_p = e.mu_p_err = e.mu_t = e.mu_t_err = std::nan("");
      continue;
    }
    p.estimate = staged_insertion_estimate(series, p.lambdas, record.chain.vertex_count, n_p, settings);
    // A ladder no replica travelled through samples its windows from groups of replicas that
    // need not share one ensemble (replica_flow.hpp): not converged, whatever the blocks say (a
    // conservative rule: MBAR itself needs only each window's own equilibrium). At least one
    // round trip in every ladder, in the analysed samples (series are ladder by ladder, K each).
    p.ladders_crossed = true;
    for (std::size_t l = 0; l < p.ladders.size(); ++l) {
      std::int64_t trips = 0;
      for (int k = 0; k < K; ++k) trips += p.flow.round_trips[l * K + k];
      p.analysed_round_trips += trips;
      p.ladders_crossed = p.ladders_crossed && trips > 0;
    }
    if (!p.ladders_crossed || p.ladders.size() < kMinConvergedLadders)
      p.estimate.converged = p.estimate.converged_p = p.estimate.converged_t = false;
    if (quick) continue;
    check_estimate(series, record.chain.vertex_count, settings, p);
    // Steps between independent samples of each window's own series (window_autocorrelation.hpp).
    const double spacing = s.interval;
    p.b_correlation_steps =
        window_inefficiencies(series, p.lambdas, [](const StagedSample& x, double) { return x.b; });
    p.du_dlambda_correlation_steps = window_inefficiencies(
        series, p.lambdas,
        [](const StagedSample& x, double lambda) { return window_energy_slope(x.a, x.b, lambda); });
    for (double& g : p.b_correlation_steps) g *= spacing;
    for (double& g : p.du_dlambda_correlation_steps) g *= spacing;
  }
  return points;
}

}  // namespace

std::vector<StagedPoint> staged_points(const RunRecord& record, StagedSpan span) {
  return points_of(record, span, false, 0);
}

std::vector<StagedPoint> staged_points_quick(const RunRecord& record, std::size_t sample_limit) {
  return points_of(record, 0, true, sample_limit);
}

std::string unconverged_reasons(const StagedPoint& p, const std::string& separator) {
  const StagedEstimate& e = p.estimate;
  std::string reasons;
  auto add = [&](bool failed, const char* reason) {
    if (!failed) return;
    if (!reasons.empty()) reasons += separator;
    reasons += reason;
  };
  add(!(e.smallest_overlap >= kMinConvergedOverlap), "overlap");
  add(!(e.blocks_per_replica >= kMinBlocksPerReplica), "blocks");
  add(!p.ladders_crossed, "no round trip");
  add(!p.ladder_agreement.agree, "ladders disagree");
  add(!p.halves_agreement.agree, "halves disagree");
  add(!p.estimators_agree, "estimators disagree");
  add(!p.forward_backward_settled, "forward/backward drift");
  add(p.ladders.size() < kMinConvergedLadders, "fewer than 4 ladders");
  if (reasons.empty() && !e.converged) reasons = "MBAR";
  return reasons;
}

namespace {

// "mu +- err" for people: "-" when not a number, "- (unsupported)" when infinite (no sample of that
// class), "?" appended when not `supported`, no "+- err" when err is not a number.
std::string staged_value_text(double mu, double err, bool supported, const char* unsupported) {
  if (std::isinf(mu)) return std::string("- (") + unsupported + ")";
  if (!std::isfinite(mu)) return "-";
  char text[64];
  if (std::isfinite(err))
    std::snprintf(text, sizeof text, "%.2f +- %.2f%s", mu, err, supported ? "" : "?");
  else
    std::snprintf(text, sizeof text, "%.2f%s", mu, supported ? "" : "?");
  return text;
}

}  // namespace

std::string describe_staged(const RunRecord& record) {
  if (record.staged.windows == 0) return "";
  std::ostringstream out;
  const std::vector<StagedPoint> points = staged_points_quick(record);
  out << "  staged insertion: " << record.staged.windows << " windows, " << record.staged.ladders()
      << " ladders; mu from MBAR, point estimates only (no bootstrap error, no ladder or halves check: "
         "`memtube analyze` gives them); UNCONVERGED: overlap < 0.03, < 10 blocks per replica or no "
         "round trip in a ladder; ?: mu_p or mu_t carried by fewer than 50 effective samples; thinned: "
         "every k-th sample of a long run\n"
      << "  point   n_p   mu_ex     mu_p                  mu_t                  overlap  blocks  "
         "round trips  flow step     thinned  (round trips and flow: in the analysed samples)\n";
  for (const StagedPoint& p : points) {
    if (p.ladders.empty()) continue;
    if (p.estimate.samples == 0) {
      char line[96];
      std::snprintf(line, sizeof line, "  %5d  %4d   - (no production sample yet)\n", p.point,
                    p.protein_count);
      out << line;
      continue;
    }
    const StagedEstimate& e = p.estimate;
    // The largest fall of the replica flow f(k) and where (replica_flow.hpp).
    char step[32] = "-";
    if (p.flow.step_from >= 0)
      std::snprintf(step, sizeof step, "%.2f at %d|%d", p.flow.largest_fall, p.flow.step_from,
                    p.flow.step_to);
    char line[480];
    std::snprintf(
        line, sizeof line, "  %5d  %4d   %-8s  %-20s  %-20s  %7.3f  %6.1f  %11lld  %-13s %7zu%s\n", p.point,
        p.protein_count, staged_value_text(e.mu_ex, e.mu_ex_err, true, "").c_str(),
        staged_value_text(e.mu_p, e.mu_p_err, e.support_p >= kMinEndStateSupport, "no planar support")
            .c_str(),
        staged_value_text(e.mu_t, e.mu_t_err, e.support_t >= kMinEndStateSupport, "no tubular support")
            .c_str(),
        e.smallest_overlap, e.blocks_per_replica, static_cast<long long>(p.analysed_round_trips), step,
        p.thinning,
        e.converged ? "  checks so far passed" : ("  UNCONVERGED (" + unconverged_reasons(p) + ")").c_str());
    out << line;
  }
  return out.str();
}

}  // namespace memtube
