#include "memtube/results_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "memtube/autocorrelation.hpp"
#include "memtube/results_file.hpp"
#include "memtube/series_observables.hpp"
#include "memtube/widom.hpp"

namespace memtube {

std::string describe_results_file(const std::string& path) {
  return describe_results_file(read_results_file(path), path);
}

std::string describe_results_file(const RunRecord& r, const std::string& path) {
  std::ostringstream out;
  out << path << ": memtube results (format " << r.format_version << "), written by " << r.code_version
      << "\n"
      << "  config: " << printable(r.config_name) << ", seed " << r.seed
      << (r.mpi_ranks > 1 ? ", last written by " + std::to_string(r.mpi_ranks) + " MPI ranks" : std::string())
      << "\n"
      << "  status: " << printable(r.status) << (r.message.empty() ? "" : " (" + printable(r.message) + ")")
      << "\n"
      << "  progress: step " << r.chain.step << " of " << r.total_steps << " (equilibration "
      << r.equilibration_steps << ")\n"
      << "  " << r.point_count << " sweep points x replicas = " << r.replicas.size() << " replicas of "
      << r.chain.vertex_count << " vertices\n"
      << "  series: " << r.series.samples() << " samples; Widom: " << r.widom_samples
      << " samples; snapshots: " << r.snapshot_steps.size() << "\n";
  // Where each replica's energy series looks equilibrated (pymbar's criterion), against the
  // fixed start of production.
  std::int64_t detected = 0;
  double g_max = 1;
  const std::size_t R = r.replicas.size();
  for (std::size_t k = 0; k < R && r.series.samples() >= 3; ++k) {
    std::vector<double> energy;
    for (std::size_t s = 0; s < r.series.samples(); ++s)
      energy.push_back(r.series.column("energy")[s * R + k]);
    const std::vector<double> production = r.series.production_values("energy", R, k);
    detected = std::max(
        detected,
        r.series.step[detect_equilibration(energy, std::max<std::size_t>(1, energy.size() / 200)).start]);
    g_max = std::max(g_max, statistical_inefficiency(production));
  }
  if (r.series.samples() >= 3)
    out << "  energy: production starts at step " << r.equilibration_steps << "; equilibrated from step "
        << detected << " (detected, latest replica"
        << (detected > r.equilibration_steps ? ": LATER than the production start" : "")
        << "); statistical inefficiency up to " << g_max << " samples\n";
  // At constant frame tension the point is given by tau (the link length is the start's) and the
  // frame's area is measured: tau and <A_p> take the l column's place.
  const bool by_tension = r.chain.moves_box();
  out << (by_tension ? "  point  kappa   c0     eps2   tau     <A_p>      n_p   A/A_p          mu_ex "
                     : "  point  kappa   c0     eps2   l      n_p   A/A_p          mu_ex ")
      << "(pooled over replicas +- their std; ESS < 50: unconverged)\n";
  for (int p = 0; p < r.point_count; ++p) {
    std::vector<double> areas, projected;
    const ReplicaInfo* first = nullptr;
    std::vector<const WidomRecord*> widom;
    for (std::size_t k = 0; k < r.replicas.size(); ++k) {
      // Staged runs: only the lambda = 0 windows sample the n_P-field ensemble.
      if (r.replicas[k].point != p || r.replicas[k].window > 0) continue;
      if (!first) first = &r.replicas[k];
      widom.push_back(&r.widom[k]);
      const std::vector<double> values = r.series.production_values("excess_area", r.replicas.size(), k);
      if (!values.empty()) areas.push_back(mean_or_nan(values));
      if (by_tension) {
        const std::vector<double> frame = r.series.production_values("projected_area", r.replicas.size(), k);
        if (!frame.empty()) projected.push_back(mean_or_nan(frame));
      }
    }
    if (!first) continue;
    char line[256];
    const std::string excess = areas.empty() ? "-" : std::to_string(mean_or_nan(areas)).substr(0, 6);
    if (by_tension)
      std::snprintf(line, sizeof line, "  %5d  %5.1f  %5.2f  %5.2f  %6.3f  %9.2f  %4d  %-13s  ", p,
                    first->parameters.kappa, first->parameters.c0, first->parameters.epsilon2,
                    first->parameters.frame_tension,
                    projected.empty() ? std::nan("") : mean_or_nan(projected), first->protein_count,
                    excess.c_str());
    else
      std::snprintf(line, sizeof line, "  %5d  %5.1f  %5.2f  %5.2f  %5.3f  %4d  %-13s  ", p,
                    first->parameters.kappa, first->parameters.c0, first->parameters.epsilon2,
                    first->parameters.link_length, first->protein_count, excess.c_str());
    out << line;
    PooledWidom mu = pool_widom(widom, WidomKind::overall);
    if (r.staged.windows > 0) mu.mu += staged_test_site_shift(r.chain.vertex_count, first->protein_count);
    if (mu.insertions == 0 || !std::isfinite(mu.mu)) {
      out << "-\n";
    } else {
      out << mu.mu;
      if (std::isfinite(mu.error())) out << " +- " << mu.error();
      out << "  (ESS " << std::round(mu.effective_sample_size) << (mu.converged ? ")" : ", UNCONVERGED)")
          << "\n";
    }
  }
  return out.str();
}

}  // namespace memtube
