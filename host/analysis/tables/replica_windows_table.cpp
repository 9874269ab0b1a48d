// staged_replicas.csv: where each replica of a ladder spent production, as a mean window and the
// share of samples in the upper half of the ladder. A ladder whose replicas split into some that
// stay low and some that stay high has two populations that do not mix, whatever the exchange
// acceptance says (docs/analysis.md; replica_flow.hpp sees the same by window). What a replica
// carries with it: its mean b and host curvature each less the mean of the window it held at
// the sample (a replica's own mean would mix in the windows it visited).
#include <algorithm>

#include "host/analysis/analysis_point.hpp"

namespace memtube {

std::vector<ReplicaWindows> replica_windows(const RunRecord& record, StagedSpan span) {
  const StagedRecord& s = record.staged;
  const std::size_t R = record.replicas.size();
  const int K = s.windows;
  std::vector<ReplicaWindows> out;
  if (K < 2) return out;
  // Per point and window: the mean b and host curvature over every replica's samples held there.
  std::vector<double> b_sum(static_cast<std::size_t>(record.point_count) * K, 0), h_sum(b_sum), count(b_sum);
  auto slot = [&](std::size_t r, int window) {
    return static_cast<std::size_t>(record.replicas[r].point) * K + window;
  };
  // (The results reader checks that every per-sample array holds S x R values.)
  const bool carried = s.b.size() == s.window.size() && s.host_curvature.size() == s.window.size();
  for (std::size_t i = 0; i < s.samples() && carried; ++i) {
    if (!span.holds(s.step[i], record.equilibration_steps)) continue;
    for (std::size_t r = 0; r < R; ++r) {
      const int window = s.window[i * R + r];
      if (window < 0 || window >= K || record.replicas[r].point < 0 ||
          record.replicas[r].point >= record.point_count)
        continue;
      b_sum[slot(r, window)] += s.b[i * R + r];
      h_sum[slot(r, window)] += s.host_curvature[i * R + r];
      count[slot(r, window)] += 1;
    }
  }
  for (std::size_t r = 0; r < R; ++r) {
    ReplicaWindows w;
    w.replica = static_cast<int>(r);
    w.point = record.replicas[r].point;
    w.ladder = record.replicas[r].ladder;
    double sum = 0, upper = 0, b_offset = 0, h_offset = 0;
    for (std::size_t i = 0; i < s.samples(); ++i) {
      if (!span.holds(s.step[i], record.equilibration_steps)) continue;
      const int window = s.window[i * R + r];
      sum += window;
      upper += 2 * window >= K ? 1 : 0;
      ++w.samples;
      if (!carried || window < 0 || window >= K || record.replicas[r].point < 0 ||
          record.replicas[r].point >= record.point_count)
        continue;
      const std::size_t k = slot(r, window);
      b_offset += s.b[i * R + r] - b_sum[k] / count[k];
      h_offset += s.host_curvature[i * R + r] - h_sum[k] / count[k];
    }
    w.mean_window = w.samples > 0 ? sum / w.samples : std::nan("");
    w.upper_fraction = w.samples > 0 ? upper / w.samples : std::nan("");
    w.b_offset = w.samples > 0 && carried ? b_offset / w.samples : std::nan("");
    w.host_curvature_offset = w.samples > 0 && carried ? h_offset / w.samples : std::nan("");
    out.push_back(w);
  }
  return out;
}

void write_replica_windows_table(const RunRecord& record, StagedSpan span, const fs::path& out,
                                 AnalyzeReport& report) {
  Csv csv(out / "staged_replicas.csv", {"point", "ladder", "replica", "mean_window", "upper_fraction",
                                        "samples", "b_offset", "host_curvature_offset"});
  for (const ReplicaWindows& w : replica_windows(record, span))
    csv << w.point << w.ladder << w.replica << w.mean_window << w.upper_fraction
        << static_cast<double>(w.samples) << w.b_offset << w.host_curvature_offset;
  csv.commit(report);
}

}  // namespace memtube
