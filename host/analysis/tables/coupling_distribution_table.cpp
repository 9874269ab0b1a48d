// staged_b.csv: the distribution of b, the test field's coupling to the curvature under it, in
// each window of each staged point (production samples pooled over the point's ladders). At
// strong fields a window whose ladders hold two shapes of the membrane shows two peaks here.
#include <algorithm>
#include <cmath>

#include "host/analysis/analysis_point.hpp"

namespace memtube {

std::vector<CouplingDistribution> coupling_distributions(const RunRecord& record, int point, StagedSpan span,
                                                         int bins) {
  const StagedRecord& s = record.staged;
  const std::size_t R = record.replicas.size();
  const int K = s.windows;
  std::vector<std::vector<double>> per_window(std::max(K, 0));
  for (std::size_t i = 0; i < s.samples(); ++i) {
    if (!span.holds(s.step[i], record.equilibration_steps)) continue;
    for (std::size_t r = 0; r < R; ++r) {
      if (record.replicas[r].point != point) continue;
      // The window the replica held at the sample, not its row's starting window.
      const int w = s.window[i * R + r];
      if (w >= 0 && w < K) per_window[w].push_back(s.b[i * R + r]);
    }
  }
  double low = INFINITY, high = -INFINITY;
  for (const auto& values : per_window)
    for (double b : values) low = std::min(low, b), high = std::max(high, b);
  std::vector<CouplingDistribution> out;
  if (!(high > low) || bins < 1) return out;
  const double width = (high - low) / bins;
  for (int k = 0; k < K; ++k) {
    CouplingDistribution d;
    d.window = k;
    d.lambda = std::nan("");
    for (std::size_t r = 0; r < R && std::isnan(d.lambda); ++r)  // the point's ladders share them
      if (record.replicas[r].point == point && record.replicas[r].ladder >= 0)
        d.lambda = s.lambdas.at(static_cast<std::size_t>(record.replicas[r].ladder) * K + k);
    for (int e = 0; e <= bins; ++e) d.edges.push_back(low + e * width);
    d.density.assign(bins, 0.0);
    const std::vector<double>& values = per_window[k];
    d.samples = static_cast<std::int64_t>(values.size());
    double sum = 0, squares = 0;
    for (double b : values) {
      const int bin = std::min(bins - 1, static_cast<int>((b - low) / width));
      d.density[bin] += 1.0 / (values.size() * width);
      sum += b;
    }
    d.mean = values.empty() ? std::nan("") : sum / values.size();
    for (double b : values) squares += (b - d.mean) * (b - d.mean);
    d.sd = values.size() > 1 ? std::sqrt(squares / (values.size() - 1)) : std::nan("");
    if (!values.empty()) d.modes = find_curvature_modes(d.edges, d.density);
    out.push_back(std::move(d));
  }
  return out;
}

void write_coupling_table(const RunRecord& record, const std::vector<Point>& points, StagedSpan span,
                          const fs::path& out, AnalyzeReport& report) {
  Csv csv(out / "staged_b.csv", {"point", "window", "lambda", "b_low", "b_high", "density", "window_samples",
                                 "window_mean_b", "window_sd_b", "window_bimodal"});
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].has_staged()) continue;
    for (const CouplingDistribution& d : coupling_distributions(record, static_cast<int>(i), span, 40))
      for (std::size_t bin = 0; bin < d.density.size(); ++bin)
        csv << int(i) << d.window << d.lambda << d.edges[bin] << d.edges[bin + 1] << d.density[bin]
            << static_cast<double>(d.samples) << d.mean << d.sd << int(d.modes.bimodal);
  }
  csv.commit(report);
}

}  // namespace memtube
