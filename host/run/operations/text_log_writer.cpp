// Writer: the text log's line of a sample, from the sums of every rank (in rank order, so the
// line does not depend on the rank count beyond rounding). After the series recorder.
#include "host/run/operations.hpp"
#include "memtube/byte_codec.hpp"

namespace memtube {

namespace {

void write_line(RunState& run, StepContext& context) {
  RankGroup& ranks = run.ranks;
  ranks.agree();
  if (ranks.alone()) return run.log.text_log_line(context.step, run.log_sums);
  ByteWriter message;
  message.put_vector(run.log_sums);
  const std::vector<Bytes> all = ranks.communicator().all_gather(message.bytes());
  std::vector<double> sums(4, 0.0);
  for (const Bytes& b : all) {
    ByteReader reader(b);
    const auto part = reader.get_vector<double>();
    for (std::size_t k = 0; k < sums.size() && k < part.size(); ++k) sums[k] += part[k];
  }
  if (ranks.root()) run.log.text_log_line(context.step, sums);
}

}  // namespace

std::optional<Operation> text_log_writer(RunState& run) {
  Operation op{"text_log", OperationKind::writer, {}, true, [&run](StepContext& context) {
                 write_line(run, context);
               }};
  op.trigger.period = run.config.output.sample_interval;
  return op;
}

}  // namespace memtube
