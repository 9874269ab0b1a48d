// Measurement: (a, b), H at the test field and the tubular fraction of every ladder replica,
// with the window it holds: in production, and in the pilot's second half (its first relaxes
// towards the even ladder).
#include "host/run/operations.hpp"
#include "memtube/staged_insertion.hpp"

namespace memtube {

namespace {

void sample(RunState& run, StepContext& context) {
  const auto& batch = run.sampler->batch();
  const TestFieldSample couplings =
      test_field_sample(run.exec, batch, run.record.widom_settings.curvature_cut);
  StagedRecord& s = run.record.staged;
  const int R = batch.replica_count;
  std::vector<int> window_of(R, -1);
  for (const WindowLadder& l : run.ladders)
    for (std::size_t k = 0; k < l.lambdas.size(); ++k)
      window_of[l.replica_of_window[k]] = static_cast<int>(k);
  s.step.push_back(context.step);
  for (int r = 0; r < R; ++r) {
    s.window.push_back(window_of[r]);
    s.a.push_back(couplings.a[r]);
    s.b.push_back(couplings.b[r]);
    s.host_curvature.push_back(couplings.host_curvature[r]);
    s.tubular_fraction.push_back(couplings.tubular_fraction[r]);
  }
}

}  // namespace

std::optional<Operation> staged_samples(RunState& run) {
  if (!run.staged()) return std::nullopt;
  Operation op{"staged_samples", OperationKind::measurement, {}, false, [&run](StepContext& context) {
                 sample(run, context);
               }};
  op.trigger.period = run.record.staged.interval;
  const std::int64_t pilot_steps = run.record.staged.pilot_steps;
  op.trigger.when = [&run, pilot_steps](std::int64_t step) {
    return run.production(step) || (step > pilot_steps / 2 && step <= pilot_steps);
  };
  return op;
}

}  // namespace memtube
