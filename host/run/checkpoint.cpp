#include "host/run/checkpoint.hpp"

#include <algorithm>
#include <sstream>

#include "memtube/lattice.hpp"
#include "memtube/record_partition.hpp"
#include "memtube/results_file.hpp"

namespace memtube {

void capture_chain(RunState& run, StepContext& context) {
  const auto& batch = run.sampler->batch();
  ChainState& c = run.record.chain;
  c.step = context.step;
  c.replica_count = batch.replica_count;
  c.vertex_count = batch.vertex_count;
  c.max_proteins = batch.max_proteins;
  c.positions.clear();
  c.neighbors.clear();
  c.protein_vertex.assign(static_cast<std::size_t>(c.replica_count) * c.max_proteins, -1);
  c.protein_count.assign(c.replica_count, 0);
  c.box.clear();
  const HostConfigurations& now = context.configurations();
  for (int r = 0; r < c.replica_count; ++r) {
    const Mesh& mesh = now.meshes[r];
    c.box.insert(c.box.end(), mesh.box.length.begin(), mesh.box.length.end());
    for (const auto& p : mesh.positions) c.positions.insert(c.positions.end(), p.begin(), p.end());
    for (const auto& ring : mesh.rings)
      for (int k = 0; k < kMaxDegree; ++k)
        c.neighbors.push_back(k < static_cast<int>(ring.size()) ? ring[k] : -1);
    const auto& proteins = now.proteins[r];
    c.protein_count[r] = static_cast<int>(proteins.size());
    std::copy(proteins.begin(), proteins.end(),
              c.protein_vertex.begin() + static_cast<std::size_t>(r) * c.max_proteins);
  }
  c.vertex_step = run.sampler->vertex_steps();
  c.box_step =
      run.config.run.box_moves > 0 ? run.sampler->box_steps() : std::vector<Real>(c.replica_count, 0.0);
  c.move_counts = run.counts();
  if (run.staged()) store_ladders(run.ladders, run.record.staged);
}

// Refreshes the caches (the resumed run starts from a fresh recomputation too, so both continue
// bitwise alike), records the chain and rewrites the results file atomically.
void checkpoint(RunState& run, StepContext& context, const std::string& status, const std::string& message) {
  run.ranks.agree();
  run.ranks.attempt([&] {
    const double drift = run.sampler->check_energy();
    context.geometry_recomputed();
    if (!(drift <= run.sampler->settings().energy_tolerance)) {
      std::ostringstream m;
      m << "energy check failed at step " << context.step << ": relative drift " << drift;
      throw RunFailure(m.str());
    }
    capture_chain(run, context);
    run.record.status = status;
    run.record.message = message;
  });
  run.ranks.agree();
  write_rows(run, run.pilot_running(context.step));
}

RunRecord* gathered(RunState& run, RunRecord& storage) {
  RankGroup& ranks = run.ranks;
  if (ranks.alone()) return &run.record;
  Bytes mine;
  ranks.attempt([&] { mine = results_image(run.record); });
  const std::vector<Bytes> images = ranks.communicator().gather(mine);
  // An empty image: that rank failed, and agree() reports its error rather than a decoding one.
  const bool complete = std::none_of(images.begin(), images.end(), [](const Bytes& b) { return b.empty(); });
  if (ranks.root() && complete)
    ranks.attempt([&] {
      std::vector<RunRecord> parts;
      for (const Bytes& image : images) parts.push_back(read_results_image(image));
      storage = merge_rows(parts);
    });
  ranks.agree();
  return ranks.root() ? &storage : nullptr;
}

void write_rows(RunState& run, bool keep_staged_samples) {
  if (run.ranks.alone()) return write_checkpoint(run.path, run.record, keep_staged_samples);
  RunRecord storage;
  RunRecord* all = gathered(run, storage);
  if (all)
    run.ranks.attempt([&] {
      all->history = run.history;
      write_checkpoint(run.path, *all, keep_staged_samples);
      run.history = all->history;
    });
  run.ranks.agree();
  // What write_checkpoint did to the whole record, each rank does to its rows.
  run.record.series = TimeSeries{};
  if (!keep_staged_samples) run.record.staged.clear_samples();
  run.last_written = run.record;
}

void store_ladders(const std::vector<WindowLadder>& ladders, StagedRecord& s) {
  s.lambdas.clear();
  s.members.clear();
  s.replica_of_window.clear();
  s.last_end.clear();
  s.round_trips.clear();
  s.attempts.clear();
  s.accepts.clear();
  for (const WindowLadder& l : ladders) {
    s.lambdas.insert(s.lambdas.end(), l.lambdas.begin(), l.lambdas.end());
    s.members.insert(s.members.end(), l.members.begin(), l.members.end());
    s.replica_of_window.insert(s.replica_of_window.end(), l.replica_of_window.begin(),
                               l.replica_of_window.end());
    s.last_end.insert(s.last_end.end(), l.last_end.begin(), l.last_end.end());
    s.round_trips.insert(s.round_trips.end(), l.round_trips.begin(), l.round_trips.end());
    s.attempts.insert(s.attempts.end(), l.attempts.begin(), l.attempts.end());
    s.accepts.insert(s.accepts.end(), l.accepts.begin(), l.accepts.end());
  }
}

}  // namespace memtube
