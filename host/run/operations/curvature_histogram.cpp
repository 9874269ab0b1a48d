// Measurement: the histogram of the vertices' mean curvature H per results row (P(H)), over
// production samples; values outside [curvature_min, curvature_max) are counted below/above.
#include "host/run/operations.hpp"

namespace memtube {

namespace {

void count_curvatures(RunState& run, StepContext& context) {
  const HostGeometry& g = context.geometry();
  const int R = g.replica_count, N = g.vertex_count;
  RunRecord& record = run.record;
  const Real width = (record.curvature_max - record.curvature_min) / record.curvature_bins;
  for (int row = 0; row < R; ++row) {
    const int r = run.holder(row);
    for (int v = 0; v < N; ++v) {
      const Real x = (g.mean_curvature[r * N + v] - record.curvature_min) / width;
      if (x < 0)
        ++record.curvature_outside[2 * row];
      else if (x >= record.curvature_bins)
        ++record.curvature_outside[2 * row + 1];
      else
        ++record
              .curvature_counts[static_cast<std::size_t>(row) * record.curvature_bins + static_cast<int>(x)];
    }
  }
}

}  // namespace

std::optional<Operation> curvature_histogram(RunState& run) {
  Operation op{"curvature_histogram", OperationKind::measurement, {}, false, [&run](StepContext& context) {
                 count_curvatures(run, context);
               }};
  op.trigger.period = run.config.output.sample_interval;
  op.trigger.when = [&run](std::int64_t step) { return run.production(step); };
  return op;
}

}  // namespace memtube
