// staged.csv, staged_windows.csv, staged_overlap.csv, staged_ladders.csv and
// staged_convergence.csv: the staged-insertion estimates per point and per window (docs/analysis.md).
#include <algorithm>
#include "host/analysis/analysis_point.hpp"
#include "memtube/thermodynamic_integration.hpp"

namespace memtube {

void write_staged_tables(const std::vector<Point>& points, const fs::path& out, AnalyzeReport& report) {
  Csv csv(out / "staged.csv", point_columns({"windows",
                                             "ladders",
                                             "mu_ex",
                                             "mu_ex_err",
                                             "mu_p",
                                             "mu_p_err",
                                             "mu_t",
                                             "mu_t_err",
                                             "exclusion",
                                             "smallest_overlap",
                                             "converged",
                                             "block_length",
                                             "blocks_per_replica",
                                             "samples",
                                             "round_trips",
                                             "min_exchange_acceptance",
                                             "widom_mu_ex",
                                             "widom_mu_ex_err",
                                             "widom_ess",
                                             "mu_ex_first_half",
                                             "mu_ex_second_half",
                                             "support_p",
                                             "support_t",
                                             "converged_p",
                                             "converged_t",
                                             "analysed_round_trips",
                                             "ladders_crossed",
                                             "flow_step_from",
                                             "flow_step_to",
                                             "flow_largest_fall",
                                             "ladder_mu_ex_sem",
                                             "ladders_agree",
                                             "halves_agree",
                                             "unconverged_reasons",
                                             "ti_mu_ex",
                                             "ti_mu_ex_err",
                                             "bar_mu_ex",
                                             "bar_mu_ex_err",
                                             "ti_quadrature_error",
                                             "estimators_agree",
                                             "forward_backward_settled"}));
  Csv ladder_values(out / "staged_ladders.csv", {"point", "ladder", "mu_ex"});
  Csv windows(out / "staged_windows.csv",
              {"point", "window", "lambda", "free_energy", "overlap_next", "exchange_acceptance_next",
               "up_fraction", "labelled_visits", "du_dlambda_mean", "du_dlambda_err", "b_correlation_steps",
               "du_dlambda_correlation_steps"});
  Csv convergence(out / "staged_convergence.csv", {"point", "fraction", "forward_mu_ex", "backward_mu_ex"});
  Csv overlaps(out / "staged_overlap.csv", {"point", "i", "j", "overlap"});
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    if (!p.has_staged()) continue;
    const StagedEstimate& e = p.staged;
    const double min_acceptance =
        *std::min_element(p.exchange_acceptance.begin(), p.exchange_acceptance.end());
    put_point(csv, i, p) << int(p.lambdas.size()) << int(p.ladders.size()) << e.mu_ex << e.mu_ex_err << e.mu_p
                         << e.mu_p_err << e.mu_t << e.mu_t_err << e.exclusion << e.smallest_overlap
                         << int(e.converged) << e.block_length << e.blocks_per_replica << e.samples
                         << static_cast<double>(p.round_trips) << min_acceptance
                         << (p.mu[0].insertions > 0 ? p.mu[0].mu : std::nan("")) << p.mu[0].error()
                         << p.mu[0].effective_sample_size << p.mu_ex_first_half << p.mu_ex_second_half
                         << e.support_p << e.support_t << int(e.converged_p) << int(e.converged_t)
                         << static_cast<double>(p.analysed_round_trips) << int(p.ladders_crossed)
                         << (p.flow.step_from >= 0 ? double(p.flow.step_from) : std::nan(""))
                         << (p.flow.step_to >= 0 ? double(p.flow.step_to) : std::nan(""))
                         << p.flow.largest_fall << p.ladder_agreement.standard_error
                         << int(p.ladder_agreement.agree) << int(p.halves_agreement.agree) << p.unconverged;
    csv << p.ti_mu_ex << p.ti_mu_ex_err << p.bar_mu_ex << p.bar_mu_ex_err << p.ti_quadrature_error
        << int(p.estimators_agree) << int(p.forward_backward_settled);
    for (std::size_t f = 0; f < p.forward_mu_ex.size(); ++f)
      convergence << int(i) << double(f + 1) / 10 << p.forward_mu_ex[f] << p.backward_mu_ex[f];
    for (std::size_t l = 0; l < p.ladder_mu_ex.size(); ++l)
      ladder_values << int(i) << p.ladders[l] << p.ladder_mu_ex[l];
    const int K = static_cast<int>(p.lambdas.size());
    for (int k = 0; k < K; ++k) {
      const bool last = k + 1 == K;
      windows << int(i) << k << p.lambdas[k]
              << (e.free_energies.size() == K ? e.free_energies(k) : std::nan(""))
              << (!last && e.overlap.rows() == K ? e.overlap(k, k + 1) : std::nan(""))
              << (!last ? p.exchange_acceptance[k] : std::nan(""))
              << (k < int(p.flow.up_fraction.size()) ? p.flow.up_fraction[k] : std::nan(""))
              << (k < int(p.flow.labelled.size()) ? static_cast<double>(p.flow.labelled[k]) : std::nan(""))
              << (k < int(p.du_dlambda_mean.size()) ? p.du_dlambda_mean[k] : std::nan(""))
              << (k < int(p.du_dlambda_err.size()) ? p.du_dlambda_err[k] : std::nan(""))
              << (k < int(p.b_correlation_steps.size()) ? p.b_correlation_steps[k] : std::nan(""))
              << (k < int(p.du_dlambda_correlation_steps.size()) ? p.du_dlambda_correlation_steps[k]
                                                                 : std::nan(""));
    }
    if (e.overlap.rows() == K)
      for (int a = 0; a < K; ++a)
        for (int b = 0; b < K; ++b) overlaps << int(i) << a << b << e.overlap(a, b);
  }
  csv.commit(report);
  windows.commit(report);
  overlaps.commit(report);
  ladder_values.commit(report);
  convergence.commit(report);
}

}  // namespace memtube
