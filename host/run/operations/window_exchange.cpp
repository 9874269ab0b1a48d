// Controller: replica exchange between neighbouring windows of every ladder. Event number =
// step / exchange_interval: no state beyond the ladders, the same on resume. Exchange statistics
// and round trips count from the start of production.
#include <algorithm>

#include "host/run/operations.hpp"

namespace memtube {

namespace {

void exchange(RunState& run, StepContext& context) {
  const std::int64_t step = context.step;
  const int interval = run.record.staged.exchange_interval;
  if (step % interval == 0)
    exchange_windows(run.exec, run.sampler->batch(), run.ladders, run.record.seed, step / interval);
  if (step == run.record.equilibration_steps) {
    for (WindowLadder& l : run.ladders) {
      std::fill(l.attempts.begin(), l.attempts.end(), 0);
      std::fill(l.accepts.begin(), l.accepts.end(), 0);
      std::fill(l.round_trips.begin(), l.round_trips.end(), 0);
      std::fill(l.last_end.begin(), l.last_end.end(), -1);
    }
  }
}

}  // namespace

std::optional<Operation> window_exchange(RunState& run) {
  if (!run.staged()) return std::nullopt;
  Operation op{"window_exchange", OperationKind::controller, {}, false, [&run](StepContext& context) {
                 exchange(run, context);
               }};
  op.trigger.period = run.record.staged.exchange_interval;
  op.trigger.at = {run.record.equilibration_steps};
  return op;
}

}  // namespace memtube
