#include "host/analysis/analysis_point.hpp"

namespace memtube {

double block_error(const std::vector<double>& series) {
  constexpr int blocks = 5;
  if (series.size() < 2 * blocks) return std::nan("");
  const std::size_t length = series.size() / blocks;
  std::vector<double> means;
  for (int b = 0; b < blocks; ++b) {
    double s = 0;
    for (std::size_t i = b * length; i < (b + 1) * length; ++i) s += series[i];
    means.push_back(s / length);
  }
  double m = 0;
  for (double v : means) m += v / blocks;
  double q = 0;
  for (double v : means) q += (v - m) * (v - m);
  return std::sqrt(q / (blocks - 1) / blocks);
}

Estimate production_mean(const RunRecord& record, const std::string& name, const std::vector<int>& replicas) {
  std::vector<double> means, single;
  for (int r : replicas) {
    const std::vector<double> values = record.series.production_values(name, record.replicas.size(), r);
    means.push_back(mean_or_nan(values));
    if (replicas.size() == 1) single = values;
  }
  return over_replicas(means, block_error(single));
}

std::vector<std::string> point_columns(std::vector<std::string> rest) {
  std::vector<std::string> columns{"point", "kappa", "c0", "epsilon2", "link_length", "excess_area", "n_p"};
  columns.insert(columns.end(), rest.begin(), rest.end());
  return columns;
}

Csv& put_point(Csv& csv, std::size_t i, const Point& p) {
  const MembraneParameters& m = p.info->parameters;
  return csv << int(i) << m.kappa << m.c0 << m.epsilon2 << m.link_length << p.excess_area.mean
             << p.info->protein_count;
}

const TensionFit* find_fit(const std::vector<TensionFit>& fits, const std::string& method, double q_max) {
  for (const TensionFit& f : fits)
    if (f.method == method && std::abs(f.q_max - q_max) < 1e-9) return &f;
  return nullptr;
}

const TensionFit* planar_tension(const Point& p, double q_max) {
  if (!p.planar_fits.empty()) return find_fit(p.planar_fits, "exact_planar", q_max);
  return find_fit(p.fits, "exact", q_max);
}

namespace {

// n_P^crit (or its absence) rests on mu_ex, mu_p and mu_t of every point up to it: converged only
// if each of those that is finite has converged.
bool transition_converged(const std::vector<Point>& points, const std::vector<int>& members,
                          const Transition& t) {
  for (int i : members) {
    if (t.n_p_crit >= 0 && points[i].info->protein_count > t.n_p_crit) continue;
    if (!points[i].chemical_potentials_converged()) return false;
  }
  return true;
}

GroupKey group_of(const ReplicaInfo& r) {
  return {r.parameters.kappa,    r.parameters.sigma_bare,  r.parameters.c0,
          r.parameters.epsilon2, r.parameters.link_length, r.excess_area_target};
}

}  // namespace

std::map<GroupKey, TransitionGroup> transition_groups(const std::vector<Point>& points) {
  std::map<GroupKey, TransitionGroup> groups;
  for (std::size_t i = 0; i < points.size(); ++i)
    groups[group_of(*points[i].info)].members.push_back(static_cast<int>(i));
  for (auto& [key, group] : groups) {
    std::vector<ChemicalPotentialPoint> curve;
    for (int i : group.members) curve.push_back(points[i].chemical_potentials());
    group.transition = find_transition(curve);
    group.converged = transition_converged(points, group.members, group.transition);
  }
  return groups;
}

}  // namespace memtube
