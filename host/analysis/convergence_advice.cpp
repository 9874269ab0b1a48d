#include "memtube/convergence_advice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "memtube/results_file.hpp"
#include "memtube/staged_results.hpp"

namespace memtube {

namespace {

// Steps of production the record holds (up to its checkpoint).
std::int64_t production_steps(const RunRecord& record) {
  return std::max<std::int64_t>(0, record.chain.step - record.equilibration_steps);
}

// Rounded up to a multiple of 1000 steps, at least 1000: a number a person types.
std::int64_t round_steps(double steps) {
  return std::max<std::int64_t>(1000, static_cast<std::int64_t>(std::ceil(steps / 1000.0)) * 1000);
}

}  // namespace

std::vector<PointAdvice> convergence_advice(const RunRecord& record) {
  std::vector<PointAdvice> advice;
  const std::int64_t production = production_steps(record);
  if (record.staged.windows > 0) {
    for (const StagedPoint& p : staged_points_quick(record)) {
      if (p.ladders.empty()) continue;
      PointAdvice a;
      a.point = p.point;
      a.staged = true;
      a.mu_ex = p.estimate.mu_ex;
      a.converged = p.estimate.samples > 0 && p.estimate.converged;
      a.reasons = p.estimate.samples > 0 ? unconverged_reasons(p) : "no production sample";
      if (!a.converged) {
        if (!(p.estimate.smallest_overlap >= kMinConvergedOverlap) && p.estimate.samples > 0)
          a.more_steps = -1;
        else if (p.ladders.size() < kMinConvergedLadders)
          a.more_steps = -2;
        else if (p.estimate.samples == 0 || !(p.estimate.blocks_per_replica > 0))
          a.more_steps = round_steps(std::max<std::int64_t>(production, 1000));
        else if (p.estimate.blocks_per_replica < kMinBlocksPerReplica)
          a.more_steps = round_steps(production * (kMinBlocksPerReplica / p.estimate.blocks_per_replica - 1));
        else  // blocks enough, but a ladder without a round trip: twice the length
          a.more_steps = round_steps(std::max<std::int64_t>(production, 1000));
      }
      advice.push_back(a);
    }
    return advice;
  }
  for (int point = 0; point < record.point_count; ++point) {
    std::vector<const WidomRecord*> widom;
    for (std::size_t r = 0; r < record.replicas.size(); ++r)
      if (record.replicas[r].point == point) widom.push_back(&record.widom[r]);
    const PooledWidom mu = pool_widom(widom, WidomKind::overall, 0);
    if (mu.insertions == 0) continue;  // no Widom in this run
    PointAdvice a;
    a.point = point;
    a.mu_ex = mu.mu;
    a.converged = mu.converged;
    if (!a.converged) {
      char text[64];
      std::snprintf(text, sizeof text, "Widom ESS %.0f < %.0f", mu.effective_sample_size,
                    kMinConvergedWidomEss);
      a.reasons = text;
      a.more_steps = mu.effective_sample_size > 0
                         ? round_steps(std::max<std::int64_t>(production, 1) *
                                       (kMinConvergedWidomEss / mu.effective_sample_size - 1))
                         : round_steps(std::max<std::int64_t>(production, 1000));
    }
    advice.push_back(a);
  }
  return advice;
}

std::string describe_convergence_advice(const std::vector<PointAdvice>& advice,
                                        const std::string& config_path, const std::string& output_file,
                                        bool unfinished) {
  if (advice.empty()) return "";
  std::ostringstream out;
  std::int64_t most = 0;
  bool widom_only = false;
  out << "convergence of mu_ex per point (point estimates; memtube analyze gives errors and every check):\n";
  for (const PointAdvice& a : advice) {
    char line[320];
    const std::string mu = std::isfinite(a.mu_ex) ? [&] {
      char v[32];
      std::snprintf(v, sizeof v, "%.2f kT", a.mu_ex);
      return std::string(v);
    }()
                                                   : std::string("-");
    std::string verdict =
        !a.converged ? "UNCONVERGED (" + a.reasons + ")"
        : a.staged
            ? "converged by overlap, blocks and round trips (analyze adds the ladder and halves checks)"
            : "converged (ESS >= 50)";
    if (a.more_steps > 0) verdict += "; about " + std::to_string(a.more_steps) + " more steps";
    if (a.more_steps == -1) verdict += "; more windows needed (longer runs do not raise the overlap)";
    if (a.more_steps == -2)
      verdict += "; at least " + std::to_string(kMinConvergedLadders) +
                 " ladders needed (run.replicas; longer runs do not add ladders)";
    std::snprintf(line, sizeof line, "  point %d  %-6s mu_ex %-10s %s\n", a.point,
                  a.staged ? "staged" : "Widom", mu.c_str(), verdict.c_str());
    out << line;
    most = std::max(most, a.more_steps);
    widom_only = widom_only || (!a.staged && !a.converged);
  }
  if (unfinished)
    out << "  the run stopped before its end: first finish it, memtube run " << config_path << " -o "
        << output_file << " --resume (the suggestions above count from this step)\n";
  else if (most > 0)
    out << "  to continue: memtube run " << config_path << " -o " << output_file << " --extend " << most
        << "\n";
  if (widom_only)
    out << "  (a Widom ESS that does not grow with the run means the weights are heavy-tailed: use "
           "[insertion] "
           "method = \"staged\", docs/sampler.md)\n";
  return out.str();
}

}  // namespace memtube
