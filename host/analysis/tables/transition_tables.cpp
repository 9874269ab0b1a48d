// transition.csv and micelle.csv: per group of points that differ only in n_P, the tubulation
// transition (n_P^crit, mu_max, the jump of mu_p - mu_t, sigma*) and the micelle fit
// (docs/analysis.md).
#include <algorithm>

#include "host/analysis/analysis_point.hpp"

namespace memtube {

namespace {

// n_P^crit of each replica index alone (the k-th replica of every point), space-separated.
std::string per_replica_transitions(const std::vector<Point>& points, const std::vector<int>& members) {
  std::size_t most = 0;
  for (int i : members) most = std::max(most, points[i].replicas.size());
  std::string per_replica_crit;
  for (std::size_t k = 0; k < most; ++k) {
    std::vector<ChemicalPotentialPoint> own;
    for (int i : members) {
      const Point& p = points[i];
      if (k >= p.replicas.size()) continue;
      own.push_back(
          {p.info->protein_count, p.replica_mu[0][k], 0, p.replica_mu[1][k], 0, p.replica_mu[2][k], 0});
    }
    if (k > 0) per_replica_crit += ' ';
    per_replica_crit += std::to_string(find_transition(own).n_p_crit);
  }
  return per_replica_crit;
}

}  // namespace

void write_transition_tables(const std::vector<Point>& points,
                             const std::map<GroupKey, TransitionGroup>& groups, double fit_q_max,
                             const fs::path& out, AnalyzeReport& report) {
  Csv transition(out / "transition.csv", {"kappa",
                                          "c0",
                                          "epsilon2",
                                          "excess_area",
                                          "n_p_crit",
                                          "n_p_crit_resolution",
                                          "n_p_crit_replicas",
                                          "mu_max",
                                          "mu_max_err",
                                          "dmu_pt_after",
                                          "dmu_pt_after_sd",
                                          "dmu_pt_after_points",
                                          "dmu_pt_at_crit",
                                          "dmu_pt_at_crit_err",
                                          "n_p_drop",
                                          "sigma_star",
                                          "sigma_star_err",
                                          "link_length",
                                          "points",
                                          "converged"});
  Csv micelle(out / "micelle.csv", {"kappa", "c0", "epsilon2", "excess_area", "m", "m_err", "zeta",
                                    "zeta_err", "n_p_star", "n_p_star_err", "rms", "points"});
  for (const auto& [key, group] : groups) {
    const std::vector<int>& members = group.members;
    const Transition& t = group.transition;
    const std::string per_replica_crit = per_replica_transitions(points, members);
    const Point& first = points[members.front()];
    // The group's excess area: the target when the config gave one, else the measured A/A_p
    // at its smallest n_P.
    int lowest = members.front();
    for (int i : members)
      if (points[i].info->protein_count < points[lowest].info->protein_count) lowest = i;
    const double area =
        first.info->excess_area_target > 0 ? first.info->excess_area_target : points[lowest].excess_area.mean;
    double sigma_star = std::nan(""), sigma_star_err = std::nan("");
    for (int i : members)
      if (points[i].info->protein_count == t.n_p_crit) {
        const TensionFit* f = planar_tension(points[i], fit_q_max);
        if (f && f->ok) {
          sigma_star = f->sigma;
          sigma_star_err = f->sigma_err;
        }
      }
    transition << first.info->parameters.kappa << first.info->parameters.c0 << first.info->parameters.epsilon2
               << area << t.n_p_crit << t.n_p_crit_resolution << per_replica_crit << t.mu_max << t.mu_max_err
               << t.dmu_pt_after << t.dmu_pt_after_sd << t.dmu_pt_after_points << t.dmu_pt_at_crit
               << t.dmu_pt_at_crit_err << t.n_p_drop << sigma_star << sigma_star_err
               << first.info->parameters.link_length << int(members.size()) << int(group.converged);
    std::vector<double> n_p, n_1, n_ppt;
    for (int i : members) {
      if (points[i].frames == 0) continue;
      n_p.push_back(points[i].info->protein_count);
      n_1.push_back(points[i].free_fields.mean);
      n_ppt.push_back(points[i].proteins_per_tube.mean);
    }
    const MicelleFit fit = fit_micelle_model(n_p, n_1, n_ppt);
    micelle << first.info->parameters.kappa << first.info->parameters.c0 << first.info->parameters.epsilon2
            << area << (fit.converged ? fit.m : std::nan("")) << fit.m_err
            << (fit.converged ? fit.zeta : std::nan("")) << fit.zeta_err
            << (fit.converged ? fit.n_star : std::nan("")) << fit.n_star_err << fit.rms << int(n_p.size());
  }
  transition.commit(report);
  micelle.commit(report);
}

}  // namespace memtube
