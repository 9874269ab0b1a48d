// Measurement: one row of /series per sample (the observables of series_observables.cpp for
// every results row), and this rank's sums for the text log's line.
#include <cmath>

#include "host/run/operations.hpp"
#include "memtube/series_observables.hpp"

namespace memtube {

namespace {

void record_series(RunState& run, StepContext& context) {
  context.sum_energies();
  const HostGeometry& g = context.geometry();
  const int R = g.replica_count, N = g.vertex_count;
  RunRecord& record = run.record;
  const auto now = run.counts();
  auto& before = record.chain.sample_counts;
  const std::vector<Real> deltas = run.sampler->vertex_steps();
  const std::vector<double> test_area = record.test_area_epsilon > 0
                                            ? run.sampler->test_area_energies(record.test_area_epsilon)
                                            : std::vector<double>{};
  // Every replica is checked before anything is recorded, so a failure leaves whole samples.
  for (int r = 0; r < R; ++r)
    if (!std::isfinite(g.total_energy[r]))
      throw RunFailure("replica " + std::to_string(run.rows.first + r) + ": energy is not finite at step " +
                       std::to_string(context.step));
  TimeSeries& s = record.series;
  s.step.push_back(context.step);
  s.production.push_back(run.production(context.step) ? 1 : 0);
  const auto& observables = series_observables();
  s.columns.resize(observables.size());
  run.log_sums.assign(4, 0.0);
  // Row `row` of the results follows its window; `r` is the batch replica holding it now.
  for (int row = 0; row < R; ++row) {
    const int r = run.holder(row);
    SampleView view;
    view.vertex_count = N;
    view.vertex_area = g.vertex_area.data() + static_cast<std::size_t>(r) * N;
    view.mean_curvature = g.mean_curvature.data() + static_cast<std::size_t>(r) * N;
    view.total_energy = g.total_energy[r];
    view.info = &record.replicas[row];
    view.counts = now.data() + static_cast<std::size_t>(r) * move_counter_count;
    view.counts_before = before.data() + static_cast<std::size_t>(r) * move_counter_count;
    view.vertex_step = deltas[r];
    view.box_x = g.box_length[2 * static_cast<std::size_t>(r)];
    view.box_y = g.box_length[2 * static_cast<std::size_t>(r) + 1];
    view.test_area = test_area.empty() ? nullptr : test_area.data() + 2 * r;
    for (std::size_t k = 0; k < observables.size(); ++k)
      if (records(observables[k], record.test_area_epsilon))
        s.columns[k].push_back(observables[k].value(view));
    run.log_sums[0] += view.total_energy / run.total_rows;
    run.log_sums[1] += view.area() / (view.box_x * view.box_y) / run.total_rows;
    run.log_sums[2] += view.acceptance(vertex_attempts) / run.total_rows;
    run.log_sums[3] += view.acceptance(flip_attempts) / run.total_rows;
  }
  before = now;
}

}  // namespace

std::optional<Operation> series_recorder(RunState& run) {
  Operation op{"series", OperationKind::measurement, {}, false, [&run](StepContext& context) {
                 record_series(run, context);
               }};
  op.trigger.period = run.config.output.sample_interval;
  return op;
}

}  // namespace memtube
