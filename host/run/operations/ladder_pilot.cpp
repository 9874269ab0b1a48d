// Controller: at the end of the pilot, each point's ladders get couplings evenly spaced in
// thermodynamic length, from the samples of the pilot's second half pooled over the point's
// ladders (on rank 0, from the samples of every rank in the order one process has them).
#include <cmath>
#include <iomanip>
#include <sstream>

#include "host/run/checkpoint.hpp"
#include "host/run/operations.hpp"
#include "host/run/run_setup.hpp"
#include "memtube/byte_codec.hpp"
#include "memtube/ladder_spacing.hpp"

namespace memtube {

namespace {

// The pilot's samples of point p's ladders at couplings `lambdas`, spaced anew; a ladder the
// windows could not hold (a degenerate pilot) falls back to even spacing.
std::vector<double> point_couplings(const RunState& run, const RunRecord& all,
                                    const std::vector<WindowLadder>& ladders_all, int p, std::int64_t step) {
  const StagedRecord& s = all.staged;
  const int K = s.windows, R = static_cast<int>(all.replicas.size());
  std::vector<int> ladders;
  for (int row = 0; row < R; row += K)
    if (all.replicas[row].point == p) ladders.push_back(row / K);
  std::vector<StagedSample> samples;
  for (std::size_t i = 0; i < s.samples(); ++i) {
    if (!(s.step[i] > step / 2 && s.step[i] <= step)) continue;
    for (int l : ladders)
      for (int r : ladders_all[l].members) {
        const std::size_t j = i * R + r;
        samples.push_back({s.window[j], s.a[j], s.b[j], s.host_curvature[j], s.tubular_fraction[j]});
      }
  }
  LadderSpacing spacing = space_by_thermodynamic_length(samples, ladders_all[ladders.front()].lambdas, K);
  bool valid = spacing.lambdas.size() == static_cast<std::size_t>(K) && spacing.lambdas.front() == 0 &&
               spacing.lambdas.back() == 1;
  for (int k = 1; valid && k < K; ++k)
    valid = std::isfinite(spacing.lambdas[k]) && spacing.lambdas[k] > spacing.lambdas[k - 1];
  const std::string point = "pilot, point " + std::to_string(p);
  if (!valid) {
    run.log.line(point + ": no valid spacing from the pilot; the ladder stays even");
    spacing.lambdas = run.config.insertion.initial_lambdas();
  }
  if (samples.size() < static_cast<std::size_t>(10 * K))
    run.log.line(point + ": only " + std::to_string(samples.size()) + " samples for " + std::to_string(K) +
                 " windows; the spacing is rough (lengthen insertion.pilot_steps)");
  std::ostringstream line;
  line << point << ": thermodynamic length " << std::setprecision(3) << spacing.thermodynamic_length << ", "
       << spacing.length_per_gap << " per window gap"
       << (spacing.length_per_gap > 1.5 ? " (more windows would overlap better)" : "") << "; lambdas";
  for (double l : spacing.lambdas) line << " " << std::setprecision(3) << l;
  run.log.line(line.str());
  return spacing.lambdas;
}

void respace(RunState& run, StepContext& context) {
  RankGroup& ranks = run.ranks;
  ranks.agree();
  StagedRecord& s = run.record.staged;
  const int K = s.windows;
  s.pilot_lambdas = s.lambdas;
  RunRecord storage;
  const RunRecord* all = gathered(run, storage);
  std::vector<std::vector<double>> couplings;  // per point
  if (all)
    ranks.attempt([&] {
      const std::vector<WindowLadder> ladders_all = ladders_of(*all);
      for (int p = 0; p < all->point_count; ++p)
        couplings.push_back(point_couplings(run, *all, ladders_all, p, context.step));
    });
  ranks.agree();
  if (!ranks.alone()) {
    ByteWriter message;
    for (const auto& l : couplings) message.put_vector(l);
    const Bytes received = ranks.communicator().scatter(std::vector<Bytes>(ranks.size(), message.bytes()));
    ByteReader reader(received);
    couplings.assign(run.record.point_count, {});
    for (auto& l : couplings) l = reader.get_vector<double>();
  }
  for (std::size_t l = 0; l < run.ladders.size(); ++l)
    run.ladders[l].lambdas = couplings.at(run.record.replicas[l * K].point);
  ranks.attempt([&] { apply_window_couplings(run.exec, run.sampler->batch(), run.ladders); });
  // The pilot's samples belong to other couplings: production uses only later ones.
  s.clear_samples();
}

}  // namespace

std::optional<Operation> ladder_pilot(RunState& run) {
  if (!run.staged() || run.record.staged.pilot_steps <= 0) return std::nullopt;
  Operation op{"ladder_pilot", OperationKind::controller, {}, true, [&run](StepContext& context) {
                 respace(run, context);
               }};
  op.trigger.at = {run.record.staged.pilot_steps};
  return op;
}

}  // namespace memtube
