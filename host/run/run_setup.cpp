#include "host/run/run_setup.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "host/run/checkpoint.hpp"
#include "memtube/lattice.hpp"
#include "memtube/move_counters.hpp"
#include "memtube/results_file.hpp"
#include "memtube/runtime.hpp"

namespace memtube {

namespace {

// SplitMix64: a fixed, platform-independent stream for the initial conditions.
std::uint64_t split_mix(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

const std::vector<std::string>& move_counter_names() {
  static const std::vector<std::string> names(kMoveCounterNames.begin(), kMoveCounterNames.end());
  return names;
}

SamplerSettings sampler_settings(const RunConfig& c) {
  SamplerSettings s;
  s.seed = c.run.seed;
  s.vertex_step = c.run.vertex_step;
  s.energy_check_interval = c.run.energy_check_interval;
  s.max_cells_per_axis = c.run.max_cells_per_axis;
  s.test_field_teleports = c.insertion.staged() ? c.insertion.teleports : 0;
  s.undulation_moves = c.run.undulation_moves;
  s.undulation_max_mode = c.run.undulation_max_mode;
  s.undulation_amplitude = c.run.undulation_amplitude;
  s.bump_moves = c.run.bump_moves;
  s.bump_radius = c.run.bump_radius;
  s.bump_amplitude = c.run.bump_amplitude;
  s.box_moves = c.run.box_moves;
  s.box_log_area_step = c.run.box_step;
  return s;
}

// replica id = (point * replicas + k) * windows + window keys the lattice noise, the protein
// placement and every random number of the chain (windows = 1 without staged insertion). A
// staged-insertion window gets its test field as one more field, at a random free vertex, with
// the window's coupling.
std::vector<ReplicaSetup> fresh_replicas(const RunConfig& c, const std::vector<SweepPoint>& points,
                                         std::vector<ReplicaInfo>& infos, RowRange rows) {
  const std::vector<double> lambdas = c.insertion.initial_lambdas();
  infos = replica_table(c, points);
  std::vector<ReplicaSetup> setups;
  for (int row = rows.first; row < rows.first + rows.count; ++row) {
    const ReplicaInfo& info = infos[row];
    const std::uint32_t id = info.replica_id;
    std::uint64_t stream = c.run.seed ^ (0xD1B54A32D192ED03ull * (id + 1));
    LatticeSpec spec;
    spec.nx = c.membrane.nx;
    spec.ny = c.membrane.ny;
    spec.link_length = info.parameters.link_length;
    spec.z_noise = c.membrane.initial_noise;
    spec.seed = split_mix(stream);
    ReplicaSetup setup{build_hexagonal_lattice(spec), info.parameters, {}, id};
    // Distinct random host vertices (partial Fisher-Yates).
    const int fields = info.protein_count + (c.insertion.staged() ? 1 : 0);
    std::vector<int> sites(setup.mesh.vertex_count());
    for (std::size_t v = 0; v < sites.size(); ++v) sites[v] = static_cast<int>(v);
    for (int f = 0; f < fields; ++f) {
      const std::size_t j = f + split_mix(stream) % (sites.size() - f);
      std::swap(sites[f], sites[j]);
      setup.protein_vertices.push_back(sites[f]);
    }
    if (c.insertion.staged()) {
      setup.test_field = info.protein_count;
      setup.protein_strengths.assign(fields, 1.0);
      setup.protein_strengths.back() = static_cast<Real>(lambdas[info.window]);
    }
    setups.push_back(std::move(setup));
  }
  return setups;
}

std::vector<ReplicaSetup> checkpointed_replicas(const RunRecord& record) {
  const ChainState& c = record.chain;
  if (c.replica_count != static_cast<int>(record.replicas.size()))
    throw std::runtime_error("checkpoint and replica table disagree on the replica count");
  std::vector<ReplicaSetup> setups;
  for (int r = 0; r < c.replica_count; ++r) {
    const ReplicaInfo& info = record.replicas[r];
    ReplicaSetup setup;
    setup.parameters = info.parameters;
    setup.replica_id = info.replica_id;
    // The box the run holds now (it moves at constant frame tension); the decomposition is sized
    // from the starting lattice's, as in the fresh run.
    setup.mesh.box.length = {info.box_x, info.box_y};
    if (!c.box.empty()) setup.mesh.box.length = {c.box[2 * r], c.box[2 * r + 1]};
    setup.reference_box = {info.box_x, info.box_y};
    setup.mesh.box.periodic = {true, true};
    for (int v = 0; v < c.vertex_count; ++v) {
      const std::size_t i = static_cast<std::size_t>(r) * c.vertex_count + v;
      setup.mesh.positions.push_back({c.positions[3 * i], c.positions[3 * i + 1], c.positions[3 * i + 2]});
      std::vector<int> ring;
      for (int k = 0; k < kMaxDegree && c.neighbors[i * kMaxDegree + k] >= 0; ++k)
        ring.push_back(c.neighbors[i * kMaxDegree + k]);
      setup.mesh.rings.push_back(std::move(ring));
    }
    for (int p = 0; p < c.protein_count[r]; ++p)
      setup.protein_vertices.push_back(c.protein_vertex[r * c.max_proteins + p]);
    setups.push_back(std::move(setup));
  }
  // Test fields with the couplings of the windows their replicas hold.
  const StagedRecord& staged = record.staged;
  for (std::size_t i = 0; i < staged.replica_of_window.size(); ++i) {
    ReplicaSetup& setup = setups.at(staged.replica_of_window[i]);
    if (setup.protein_vertices.empty())
      throw std::runtime_error("checkpoint: a ladder replica has no test field");
    setup.test_field = static_cast<int>(setup.protein_vertices.size()) - 1;
    setup.protein_strengths.assign(setup.protein_vertices.size(), 1.0);
    setup.protein_strengths.back() = static_cast<Real>(staged.lambdas[i]);
  }
  return setups;
}

RunRecord fresh_record(const RunConfig& config, const std::vector<ReplicaInfo>& infos) {
  RunRecord record;
  record.replicas = infos;
  record.code_version = version_string();
  record.format_version = results_format_version();
  record.config_text = config.source_text;
  record.config_name = config.source_name;
  record.seed = config.run.seed;
  record.total_steps = config.run.steps;
  record.equilibration_steps = equilibration_steps(config);
  record.first_run_steps = config.run.steps;
  record.move_counter_names = move_counter_names();
  const std::size_t R = record.replicas.size();
  const OutputConfig& out = config.output;
  record.curvature_bins = out.curvature_bins;
  record.curvature_min = out.curvature_min;
  record.curvature_max = out.curvature_max;
  record.curvature_counts.assign(R * out.curvature_bins, 0);
  record.curvature_outside.assign(R * 2, 0);
  record.widom_settings = config.widom;
  record.widom.assign(R, WidomRecord{WidomAccumulator(config.widom), {}, WidomAccumulator(config.widom)});
  record.spectrum_q_max = out.spectrum_q_max;
  record.test_area_epsilon = out.test_area_epsilon;
  if (config.insertion.staged()) {
    StagedRecord& staged = record.staged;
    staged.windows = config.insertion.windows;
    staged.interval = config.insertion.interval;
    staged.exchange_interval = config.insertion.exchange_interval;
    staged.pilot_steps = config.insertion.pilot_steps;
    const int K = staged.windows, ladders = static_cast<int>(R) / K;
    std::vector<WindowLadder> all;
    for (int l = 0; l < ladders; ++l) {
      std::vector<int> members;
      for (int k = 0; k < K; ++k) members.push_back(l * K + k);
      all.emplace_back(config.insertion.initial_lambdas(), members, static_cast<std::uint32_t>(l));
    }
    store_ladders(all, staged);
  }
  if (!config.insertion.widom()) record.widom_settings.insertions = 0;
  for (const ReplicaInfo& info : infos) {
    Box box;
    box.length = {info.box_x, info.box_y};
    box.periodic = {true, true};
    record.spectrum.push_back(out.spectrum_q_max > 0 ? SpectrumAccumulator(box, out.spectrum_q_max)
                                                     : SpectrumAccumulator());
  }
  return record;
}

std::vector<WindowLadder> ladders_of(const RunRecord& record) {
  const StagedRecord& s = record.staged;
  std::vector<WindowLadder> ladders;
  const std::size_t K = s.windows;
  for (int l = 0; l < s.ladders(); ++l) {
    const auto at = [&](const auto& v) { return std::vector(v.begin() + l * K, v.begin() + (l + 1) * K); };
    WindowLadder ladder(at(s.lambdas), at(s.members),
                        static_cast<std::uint32_t>(record.replicas.at(l * K).ladder));
    ladder.replica_of_window = at(s.replica_of_window);
    ladder.last_end = at(s.last_end);
    ladder.round_trips = at(s.round_trips);
    ladder.attempts.assign(s.attempts.begin() + l * (K - 1), s.attempts.begin() + (l + 1) * (K - 1));
    ladder.accepts.assign(s.accepts.begin() + l * (K - 1), s.accepts.begin() + (l + 1) * (K - 1));
    ladders.push_back(std::move(ladder));
  }
  return ladders;
}

void check_destination_folder(const std::string& path) {
  const std::filesystem::path folder = std::filesystem::absolute(path).parent_path();
  if (!std::filesystem::is_directory(folder))
    throw ConfigError("output file " + path + ": the folder " + folder.string() + " does not exist");
  if (::access(folder.c_str(), W_OK) != 0)
    throw ConfigError("output file " + path + ": the folder " + folder.string() + " is not writable");
  try {
    check_history_folder(path);
  } catch (const std::invalid_argument& error) {
    throw ConfigError(std::string("output file ") + path + ": " + error.what());
  }
}

std::string too_many_ranks(const RunConfig& config, int ranks, int units) {
  return std::to_string(ranks) + " ranks for " + std::to_string(units) +
         (config.insertion.staged() ? " window ladders" : " replicas") +
         ": every rank needs at least one (start fewer ranks, or more replicas per point)";
}

}  // namespace memtube
