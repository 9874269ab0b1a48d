// frame_tension.csv (runs with box moves).
#include "host/analysis/analysis_point.hpp"
#include "memtube/autocorrelation.hpp"
#include "memtube/move_counters.hpp"

namespace memtube {

// Constant frame tension (runs with box moves): per point the tension the frame pulls with,
// the projected area it holds (mean, error, statistical inefficiency of A_p) and the test-area
// tension measured in the same samples, which in equilibrium must agree with tau (the average
// of dF/dA_p over the constant-tension ensemble is tau); box acceptance over the run.
void write_frame_tension_table(const RunRecord& record, const std::vector<Point>& points, const fs::path& out,
                               AnalyzeReport& report) {
  const std::size_t R = record.replicas.size(), C = record.move_counter_names.size();
  Csv csv(out / "frame_tension.csv",
          {"point", "n_p", "frame_tension", "projected_area", "projected_area_err", "projected_area_g",
           "excess_area", "test_area_gamma", "test_area_gamma_err", "test_area_zero_weight_plus",
           "test_area_zero_weight_minus", "box_acceptance", "box_floor_rejects", "replicas",
           "projected_area_ess"});
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    double g = 0, attempts = 0, accepts = 0, floor_rejects = 0;
    for (int r : p.replicas) {
      g += statistical_inefficiency(record.series.production_values("projected_area", R, r)) /
           p.replicas.size();
      const std::int64_t* counts = record.chain.move_counts.data() + r * C;
      attempts += box_attempts < C ? counts[box_attempts] : 0;
      accepts += box_accepts < C ? counts[box_accepts] : 0;
      floor_rejects += box_floor_rejects < C ? counts[box_floor_rejects] : 0;
    }
    const Estimate area = production_mean(record, "projected_area", p.replicas);
    csv << int(i) << p.info->protein_count << p.info->parameters.frame_tension << area.mean << area.error << g
        << p.excess_area.mean << p.test_area.gamma << p.test_area.gamma_err << p.test_area.zero_weight_plus
        << p.test_area.zero_weight_minus << (attempts > 0 ? accepts / attempts : std::nan(""))
        << static_cast<int>(floor_rejects) << int(p.replicas.size()) << p.projected_area_ess;
  }
  csv.commit(report);
}

}  // namespace memtube
