// staged_replicas.csv: where each replica of a ladder spent production, as a mean window and the
// share of samples in the upper half of the ladder. A ladder whose replicas split into some that
// stay low and some that stay high has two populations that do not mix, whatever the exchange
// acceptance says (docs/analysis.md; replica_flow.hpp sees the same by window).
#include <algorithm>

#include "host/analysis/analysis_point.hpp"

namespace memtube {

std::vector<ReplicaWindows> replica_windows(const RunRecord& record, StagedSpan span) {
  const StagedRecord& s = record.staged;
  const std::size_t R = record.replicas.size();
  const int K = s.windows;
  std::vector<ReplicaWindows> out;
  if (K < 2) return out;
  for (std::size_t r = 0; r < R; ++r) {
    ReplicaWindows w;
    w.replica = static_cast<int>(r);
    w.point = record.replicas[r].point;
    w.ladder = record.replicas[r].ladder;
    double sum = 0, upper = 0;
    for (std::size_t i = 0; i < s.samples(); ++i) {
      if (!span.holds(s.step[i], record.equilibration_steps)) continue;
      const int window = s.window[i * R + r];
      sum += window;
      upper += 2 * window >= K ? 1 : 0;
      ++w.samples;
    }
    w.mean_window = w.samples > 0 ? sum / w.samples : std::nan("");
    w.upper_fraction = w.samples > 0 ? upper / w.samples : std::nan("");
    out.push_back(w);
  }
  return out;
}

void write_replica_windows_table(const RunRecord& record, StagedSpan span, const fs::path& out,
                                 AnalyzeReport& report) {
  Csv csv(out / "staged_replicas.csv",
          {"point", "ladder", "replica", "mean_window", "upper_fraction", "samples"});
  for (const ReplicaWindows& w : replica_windows(record, span))
    csv << w.point << w.ladder << w.replica << w.mean_window << w.upper_fraction
        << static_cast<double>(w.samples);
  csv.commit(report);
}

}  // namespace memtube
