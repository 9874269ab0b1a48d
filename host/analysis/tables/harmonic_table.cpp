// harmonic.csv: the weak-field anchor of every n_P = 0 point.
#include "host/analysis/analysis_point.hpp"
#include "memtube/harmonic_insertion.hpp"

namespace memtube {

// The harmonic anchor of each n_P = 0 point (harmonic_insertion.hpp; docs/method.md section 5):
// the Monge prediction of mu_ex at zero tension, at the test-area tension and at the spectrum's
// sigma, the lowest mode's amplitude against the tensionless one (a buckled frame's lowest mode
// is far larger), and for staged points the measured var_0(b), the Gaussian estimate and MBAR.
void write_harmonic_anchor(const std::vector<Point>& points, double fit_q_max, const fs::path& out,
                           AnalyzeReport& report) {
  Csv csv(out / "harmonic.csv", {"point",
                                 "n_p",
                                 "kappa",
                                 "c0",
                                 "epsilon2",
                                 "link_length",
                                 "projected_area",
                                 "excess_area",
                                 "harmonic_mu_ex_tensionless",
                                 "test_area_gamma",
                                 "test_area_gamma_err",
                                 "harmonic_mu_ex_gamma",
                                 "spectrum_sigma",
                                 "spectrum_sigma_err",
                                 "harmonic_mu_ex_sigma",
                                 "lowest_q",
                                 "lowest_hq2",
                                 "lowest_hq2_err",
                                 "lowest_hq2_tensionless",
                                 "staged_mu_ex",
                                 "staged_mu_ex_err",
                                 "mean0_a",
                                 "mean0_b",
                                 "var0_b",
                                 "gaussian_mu_ex",
                                 "gaussian_mu_ex_err",
                                 "samples0"});
  const double nan = std::nan("");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    if (!p.info || p.info->protein_count != 0) continue;  // the anchor is for one field alone
    const MembraneParameters& m = p.info->parameters;
    HarmonicInsertionInput in;
    in.kappa = m.kappa;
    in.c0 = m.c0;
    in.epsilon2 = m.epsilon2;
    // The mean box (at constant frame tension the starting box scaled to <A_p>; else the box).
    const double stretch = std::sqrt(p.projected_area / (p.info->box_x * p.info->box_y));
    in.box_x = p.info->box_x * stretch;
    in.box_y = p.info->box_y * stretch;
    in.q_lattice =
        2 * std::acos(-1.0) / (std::sqrt(3.0) * m.link_length * stretch);  // the zone's inner radius
    auto anchor = [&](double sigma) {
      if (!std::isfinite(sigma)) return nan;
      in.sigma = sigma;
      return harmonic_insertion(in).mu_ex;
    };
    const TensionFit* fit = find_fit(p.fits, "exact", fit_q_max);
    const double sigma = fit && fit->ok ? fit->sigma : nan, sigma_err = fit && fit->ok ? fit->sigma_err : nan;
    const double area = p.projected_area;
    const SpectrumBin* lowest = p.spectrum.empty() ? nullptr : &p.spectrum.front();
    const double q = lowest ? lowest->q : nan;
    csv << int(i) << p.info->protein_count << m.kappa << m.c0 << m.epsilon2 << m.link_length << area
        << p.excess_area.mean << anchor(0.0) << p.test_area.gamma << p.test_area.gamma_err
        << anchor(p.test_area.gamma) << sigma << sigma_err << anchor(sigma) << q
        << (lowest ? lowest->hh : nan) << (lowest ? lowest->hh_err : nan)
        << 1 / (area * m.kappa * q * q * q * q) << (p.has_staged() ? p.staged.mu_ex : nan)
        << (p.has_staged() ? p.staged.mu_ex_err : nan) << p.gaussian.mean_a << p.gaussian.mean_b
        << p.gaussian.variance_b << p.gaussian.mu_ex << p.gaussian.mu_ex_err
        << static_cast<int>(p.gaussian.samples);
  }
  csv.commit(report);
}

}  // namespace memtube
