#include "host/run/operations.hpp"

namespace memtube {

std::vector<Operation> run_operations(RunState& run) {
  std::vector<Operation> list;
  // Controllers that change the moves first, then what is measured at the step, then what is
  // written. The window exchange comes after Widom, so a sample sees the ladder before the swap.
  for (auto factory :
       {step_tuner, series_recorder, curvature_histogram, undulation_spectrum, text_log_writer,
        widom_insertions, window_exchange, staged_samples, ladder_pilot, snapshot_writer, checkpointer})
    if (std::optional<Operation> operation = factory(run)) list.push_back(std::move(*operation));
  // Production starts on a step boundary.
  Operation start{"production_start", OperationKind::controller, {}, false, [](StepContext&) {}};
  start.trigger.at = {run.record.equilibration_steps};
  list.push_back(std::move(start));
  return list;
}

}  // namespace memtube
