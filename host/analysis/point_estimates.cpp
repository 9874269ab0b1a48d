// The estimates per sweep point that `memtube analyze` tabulates: which replicas sample the
// point, the staged MBAR results, the production means, pooled Widom, the test-area tension and
// the undulation spectra with their fits (docs/analysis.md).
#include <algorithm>

#include "host/analysis/analysis_point.hpp"
#include "memtube/autocorrelation.hpp"

namespace memtube {

// The tube census of the production snapshots and the planar spectra it allows
// (tube_census.cpp).
void census_tubes(const RunRecord& record, const std::string& results_file, const AnalyzeOptions& options,
                  const std::vector<double>& q_max_values, std::vector<Point>& points);

namespace {

// The replicas of every point (only the lambda = 0 windows sample the physical ensemble of n_P
// fields) and the staged estimates of its ladders.
std::vector<Point> collect_points(const RunRecord& record, const AnalyzeOptions& options) {
  const std::size_t R = record.replicas.size();
  std::vector<Point> points(record.point_count);
  for (std::size_t r = 0; r < R; ++r) {
    const ReplicaInfo& info = record.replicas[r];
    Point& p = points.at(info.point);
    if (info.window <= 0) p.replicas.push_back(static_cast<int>(r));
    if (!p.info) p.info = &record.replicas[r];
  }
  for (StagedPoint& staged : staged_points(record, StagedSpan{options.staged_from, options.staged_until})) {
    Point& p = points[staged.point];
    if (staged.ladders.empty()) continue;
    // Before anything is moved out of `staged` (the reasons read its ladders).
    p.unconverged = unconverged_reasons(staged, ";");  // no commas inside a CSV cell
    p.ladders = std::move(staged.ladders);
    p.lambdas = std::move(staged.lambdas);
    p.exchange_acceptance = std::move(staged.exchange_acceptance);
    p.round_trips = staged.round_trips;
    p.flow = std::move(staged.flow);
    p.analysed_round_trips = staged.analysed_round_trips;
    p.ladders_crossed = staged.ladders_crossed;
    p.mu_ex_first_half = staged.mu_ex_first_half;
    p.mu_ex_second_half = staged.mu_ex_second_half;
    p.ladder_mu_ex = staged.ladder_mu_ex;
    p.forward_mu_ex = staged.forward_mu_ex;
    p.backward_mu_ex = staged.backward_mu_ex;
    p.du_dlambda_mean = staged.du_dlambda_mean;
    p.du_dlambda_err = staged.du_dlambda_err;
    p.b_correlation_steps = staged.b_correlation_steps;
    p.du_dlambda_correlation_steps = staged.du_dlambda_correlation_steps;
    p.bar_mu_ex = staged.bar_mu_ex;
    p.bar_mu_ex_err = staged.bar_mu_ex_err;
    p.ti_mu_ex = staged.ti_mu_ex;
    p.ti_mu_ex_err = staged.ti_mu_ex_err;
    p.ti_quadrature_error = staged.ti_quadrature_error;
    p.estimators_agree = staged.estimators_agree;
    p.forward_backward_settled = staged.forward_backward_settled;
    p.ladder_agreement = staged.ladder_agreement;
    p.halves_agreement = staged.halves_agreement;
    p.gaussian = staged.gaussian;
    p.staged = std::move(staged.estimate);
  }
  return points;
}

// Excess area, projected area (the box's, or the production mean with box moves) and the Widom
// chemical potentials pooled over the point's replicas and per replica.
void estimate_means(const RunRecord& record, Point& p) {
  const std::size_t R = record.replicas.size();
  const int vertices = record.chain.vertex_count;
  p.excess_area = production_mean(record, "excess_area", p.replicas);
  p.projected_area = p.info->box_x * p.info->box_y;
  if (record.chain.moves_box()) {
    double sum = 0, n = 0;
    double independent = 0;
    for (int r : p.replicas) {
      const std::vector<double> areas = record.series.production_values("projected_area", R, r);
      for (double a : areas) sum += a, n += 1;
      if (areas.size() >= 2) independent += areas.size() / statistical_inefficiency(areas);
    }
    if (n > 0) p.projected_area = sum / n;
    p.projected_area_ess = independent;
  }
  std::vector<const WidomRecord*> widom;
  for (int r : p.replicas) widom.push_back(&record.widom[r]);
  const double test_site = p.has_staged() ? staged_test_site_shift(vertices, p.info->protein_count) : 0.0;
  for (int k = 0; k < 3; ++k) {
    p.mu[k] = pool_widom(widom, static_cast<WidomKind>(k));
    p.mu[k].mu += test_site;
    for (int r : p.replicas)
      p.replica_mu[k].push_back(summarize_widom(record.widom[r], static_cast<WidomKind>(k)).mu + test_site);
  }
}

// The frame tension by the test-area method from the production samples.
void estimate_test_area_tension(const RunRecord& record, Point& p) {
  const std::size_t R = record.replicas.size();
  std::vector<std::vector<double>> plus, minus;
  for (int r : p.replicas) {
    plus.push_back(record.series.production_values("test_area_plus", R, r));
    minus.push_back(record.series.production_values("test_area_minus", R, r));
  }
  p.test_area =
      test_area_tension(plus, minus, record.chain.vertex_count, p.projected_area, record.test_area_epsilon);
}

// The q_max values of the fits against q_max: the chosen one and 0.4 ... 1.0 up to the run's.
std::vector<double> fit_q_max_values(const RunRecord& record, const AnalyzeOptions& options) {
  std::vector<double> q_max_values;
  for (double q : {0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0})
    if (q <= record.spectrum_q_max + 1e-12 && std::abs(q - options.fit_q_max) > 1e-9)
      q_max_values.push_back(q);
  q_max_values.push_back(options.fit_q_max);
  std::sort(q_max_values.begin(), q_max_values.end());
  return q_max_values;
}

// The point's spectrum on its mean box, binned, and the tension fits against q_max.
void fit_spectrum(const RunRecord& record, const AnalyzeOptions& options,
                  const std::vector<double>& q_max_values, Point& p) {
  std::vector<SpectrumAccumulator> spectra;
  for (int r : p.replicas)
    if (r < static_cast<int>(record.spectrum.size()))
      spectra.push_back(spectrum_at_mean_box(record.spectrum[r], p.projected_area));
  if (spectra.empty() || spectra.front().q.empty()) return;
  p.spectrum = bin_spectrum(spectra, options.spectrum_bin_width, record.spectrum_q_max);
  const double area = p.info->box_x * p.info->box_y;
  p.fits = fits_against_q_max(p.spectrum, area, q_max_values);
  if (record.chain.moves_box() && !(p.projected_area_ess >= kMinBoxAreaSamples))
    for (TensionFit& f : p.fits) {
      f.ok = false;
      f.flag += std::string(f.flag.empty() ? "" : "; ") + "A_p ESS < 50";
    }
}

}  // namespace

std::vector<Point> analysis_points(const RunRecord& record, const std::string& results_file,
                                   const AnalyzeOptions& options) {
  std::vector<Point> points = collect_points(record, options);
  const std::vector<double> q_max_values = fit_q_max_values(record, options);
  for (Point& p : points) {
    estimate_means(record, p);
    if (record.test_area_epsilon > 0) estimate_test_area_tension(record, p);
    fit_spectrum(record, options, q_max_values, p);
  }
  census_tubes(record, results_file, options, q_max_values, points);
  return points;
}

}  // namespace memtube
