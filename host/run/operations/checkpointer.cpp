// Writer: the periodic checkpoint (energy check, chain state, atomic rewrite of the results
// file). The run's last step has its own, final checkpoint (run_driver.cpp).
#include "host/run/checkpoint.hpp"
#include "host/run/operations.hpp"

namespace memtube {

std::optional<Operation> checkpointer(RunState& run) {
  if (run.config.output.checkpoint_interval <= 0) return std::nullopt;
  Operation op{"checkpointer", OperationKind::writer, {}, true, [&run](StepContext& context) {
                 checkpoint(run, context, "running");
               }};
  op.trigger.period = run.config.output.checkpoint_interval;
  const std::int64_t total = run.record.total_steps;
  op.trigger.when = [total](std::int64_t step) { return step < total; };
  return op;
}

}  // namespace memtube
