// Controller: in the first half of equilibration, every 100 steps, scale each replica's delta
// towards 30-50 % vertex acceptance and its box step towards 15-35 % box acceptance (each where
// the config tunes it), from the counts since the last update.
#include "host/run/operations.hpp"

namespace memtube {

namespace {

constexpr std::int64_t kTuningWindow = 100;

void tune(RunState& run) {
  const auto now = run.counts();
  auto& before = run.record.chain.window_counts;
  auto retune = [&](std::vector<Real> steps, int attempts, auto update) {
    for (std::size_t r = 0; r < steps.size(); ++r) {
      const std::size_t base = r * move_counter_count;
      const auto tried = now[base + attempts] - before[base + attempts];
      const auto taken = now[base + attempts + 1] - before[base + attempts + 1];
      if (tried > 0) steps[r] = update(steps[r], static_cast<double>(taken) / tried);
    }
    return steps;
  };
  Sampler<RunExec>& sampler = *run.sampler;
  if (run.config.run.tune_vertex_step)
    sampler.set_vertex_steps(
        retune(sampler.vertex_steps(), vertex_attempts,
               [](Real delta, double acceptance) { return tuned_vertex_step(delta, acceptance); }));
  if (run.config.run.box_moves > 0 && run.config.run.tune_box_step)
    sampler.set_box_steps(retune(sampler.box_steps(), box_attempts, tuned_box_step));
  before = now;
}

}  // namespace

std::optional<Operation> step_tuner(RunState& run) {
  if (run.tune_end <= 0) return std::nullopt;
  Operation op{"step_tuner", OperationKind::controller, {}, false, [&run](StepContext&) { tune(run); }};
  op.trigger.period = kTuningWindow;
  op.trigger.until = run.tune_end;
  return op;
}

}  // namespace memtube
