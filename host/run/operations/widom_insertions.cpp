// Measurement: plain Widom test-field insertions (docs/sampler.md) into every results row's
// accumulator, in blocks of block_samples samples; with staged insertion only on the lambda = 0
// windows, which sample Widom's ensemble.
#include "host/run/operations.hpp"
#include "memtube/widom_insertion.hpp"

namespace memtube {

namespace {

void insert(RunState& run, StepContext& context) {
  RunRecord& record = run.record;
  const WidomSettings& w = record.widom_settings;
  const WidomSample sample = widom_sample(*run.sampler, record.seed, context.step, 0, w.insertions);
  for (int row = 0; row < sample.replica_count; ++row) {
    if (record.replicas[row].window > 0) continue;
    const int r = run.holder(row);
    WidomRecord& acc = record.widom[row];
    for (int k = 0; k < sample.insertions; ++k) {
      const std::size_t i = static_cast<std::size_t>(r) * sample.insertions + k;
      acc.total.add(w, sample.energy[i], sample.site_curvature[i], sample.occupied[i] != 0);
      acc.current_block.add(w, sample.energy[i], sample.site_curvature[i], sample.occupied[i] != 0);
    }
  }
  ++record.widom_samples;
  if (record.widom_samples % w.block_samples == 0) {
    for (auto& acc : record.widom) {
      acc.blocks.push_back(acc.current_block);
      acc.current_block = WidomAccumulator(w);
    }
  }
}

}  // namespace

std::optional<Operation> widom_insertions(RunState& run) {
  if (run.record.widom_settings.insertions <= 0) return std::nullopt;
  Operation op{
      "widom", OperationKind::measurement, {}, false, [&run](StepContext& context) { insert(run, context); }};
  op.trigger.period = run.record.widom_settings.interval;
  op.trigger.when = [&run](std::int64_t step) { return run.production(step); };
  return op;
}

}  // namespace memtube
