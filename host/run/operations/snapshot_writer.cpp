// Writer: every rank's replicas (configuration, field hosts, H and the spontaneous curvature) go
// into one snapshot file per step, written by rank 0, listed with its hash in the record and in
// the XDMF sidecar for ParaView.
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "host/run/operations.hpp"
#include "memtube/byte_codec.hpp"
#include "memtube/snapshot_file.hpp"

namespace memtube {

namespace {

// A snapshot frame's replicas as bytes (a rank's share, sent to rank 0).
Bytes frame_bytes(const SnapshotFrame& frame) {
  ByteWriter out;
  out.put<std::uint64_t>(frame.meshes.size());
  for (std::size_t r = 0; r < frame.meshes.size(); ++r) {
    const Mesh& mesh = frame.meshes[r];
    out.put(mesh.box.length).put(mesh.box.periodic);
    std::vector<Real> positions;
    std::vector<int> degrees, neighbours;
    for (const auto& x : mesh.positions) positions.insert(positions.end(), x.begin(), x.end());
    for (const auto& ring : mesh.rings) {
      degrees.push_back(static_cast<int>(ring.size()));
      neighbours.insert(neighbours.end(), ring.begin(), ring.end());
    }
    out.put_vector(positions).put_vector(degrees).put_vector(neighbours);
    out.put_vector(frame.proteins[r])
        .put_vector(frame.mean_curvature[r])
        .put_vector(frame.spontaneous_curvature[r]);
  }
  return out.bytes();
}

// Appends the replicas of frame_bytes to `frame`.
void append_frame(const Bytes& bytes, SnapshotFrame& frame) {
  ByteReader in(bytes);
  const auto replicas = in.get<std::uint64_t>();
  for (std::uint64_t r = 0; r < replicas; ++r) {
    Mesh mesh;
    mesh.box.length = in.get<std::array<Real, 2>>();
    mesh.box.periodic = in.get<std::array<bool, 2>>();
    const auto positions = in.get_vector<Real>();
    const auto degrees = in.get_vector<int>();
    const auto neighbours = in.get_vector<int>();
    if (positions.size() != 3 * degrees.size()) throw std::runtime_error("snapshot message: sizes differ");
    std::size_t k = 0;
    for (std::size_t v = 0; v < degrees.size(); ++v) {
      mesh.positions.push_back({positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]});
      if (degrees[v] < 0 || k + degrees[v] > neighbours.size())
        throw std::runtime_error("snapshot message: rings");
      mesh.rings.emplace_back(neighbours.begin() + k, neighbours.begin() + k + degrees[v]);
      k += degrees[v];
    }
    frame.meshes.push_back(std::move(mesh));
    frame.proteins.push_back(in.get_vector<int>());
    frame.mean_curvature.push_back(in.get_vector<Real>());
    frame.spontaneous_curvature.push_back(in.get_vector<Real>());
  }
}

// This rank's rows, in results-row order.
SnapshotFrame local_frame(RunState& run, StepContext& context) {
  SnapshotFrame frame;
  frame.step = context.step;
  const HostGeometry& g = context.geometry();
  const HostConfigurations& now = context.configurations();
  const std::size_t N = g.vertex_count;
  for (int row = 0; row < g.replica_count; ++row) {
    const std::size_t r = run.holder(row);
    frame.meshes.push_back(now.meshes[r]);
    frame.proteins.push_back(now.proteins[r]);
    frame.mean_curvature.emplace_back(g.mean_curvature.begin() + r * N,
                                      g.mean_curvature.begin() + (r + 1) * N);
    frame.spontaneous_curvature.emplace_back(g.spontaneous_curvature.begin() + r * N,
                                             g.spontaneous_curvature.begin() + (r + 1) * N);
  }
  return frame;
}

void write_frame(RunState& run, const SnapshotFrame& frame) {
  namespace fs = std::filesystem;
  const fs::path folder = snapshot_folder(run.path);
  fs::create_directories(folder);
  std::ostringstream name;
  name << "step_" << std::setw(12) << std::setfill('0') << frame.step << ".h5";
  const std::uint64_t hash = write_snapshot_file((folder / name.str()).string(), frame);
  // Paths relative to the results file, whose folder also holds the XDMF sidecar.
  const std::string relative = (folder.filename() / name.str()).string();
  RunRecord& record = run.record;
  if (record.snapshot_steps.empty() || record.snapshot_steps.back() < frame.step) {
    record.snapshot_steps.push_back(frame.step);
    record.snapshot_files.push_back(relative);
    record.snapshot_hashes.push_back(hash);
  }
  write_xdmf(xdmf_file(run.path), record.snapshot_steps, record.snapshot_files,
             static_cast<int>(frame.meshes.size()),
             static_cast<int>(mesh_triangles(frame.meshes.front()).size()));
}

void snapshot(RunState& run, StepContext& context) {
  RankGroup& ranks = run.ranks;
  ranks.agree();
  SnapshotFrame frame;
  Bytes mine;
  bool complete = true;
  ranks.attempt([&] {
    frame = local_frame(run, context);
    if (!ranks.alone()) mine = frame_bytes(frame);
  });
  if (!ranks.alone()) {
    const std::vector<Bytes> parts = ranks.communicator().gather(mine);
    // An empty part: that rank failed (agree() reports its error; nothing is written).
    complete = std::none_of(parts.begin(), parts.end(), [](const Bytes& b) { return b.empty(); });
    if (ranks.root() && complete)
      ranks.attempt([&] {
        SnapshotFrame all;
        all.step = context.step;
        for (const Bytes& part : parts) append_frame(part, all);
        frame = std::move(all);
      });
  }
  if (ranks.root() && complete) ranks.attempt([&] { write_frame(run, frame); });
  ranks.agree();
}

}  // namespace

std::optional<Operation> snapshot_writer(RunState& run) {
  if (run.config.output.snapshot_interval <= 0) return std::nullopt;
  Operation op{"snapshot_writer", OperationKind::writer, {}, true, [&run](StepContext& context) {
                 snapshot(run, context);
               }};
  op.trigger.period = run.config.output.snapshot_interval;
  return op;
}

}  // namespace memtube
