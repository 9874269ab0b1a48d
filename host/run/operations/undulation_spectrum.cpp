// Measurement: the height spectrum <|h_q|^2> (and <h_q h0_q*> with fields) of every results
// row over production samples, on the box each replica has at the sample.
#include "host/run/operations.hpp"

namespace memtube {

namespace {

void add_spectra(RunState& run, StepContext& context) {
  const HostGeometry& g = context.geometry();
  const HostConfigurations& meshes = context.configurations();
  const int R = g.replica_count, N = g.vertex_count;
  for (int row = 0; row < R; ++row) {
    const int r = run.holder(row);
    const std::vector<Real> field(g.spontaneous_curvature.begin() + static_cast<std::size_t>(r) * N,
                                  g.spontaneous_curvature.begin() + static_cast<std::size_t>(r + 1) * N);
    const bool has_fields = run.record.replicas[row].protein_count > 0 || run.staged();
    run.record.spectrum[row].add(meshes.meshes[r], has_fields ? field : std::vector<Real>{});
  }
}

}  // namespace

std::optional<Operation> undulation_spectrum(RunState& run) {
  if (run.record.spectrum_q_max <= 0) return std::nullopt;
  Operation op{"undulation_spectrum", OperationKind::measurement, {}, false, [&run](StepContext& context) {
                 add_spectra(run, context);
               }};
  op.trigger.period = run.config.output.sample_interval;
  op.trigger.when = [&run](std::int64_t step) { return run.production(step); };
  return op;
}

}  // namespace memtube
