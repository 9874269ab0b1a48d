// spectrum.csv and tension.csv: the binned undulation spectra (whole and planar) and every
// tension fit beside the test-area tension (docs/analysis.md).
#include "host/analysis/analysis_point.hpp"

namespace memtube {

void write_spectrum_tables(const std::vector<Point>& points, double fit_q_max, const fs::path& out,
                           AnalyzeReport& report) {
  Csv spectrum(out / "spectrum.csv",
               {"point", "q", "hq2", "hq2_err", "h_h0q", "h0q2", "modes", "replicas", "source"});
  Csv tension(out / "tension.csv",
              {"point", "kappa_fit", "kappa_err", "sigma_fit", "sigma_err", "method", "q_max", "bins",
               "reduced_chi2", "ok", "flag", "selected", "gamma", "gamma_err", "gamma_energy",
               "gamma_energy_err", "gamma_contact", "gamma_contact_err", "test_area_zero_weight"});
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (const auto& b : points[i].spectrum)
      spectrum << int(i) << b.q << b.hh << b.hh_err << b.h_h0 << b.h0h0 << b.modes << b.replicas
               << std::string("run");
    for (const auto& b : points[i].planar_spectrum)
      spectrum << int(i) << b.q << b.hh << b.hh_err << b.h_h0 << b.h0h0 << b.modes << b.replicas
               << std::string("planar_snapshots");
    for (const auto* fits : {&points[i].fits, &points[i].planar_fits})
      for (const TensionFit& f : *fits)
        tension << int(i) << f.kappa << f.kappa_err << f.sigma << f.sigma_err << f.method << f.q_max << f.bins
                << f.reduced_chi2 << int(f.ok) << f.flag << int(std::abs(f.q_max - fit_q_max) < 1e-9)
                << points[i].test_area.gamma << points[i].test_area.gamma_err << points[i].test_area.energy
                << points[i].test_area.energy_err << points[i].test_area.contact
                << points[i].test_area.contact_err << points[i].test_area.zero_weight_minus;
  }
  spectrum.commit(report);
  tension.commit(report);
}

}  // namespace memtube
