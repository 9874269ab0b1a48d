// tubes.csv: the tube census per point (docs/analysis.md).
#include "host/analysis/analysis_point.hpp"

namespace memtube {

void write_tubes_table(const std::vector<Point>& points, const fs::path& out, AnalyzeReport& report) {
  Csv tubes(out / "tubes.csv", {"point", "n_p", "n_tubes", "n_tubes_err", "n_vpt", "n_vpt_err", "n_ppt",
                                "n_ppt_err", "n_1", "n_1_err", "frames", "n_1_g", "n_1_ess"});
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    tubes << int(i) << p.info->protein_count << p.tubes.mean << p.tubes.error << p.vertices_per_tube.mean
          << p.vertices_per_tube.error << p.proteins_per_tube.mean << p.proteins_per_tube.error
          << p.free_fields.mean << p.free_fields.error << p.frames << p.free_fields_g << p.free_fields_ess;
  }
  tubes.commit(report);
}

}  // namespace memtube
