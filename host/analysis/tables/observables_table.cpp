// observables.csv: production means of the tabulated series observables per point, with the
// correlation of energy and excess area and the detected equilibration (docs/analysis.md).
#include <algorithm>
#include "host/analysis/analysis_point.hpp"
#include "memtube/autocorrelation.hpp"
#include "memtube/series_observables.hpp"

namespace memtube {

void write_observables_table(const RunRecord& record, const std::vector<Point>& points, const fs::path& out,
                             AnalyzeReport& report) {
  const std::size_t R = record.replicas.size();
  // Production means of the time series per replica, then over replicas.
  // One mean (and error) per tabulated series observable, in the table's order.
  std::vector<std::string> header{"point", "n_p"};
  std::vector<const SeriesObservable*> tabulated;
  for (const SeriesObservable& o : series_observables()) {
    if (o.tabulated == Tabulated::no || !records(o, record.test_area_epsilon, record.format_version))
      continue;
    tabulated.push_back(&o);
    header.push_back(o.name);
    if (o.tabulated == Tabulated::mean_and_error) header.push_back(std::string(o.name) + "_err");
  }
  for (const char* column : {"replicas", "energy_g", "energy_ess", "excess_area_g", "excess_area_ess",
                             "equilibration_detected_step", "equilibration_fixed_step"})
    header.push_back(column);
  Csv csv(out / "observables.csv", header);
  // The correlation columns: energy and excess area.
  const char* const names[] = {"energy", "excess_area"};
  const std::vector<const std::vector<Real>*> columns{&record.series.column(names[0]),
                                                      &record.series.column(names[1])};
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    csv << int(i) << p.info->protein_count;
    for (const SeriesObservable* o : tabulated) {
      const Estimate e = production_mean(record, o->name, p.replicas);
      csv << e.mean;
      if (o->tabulated == Tabulated::mean_and_error) csv << e.error;
    }
    csv << int(p.replicas.size());
    // Correlation of the production samples (mean g over replicas, effective samples summed)
    // and the equilibrated start detected on each replica's whole energy series (the latest).
    std::int64_t detected = 0;
    for (int c = 0; c < 2; ++c) {
      double g_sum = 0, effective = 0;
      for (int r : p.replicas) {
        std::vector<double> whole;
        for (std::size_t s = 0; s < record.series.samples(); ++s) whole.push_back((*columns[c])[s * R + r]);
        const std::vector<double> production = record.series.production_values(names[c], R, r);
        const double g = statistical_inefficiency(production);
        g_sum += g;
        effective += production.size() / g;
        if (c == 0 && whole.size() >= 3) {
          const Equilibration e = detect_equilibration(whole, std::max<std::size_t>(1, whole.size() / 200));
          detected = std::max(detected, record.series.step[e.start]);
        }
      }
      csv << g_sum / p.replicas.size() << effective;
    }
    csv << static_cast<double>(detected) << static_cast<double>(record.equilibration_steps);
  }
  csv.commit(report);
}

}  // namespace memtube
