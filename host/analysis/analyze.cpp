// `memtube analyze`: the results file's points with their estimates (point_estimates.cpp,
// tube_census.cpp), then one function per table (host/analysis/tables/), then the summary.
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>

#include "host/analysis/analysis_point.hpp"
#include "memtube/analyze.hpp"
#include "memtube/results_file.hpp"

namespace memtube {

AnalyzeReport analyze_results(const std::string& results_file, const AnalyzeOptions& options) {
  if (options.staged_until > 0 && options.staged_until <= options.staged_from)
    throw std::invalid_argument("--staged-until " + std::to_string(options.staged_until) +
                                " is not after --staged-from " + std::to_string(options.staged_from));
  const RunRecord record = read_results_file(results_file);
  fs::create_directories(options.out_dir);
  const fs::path out(options.out_dir);
  const std::size_t R = record.replicas.size();
  AnalyzeReport report;
  const std::vector<Point> points = analysis_points(record, results_file, options);
  const std::map<GroupKey, TransitionGroup> groups = transition_groups(points);
  write_mu_ex_table(points, out, report);
  if (record.staged.windows > 0) {
    write_staged_tables(points, out, report);
    const StagedSpan span{options.staged_from, options.staged_until};
    write_coupling_table(record, points, span, out, report);
    write_replica_windows_table(record, span, out, report);
  }
  write_observables_table(record, points, out, report);
  write_transition_tables(points, groups, options.fit_q_max, out, report);
  write_spectrum_tables(points, options.fit_q_max, out, report);
  write_harmonic_anchor(points, options.fit_q_max, out, report);
  if (record.chain.moves_box()) write_frame_tension_table(record, points, out, report);
  write_tubes_table(points, out, report);
  write_curvature_tables(record, points, out, report);
  std::ostringstream summary;
  summary << results_file << ": " << points.size() << " points, " << R << " replicas, status "
          << record.status << "\n";
  for (const auto& [key, group] : groups) {
    const Transition& t = group.transition;
    const std::vector<int>& members = group.members;
    const auto& info = *points[members.front()].info;
    summary << "  kappa " << info.parameters.kappa << ", C0 " << info.parameters.c0 << ", eps2 "
            << info.parameters.epsilon2 << ", l " << info.parameters.link_length << ": n_P^crit "
            << (t.n_p_crit >= 0 ? std::to_string(t.n_p_crit) : std::string("none in range"))
            << (group.converged ? ""
                                : (points[members.front()].has_staged()
                                       ? " (UNCONVERGED: an MBAR overlap below 0.03 or too few blocks)"
                                       : " (UNCONVERGED: a Widom ESS below 50)"))
            << "\n";
  }
  report.summary = summary.str();
  return report;
}

}  // namespace memtube
