// mu_ex.csv: plain Widom chemical potentials per point, pooled over replicas (docs/analysis.md).
#include "host/analysis/analysis_point.hpp"

namespace memtube {

void write_mu_ex_table(const std::vector<Point>& points, const fs::path& out, AnalyzeReport& report) {
  Csv csv(out / "mu_ex.csv",
          point_columns({"mu_ex",         "mu_ex_err",       "mu_p",         "mu_p_err",    "mu_t",
                         "mu_t_err",      "excess_area_err", "ess_ex",       "ess_p",       "ess_t",
                         "replicas",      "projected_area",  "replicas_p",   "replicas_t",  "mu_ex_boot_err",
                         "mu_p_boot_err", "mu_t_boot_err",   "converged_ex", "converged_p", "converged_t"}));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    put_point(csv, i, p) << p.mu[0].mu << p.mu[0].error() << p.mu[1].mu << p.mu[1].error() << p.mu[2].mu
                         << p.mu[2].error() << p.excess_area.error << p.mu[0].effective_sample_size
                         << p.mu[1].effective_sample_size << p.mu[2].effective_sample_size
                         << int(p.replicas.size()) << p.projected_area << p.mu[1].replicas
                         << p.mu[2].replicas;
    for (const PooledWidom& m : p.mu) csv << m.bootstrap_error;
    for (const PooledWidom& m : p.mu) csv << int(m.converged);
  }
  csv.commit(report);
}

}  // namespace memtube
