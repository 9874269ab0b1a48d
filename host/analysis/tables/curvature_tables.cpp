// curvature_hist.csv and curvature_modes.csv: P(H) per point and its modes (docs/analysis.md).
#include "host/analysis/analysis_point.hpp"
#include "memtube/curvature_histogram.hpp"
#include "memtube/curvature_modes.hpp"

namespace memtube {

void write_curvature_tables(const RunRecord& record, const std::vector<Point>& points, const fs::path& out,
                            AnalyzeReport& report) {
  Csv hist(out / "curvature_hist.csv", {"point", "h_low", "h_high", "density"});
  Csv modes(out / "curvature_modes.csv", {"point", "n_p", "bimodal", "main_mode", "second_mode", "cut"});
  const int bins = record.curvature_bins;
  const double width = (record.curvature_max - record.curvature_min) / bins;
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::vector<double> counts(bins, 0.0), edges;
    double outside = 0;
    for (int r : points[i].replicas) {
      for (int b = 0; b < bins; ++b) counts[b] += record.curvature_counts[r * bins + b];
      outside += record.curvature_outside[2 * r] + record.curvature_outside[2 * r + 1];
    }
    const std::vector<double> density = curvature_density(counts, outside, width);
    for (int b = 0; b <= bins; ++b) edges.push_back(record.curvature_min + b * width);
    for (int b = 0; b < bins; ++b) hist << int(i) << edges[b] << edges[b + 1] << density[b];
    const CurvatureModes m = find_curvature_modes(edges, density);
    modes << int(i) << points[i].info->protein_count << int(m.bimodal) << m.main_mode
          << (m.bimodal ? m.second_mode : std::nan("")) << (m.bimodal ? m.cut : std::nan(""));
  }
  hist.commit(report);
  modes.commit(report);
}

}  // namespace memtube
