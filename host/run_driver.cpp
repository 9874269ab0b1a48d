#include "memtube/run_driver.hpp"

#include <unistd.h>

#include <Kokkos_Core.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <memory>
#include <ostream>
#include <regex>
#include <sstream>
#include <utility>

#include "memtube/byte_codec.hpp"
#include "memtube/geometry.hpp"
#include "memtube/ladder_spacing.hpp"
#include "memtube/lattice.hpp"
#include "memtube/move_counters.hpp"
#include "memtube/record_partition.hpp"
#include "memtube/replica_table.hpp"
#include "memtube/results_file.hpp"
#include "memtube/run_communicator.hpp"
#include "memtube/runtime.hpp"
#include "memtube/sampler.hpp"
#include "memtube/series_observables.hpp"
#include "memtube/snapshot_file.hpp"
#include "memtube/staged_insertion.hpp"
#include "memtube/widom_insertion.hpp"
#include "memtube/window_exchange.hpp"

namespace memtube {

namespace {

volatile std::sig_atomic_t stop_requested = 0;

using Exec = Kokkos::DefaultExecutionSpace;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// SplitMix64: a fixed, platform-independent stream for the initial conditions.
std::uint64_t split_mix(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

const std::vector<std::string>& move_counter_names() {
  static const std::vector<std::string> names(kMoveCounterNames.begin(), kMoveCounterNames.end());
  return names;
}

// A results file from before a move counter was added lists a prefix of today's counters: the
// new ones start at 0 on resume. Anything else is a file this memtube cannot continue.
void widen_move_counters(RunRecord& record, const std::string& path) {
  const std::vector<std::string>& names = move_counter_names();
  const std::size_t old_count = record.move_counter_names.size(), count = names.size();
  if (record.move_counter_names == names) return;
  if (old_count == 0 || old_count > count ||
      !std::equal(record.move_counter_names.begin(), record.move_counter_names.end(), names.begin()))
    throw ConfigError("--resume: " + path + " counts moves this memtube does not know");
  auto widen = [&](std::vector<std::int64_t>& counts) {
    const std::size_t replicas = counts.size() / old_count;
    std::vector<std::int64_t> widened(replicas * count, 0);
    for (std::size_t r = 0; r < replicas; ++r)
      std::copy_n(counts.begin() + r * old_count, old_count, widened.begin() + r * count);
    counts.swap(widened);
  };
  widen(record.chain.move_counts);
  widen(record.chain.window_counts);
  widen(record.chain.sample_counts);
  record.move_counter_names = names;
}

std::int64_t next_multiple(std::int64_t step, std::int64_t interval) {
  return interval > 0 ? (step / interval + 1) * interval : std::numeric_limits<std::int64_t>::max();
}

// One thing the run does at step boundaries (HOOMD-blue's operations with triggers): fires every
// `period` steps up to step `until` (period 0: never by period) and at the steps in `at`, when
// `when` allows (always without it). Actions run in list order; their time goes into `seconds`.
// The loop stops the sampler at every step an action is scheduled for, so a `when` that says no
// costs only the stop.
struct Action {
  const char* name;
  std::int64_t period = 0;
  std::vector<std::int64_t> at;
  std::function<bool(std::int64_t)> when;
  std::function<void(std::int64_t)> run;
  double* seconds = nullptr;
  std::int64_t until = std::numeric_limits<std::int64_t>::max();
  // Run by every rank together (it exchanges messages); other actions are a rank's own work.
  bool collective = false;

  bool fires(std::int64_t step) const {
    const bool scheduled = (period > 0 && step % period == 0 && step <= until) ||
                           std::find(at.begin(), at.end(), step) != at.end();
    return scheduled && (!when || when(step));
  }
  std::int64_t next_after(std::int64_t step) const {
    std::int64_t next = next_multiple(step, period);
    if (next > until) next = std::numeric_limits<std::int64_t>::max();
    for (std::int64_t s : at)
      if (s > step) next = std::min(next, s);
    return next;
  }
};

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
  s.box_moves = c.run.box_moves;
  s.box_log_area_step = c.run.box_step;
  return s;
}

// The replica table and starting configurations of a fresh run: replica id = (point * replicas +
// k) * windows + window keys the lattice noise, the protein placement and every random number of
// the chain (windows = 1 without staged insertion). A staged-insertion window gets its test field
// as one more field, at a random free vertex, with the window's coupling. Every row gets its
// table entry; only the rows in `rows` (this rank's) get a starting configuration.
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

// Replicas as the checkpoint left them.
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

// Window ladders <-> their record (checkpointed with the chain).
// A ladder's random numbers are keyed by its number in the whole run (replicas/ladder), so a rank
// holding some ladders draws what one process holding all would.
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

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  std::ostringstream out;
  if (s >= 3600)
    out << s / 3600 << "h" << std::setw(2) << std::setfill('0') << (s % 3600) / 60 << "m";
  else if (s >= 60)
    out << s / 60 << "m" << std::setw(2) << std::setfill('0') << s % 60 << "s";
  else
    out << s << "s";
  return out.str();
}

class Run {
 public:
  Run(const RunConfig& config, const RunOptions& options)
      : config_(config),
        options_(options),
        path_(options.output_file.empty() ? config.output.file : options.output_file),
        own_communicator_(options.communicator ? nullptr : single_process_communicator()),
        comm_(options.communicator ? *options.communicator : *own_communicator_) {}

  RunSummary execute();

 private:
  // The record of every row of a fresh run (this rank keeps its rows of it).
  RunRecord fresh_record(const std::vector<ReplicaInfo>& infos) const;
  // Rank 0 reads the results file and checks it against the config; every rank gets its rows.
  // False when the file holds a completed run (nothing to do).
  bool resume_record();
  std::string too_many_ranks(int units) const;
  // Lines logged while the run starts wait until it has started (end_startup): a run refused
  // during setup prints its one error line and nothing else.
  void log(const std::string& line) const {
    if (!options_.log || !root()) return;
    if (starting_)
      startup_lines_.push_back(line);
    else
      *options_.log << line << "\n" << std::flush;
  }
  void end_startup() const {
    starting_ = false;
    for (const std::string& line : startup_lines_) log(line);
    startup_lines_.clear();
  }
  mutable bool starting_ = true;
  mutable std::vector<std::string> startup_lines_;
  bool root() const { return comm_.rank() == 0; }
  // Ranks: `work` runs here, and an error it throws waits (later local work skipped) until the
  // next agree(), where every rank learns it and throws: a rank never waits in a collective step
  // for one that has left. In one process `work` runs plainly.
  template <class F>
  void attempt(F&& work);
  // Every rank's stop request and pending error: throws the first failing rank's error on every
  // rank (its own exception on that rank); returns whether any rank asked to stop.
  bool agree(bool stop_wanted = false);
  // The rows of all ranks as one record on rank 0 (`storage` holds it; null on other ranks).
  RunRecord* gathered(RunRecord& storage);
  // write_checkpoint of the whole run by rank 0; every rank then drops the rows that went out.
  void write_rows(bool keep_staged_samples);
  void text_log(std::int64_t step);
  std::vector<std::vector<double>> pilot_couplings(const RunRecord& all, std::int64_t step) const;
  void progress(std::int64_t step, bool force);
  void tune(std::int64_t step);
  void observe(std::int64_t step);
  void write_text_log(std::int64_t step, const std::vector<double>& sums);
  void widom(std::int64_t step);
  void staged_sample(std::int64_t step);
  void exchange(std::int64_t step);
  void pilot(std::int64_t step);
  void snapshot(std::int64_t step);
  // The batch replica holding the window of results row `row` (the row itself without staged
  // insertion).
  int holder(int row) const {
    if (ladders_.empty()) return row;
    const int K = record_.staged.windows;
    return ladders_[row / K].replica_of_window[row % K];
  }
  bool staged() const { return !ladders_.empty(); }
  void checkpoint(std::int64_t step, const std::string& status, const std::string& message = "");
  // What the run does between MC steps, in order, each with its trigger.
  std::vector<Action> schedule(std::int64_t total, std::int64_t equilibration);
  void capture_chain(std::int64_t step);
  bool production(std::int64_t step) const { return step > record_.equilibration_steps; }
  // The pilot's samples stay in the record until the pilot has used them.
  bool pilot_running(std::int64_t step) const { return staged() && step < record_.staged.pilot_steps; }
  std::vector<std::int64_t> counts() const { return sampler_->statistics().counts; }

  const RunConfig& config_;
  const RunOptions& options_;
  std::string path_;
  std::unique_ptr<RunCommunicator> own_communicator_;
  RunCommunicator& comm_;
  RowRange rows_;                        // this rank's rows of the replica table
  int total_rows_ = 0;                   // rows of the whole run
  std::vector<HistorySegment> history_;  // rank 0 of several: the results file's segments
  std::exception_ptr pending_;           // a local error not yet agreed on
  std::vector<double> log_sums_;         // this rank's sums for the text log line of a sample
  RunRecord last_written_;               // ranks: this rank's record as the last checkpoint wrote it
  Exec exec_;
  RunRecord record_;
  std::unique_ptr<Sampler<Exec>> sampler_;
  std::vector<WindowLadder> ladders_;
  std::int64_t tune_end_ = 0;
  bool tunes_vertex_step() const { return config_.run.tune_vertex_step; }
  bool tunes_box_step() const { return config_.run.box_moves > 0 && config_.run.tune_box_step; }
  RunSummary summary_;
  Clock::time_point started_, last_progress_;
  std::int64_t progress_first_step_ = 0, last_progress_step_ = -1, next_tenth_ = 0;
  std::ofstream text_log_;
  Clock::time_point last_log_time_;
  std::int64_t last_log_step_ = 0;
};

template <class F>
void Run::attempt(F&& work) {
  if (comm_.size() == 1) {
    work();
    return;
  }
  if (pending_) return;
  try {
    work();
  } catch (...) {
    pending_ = std::current_exception();
  }
}

RunRecord Run::fresh_record(const std::vector<ReplicaInfo>& infos) const {
  RunRecord record;
  record.replicas = infos;
  record.code_version = version_string();
  record.format_version = results_format_version();
  record.config_text = config_.source_text;
  record.config_name = config_.source_name;
  record.seed = config_.run.seed;
  record.total_steps = config_.run.steps;
  record.equilibration_steps = equilibration_steps(config_);
  record.first_run_steps = config_.run.steps;
  record.move_counter_names = move_counter_names();
  const std::size_t R = record.replicas.size();
  record.curvature_bins = config_.output.curvature_bins;
  record.curvature_min = config_.output.curvature_min;
  record.curvature_max = config_.output.curvature_max;
  record.curvature_counts.assign(R * config_.output.curvature_bins, 0);
  record.curvature_outside.assign(R * 2, 0);
  record.widom_settings = config_.widom;
  record.widom.assign(R, WidomRecord{WidomAccumulator(config_.widom), {}, WidomAccumulator(config_.widom)});
  record.spectrum_q_max = config_.output.spectrum_q_max;
  record.test_area_epsilon = config_.output.test_area_epsilon;
  if (config_.insertion.staged()) {
    StagedRecord& staged = record.staged;
    staged.windows = config_.insertion.windows;
    staged.interval = config_.insertion.interval;
    staged.exchange_interval = config_.insertion.exchange_interval;
    staged.pilot_steps = config_.insertion.pilot_steps;
    const int K = staged.windows, ladders = static_cast<int>(R) / K;
    std::vector<WindowLadder> all;
    for (int l = 0; l < ladders; ++l) {
      std::vector<int> members;
      for (int k = 0; k < K; ++k) members.push_back(l * K + k);
      all.emplace_back(config_.insertion.initial_lambdas(), members, static_cast<std::uint32_t>(l));
    }
    store_ladders(all, staged);
  }
  if (!config_.insertion.widom()) record.widom_settings.insertions = 0;
  for (const ReplicaInfo& info : infos) {
    Box box;
    box.length = {info.box_x, info.box_y};
    box.periodic = {true, true};
    record.spectrum.push_back(config_.output.spectrum_q_max > 0
                                  ? SpectrumAccumulator(box, config_.output.spectrum_q_max)
                                  : SpectrumAccumulator());
  }
  return record;
}

void Run::progress(std::int64_t step, bool force) {
  if (!options_.log || !root()) return;
  const double since = std::chrono::duration<double>(Clock::now() - last_progress_).count();
  // A line per 10 % of the run whatever the stream (the first step boundary at or past each
  // tenth); terminals also get the line rewritten every second in between.
  const std::int64_t total = record_.total_steps;
  const bool tenth = step >= next_tenth_;
  if (tenth)
    while (next_tenth_ <= step) next_tenth_ += std::max<std::int64_t>(1, total / 10);
  if (!force && !tenth && !(options_.progress && since >= 1.0)) return;
  if (step == last_progress_step_) return;
  last_progress_step_ = step;
  last_progress_ = Clock::now();
  const double elapsed = seconds_since(started_);
  const double rate = elapsed > 0 ? (step - progress_first_step_) / elapsed : 0;
  const double moves = rate * summary_.replicas * summary_.vertices;
  std::ostringstream line;
  line << "step " << step << "/" << total << " (" << std::fixed << std::setprecision(1)
       << 100.0 * step / total << "%)  " << std::setprecision(1) << rate << " steps/s  " << std::scientific
       << std::setprecision(2) << moves << " vertex moves/s  ETA "
       << format_duration(rate > 0 ? (total - step) / rate : NAN);
  if (options_.progress) {
    *options_.log << "\r" << line.str() << "   " << (tenth ? "\n" : "") << std::flush;
  } else {
    *options_.log << line.str() << "\n" << std::flush;
  }
}

// One line per sample in <stem>.log: means over the batch (`means`: energy, A/A_p, vertex and flip
// acceptance), and the rate since the last line.
void Run::write_text_log(std::int64_t step, const std::vector<double>& means) {
  if (!text_log_) return;
  const double energy = means[0], excess_area = means[1], vertex_acceptance = means[2],
               flip_acceptance = means[3];
  const double since = seconds_since(last_log_time_);
  const double rate = since > 0 && step > last_log_step_ ? (step - last_log_step_) / since : 0;
  last_log_time_ = Clock::now();
  last_log_step_ = step;
  text_log_ << step << ' ' << std::setprecision(10) << energy << ' ' << excess_area << ' '
            << std::setprecision(4) << vertex_acceptance << ' ' << flip_acceptance << ' '
            << std::setprecision(4) << rate << '\n'
            << std::flush;
}

// First half of equilibration: every 100 steps, scale delta towards 30-50 % vertex acceptance
// and the box step towards 15-35 % box acceptance (each where the config tunes it).
void Run::tune(std::int64_t step) {
  constexpr std::int64_t window = 100;
  if (step > tune_end_ || step % window != 0) return;
  const auto now = counts();
  auto& before = record_.chain.window_counts;
  auto retune = [&](std::vector<Real> steps, int attempts, auto update) {
    for (std::size_t r = 0; r < steps.size(); ++r) {
      const std::size_t base = r * move_counter_count;
      const auto tried = now[base + attempts] - before[base + attempts];
      const auto taken = now[base + attempts + 1] - before[base + attempts + 1];
      if (tried > 0) steps[r] = update(steps[r], static_cast<double>(taken) / tried);
    }
    return steps;
  };
  if (tunes_vertex_step())
    sampler_->set_vertex_steps(
        retune(sampler_->vertex_steps(), vertex_attempts,
               [](Real delta, double acceptance) { return tuned_vertex_step(delta, acceptance); }));
  if (tunes_box_step()) sampler_->set_box_steps(retune(sampler_->box_steps(), box_attempts, tuned_box_step));
  before = now;
}

void Run::observe(std::int64_t step) {
  const auto& batch = sampler_->batch();
  sum_replica_energies(exec_, batch);
  const HostGeometry g = download_geometry(exec_, batch);
  const int R = g.replica_count, N = g.vertex_count;
  const auto now = counts();
  auto& before = record_.chain.sample_counts;
  const std::vector<Real> deltas = sampler_->vertex_steps();
  auto& s = record_.series;
  const bool in_production = production(step);
  const Real width = (record_.curvature_max - record_.curvature_min) / record_.curvature_bins;
  const std::vector<double> test_area = record_.test_area_epsilon > 0
                                            ? sampler_->test_area_energies(record_.test_area_epsilon)
                                            : std::vector<double>{};
  // Every replica is checked before anything is recorded, so a failure leaves whole samples.
  for (int r = 0; r < R; ++r)
    if (!std::isfinite(g.total_energy[r]))
      throw RunFailure("replica " + std::to_string(rows_.first + r) + ": energy is not finite at step " +
                       std::to_string(step));
  s.step.push_back(step);
  s.production.push_back(production(step) ? 1 : 0);
  const auto& observables = series_observables();
  s.columns.resize(observables.size());
  log_sums_.assign(4, 0.0);
  std::unique_ptr<HostConfigurations> meshes;  // downloaded once, at the first production sample
  // Row `row` of the results follows its window; `r` is the batch replica holding it now.
  for (int row = 0; row < R; ++row) {
    const int r = holder(row);
    const ReplicaInfo& info = record_.replicas[row];
    SampleView view;
    view.vertex_count = N;
    view.vertex_area = g.vertex_area.data() + static_cast<std::size_t>(r) * N;
    view.mean_curvature = g.mean_curvature.data() + static_cast<std::size_t>(r) * N;
    view.total_energy = g.total_energy[r];
    view.info = &info;
    view.counts = now.data() + static_cast<std::size_t>(r) * move_counter_count;
    view.counts_before = before.data() + static_cast<std::size_t>(r) * move_counter_count;
    view.vertex_step = deltas[r];
    view.box_x = g.box_length[2 * static_cast<std::size_t>(r)];
    view.box_y = g.box_length[2 * static_cast<std::size_t>(r) + 1];
    view.test_area = test_area.empty() ? nullptr : test_area.data() + 2 * r;
    for (std::size_t k = 0; k < observables.size(); ++k)
      if (records(observables[k], record_.test_area_epsilon))
        s.columns[k].push_back(observables[k].value(view));
    log_sums_[0] += view.total_energy / total_rows_;
    log_sums_[1] += view.area() / (view.box_x * view.box_y) / total_rows_;
    log_sums_[2] += view.acceptance(vertex_attempts) / total_rows_;
    log_sums_[3] += view.acceptance(flip_attempts) / total_rows_;
    if (!in_production) continue;
    for (int v = 0; v < N; ++v) {
      const Real h = g.mean_curvature[r * N + v];
      const Real x = (h - record_.curvature_min) / width;
      if (x < 0) {
        ++record_.curvature_outside[2 * row];
      } else if (x >= record_.curvature_bins) {
        ++record_.curvature_outside[2 * row + 1];
      } else {
        ++record_
              .curvature_counts[static_cast<std::size_t>(row) * record_.curvature_bins + static_cast<int>(x)];
      }
    }
    if (record_.spectrum_q_max > 0) {
      if (!meshes) meshes = std::make_unique<HostConfigurations>(download_configurations(exec_, batch));
      const Mesh& mesh = meshes->meshes[r];
      const std::vector<Real> field(g.spontaneous_curvature.begin() + static_cast<std::size_t>(r) * N,
                                    g.spontaneous_curvature.begin() + static_cast<std::size_t>(r + 1) * N);
      record_.spectrum[row].add(mesh, info.protein_count > 0 || staged() ? field : std::vector<Real>{});
    }
  }
  before = now;
}

// The text log's line of a sample, from the sums of every rank (in rank order, so the line does
// not depend on the rank count beyond rounding).
void Run::text_log(std::int64_t step) {
  agree();
  if (comm_.size() == 1) return write_text_log(step, log_sums_);
  ByteWriter message;
  message.put_vector(log_sums_);
  const std::vector<Bytes> all = comm_.all_gather(message.bytes());
  std::vector<double> sums(4, 0.0);
  for (const Bytes& b : all) {
    ByteReader reader(b);
    const auto part = reader.get_vector<double>();
    for (std::size_t k = 0; k < sums.size() && k < part.size(); ++k) sums[k] += part[k];
  }
  if (root()) write_text_log(step, sums);
}

void Run::widom(std::int64_t step) {
  const WidomSettings& w = record_.widom_settings;
  if (w.insertions <= 0) return;
  const WidomSample sample = widom_sample(*sampler_, record_.seed, step, 0, w.insertions);
  for (int row = 0; row < sample.replica_count; ++row) {
    // With staged insertion only the lambda = 0 windows sample Widom's ensemble.
    if (record_.replicas[row].window > 0) continue;
    const int r = holder(row);
    WidomRecord& acc = record_.widom[row];
    for (int k = 0; k < sample.insertions; ++k) {
      const std::size_t i = static_cast<std::size_t>(r) * sample.insertions + k;
      acc.total.add(w, sample.energy[i], sample.site_curvature[i], sample.occupied[i] != 0);
      acc.current_block.add(w, sample.energy[i], sample.site_curvature[i], sample.occupied[i] != 0);
    }
  }
  ++record_.widom_samples;
  if (record_.widom_samples % w.block_samples == 0) {
    for (auto& acc : record_.widom) {
      acc.blocks.push_back(acc.current_block);
      acc.current_block = WidomAccumulator(w);
    }
  }
}

// (a, b), H at the test field and the tubular fraction of every batch replica.
void Run::staged_sample(std::int64_t step) {
  const auto& batch = sampler_->batch();
  const TestFieldSample couplings = test_field_sample(exec_, batch, record_.widom_settings.curvature_cut);
  StagedRecord& s = record_.staged;
  const int R = batch.replica_count;
  std::vector<int> window_of(R, -1);
  for (const WindowLadder& l : ladders_)
    for (std::size_t k = 0; k < l.lambdas.size(); ++k)
      window_of[l.replica_of_window[k]] = static_cast<int>(k);
  s.step.push_back(step);
  for (int r = 0; r < R; ++r) {
    s.window.push_back(window_of[r]);
    s.a.push_back(couplings.a[r]);
    s.b.push_back(couplings.b[r]);
    s.host_curvature.push_back(couplings.host_curvature[r]);
    s.tubular_fraction.push_back(couplings.tubular_fraction[r]);
  }
}

// Event number = step / exchange_interval: no state beyond the ladders, the same on resume.
void Run::exchange(std::int64_t step) {
  const int interval = record_.staged.exchange_interval;
  if (step % interval == 0)
    exchange_windows(exec_, sampler_->batch(), ladders_, record_.seed, step / interval);
  if (step == record_.equilibration_steps) {
    // Exchange statistics and round trips count from the start of production.
    for (WindowLadder& l : ladders_) {
      std::fill(l.attempts.begin(), l.attempts.end(), 0);
      std::fill(l.accepts.begin(), l.accepts.end(), 0);
      std::fill(l.round_trips.begin(), l.round_trips.end(), 0);
      std::fill(l.last_end.begin(), l.last_end.end(), -1);
    }
  }
}

// End of the pilot: each point's ladders get couplings evenly spaced in thermodynamic length,
// from the samples of the pilot's second half pooled over the point's ladders (on rank 0, from the
// samples of every rank in the order one process has them).
void Run::pilot(std::int64_t step) {
  agree();
  StagedRecord& s = record_.staged;
  const int K = s.windows;
  s.pilot_lambdas = s.lambdas;
  RunRecord storage;
  const RunRecord* all = gathered(storage);
  std::vector<std::vector<double>> couplings;  // per point
  if (all) attempt([&] { couplings = pilot_couplings(*all, step); });
  agree();
  if (comm_.size() > 1) {
    ByteWriter message;
    for (const auto& l : couplings) message.put_vector(l);
    const Bytes received = comm_.scatter(std::vector<Bytes>(comm_.size(), message.bytes()));
    ByteReader reader(received);
    couplings.assign(record_.point_count, {});
    for (auto& l : couplings) l = reader.get_vector<double>();
  }
  for (std::size_t l = 0; l < ladders_.size(); ++l)
    ladders_[l].lambdas = couplings.at(record_.replicas[l * K].point);
  attempt([&] { apply_window_couplings(exec_, sampler_->batch(), ladders_); });
  // The pilot's samples belong to other couplings: production uses only later ones.
  s.clear_samples();
}

std::vector<std::vector<double>> Run::pilot_couplings(const RunRecord& all, std::int64_t step) const {
  const StagedRecord& s = all.staged;
  const int K = s.windows, R = static_cast<int>(all.replicas.size());
  const std::vector<WindowLadder> ladders_all = ladders_of(all);
  std::vector<std::vector<double>> couplings;
  for (int p = 0; p < all.point_count; ++p) {
    std::vector<int> ladders;
    for (int row = 0; row < R; row += K)
      if (all.replicas[row].point == p) ladders.push_back(row / K);
    std::vector<StagedSample> samples;
    for (std::size_t i = 0; i < s.samples(); ++i) {
      if (!(s.step[i] > step / 2 && s.step[i] <= step)) continue;
      for (int l : ladders)
        for (int r : ladders_all[l].members) {
          const std::size_t j = i * R + r;
          samples.push_back({s.window[j], s.a[j], s.b[j], s.host_curvature[j], s.tubular_fraction[j]});
        }
    }
    LadderSpacing spacing = space_by_thermodynamic_length(samples, ladders_all[ladders.front()].lambdas, K);
    // A ladder the windows could not hold (a degenerate pilot) falls back to even spacing.
    bool valid = spacing.lambdas.size() == static_cast<std::size_t>(K) && spacing.lambdas.front() == 0 &&
                 spacing.lambdas.back() == 1;
    for (int k = 1; valid && k < K; ++k)
      valid = std::isfinite(spacing.lambdas[k]) && spacing.lambdas[k] > spacing.lambdas[k - 1];
    if (!valid) {
      log("pilot, point " + std::to_string(p) + ": no valid spacing from the pilot; the ladder stays even");
      spacing.lambdas = config_.insertion.initial_lambdas();
    }
    if (samples.size() < static_cast<std::size_t>(10 * K))
      log("pilot, point " + std::to_string(p) + ": only " + std::to_string(samples.size()) + " samples for " +
          std::to_string(K) + " windows; the spacing is rough (lengthen insertion.pilot_steps)");
    std::ostringstream line;
    line << "pilot, point " << p << ": thermodynamic length " << std::setprecision(3)
         << spacing.thermodynamic_length << ", " << spacing.length_per_gap << " per window gap"
         << (spacing.length_per_gap > 1.5 ? " (more windows would overlap better)" : "") << "; lambdas";
    for (double l : spacing.lambdas) line << " " << std::setprecision(3) << l;
    log(line.str());
    couplings.push_back(spacing.lambdas);
  }
  return couplings;
}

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

}  // namespace

// Every rank's replicas go into one file per step, written by rank 0.
void Run::snapshot(std::int64_t step) {
  agree();
  SnapshotFrame frame;
  frame.step = step;
  Bytes mine;
  bool complete = true;
  attempt([&] {
    const auto& batch = sampler_->batch();
    const HostGeometry g = download_geometry(exec_, batch);
    const int N = g.vertex_count;
    HostConfigurations now = download_configurations(exec_, batch);
    for (int row = 0; row < g.replica_count; ++row) {
      const int r = holder(row);
      frame.meshes.push_back(now.meshes[r]);
      frame.proteins.push_back(now.proteins[r]);
      frame.mean_curvature.emplace_back(g.mean_curvature.begin() + static_cast<std::size_t>(r) * N,
                                        g.mean_curvature.begin() + static_cast<std::size_t>(r + 1) * N);
      frame.spontaneous_curvature.emplace_back(
          g.spontaneous_curvature.begin() + static_cast<std::size_t>(r) * N,
          g.spontaneous_curvature.begin() + static_cast<std::size_t>(r + 1) * N);
    }
    if (comm_.size() > 1) mine = frame_bytes(frame);
  });
  if (comm_.size() > 1) {
    const std::vector<Bytes> parts = comm_.gather(mine);
    // An empty part: that rank failed (agree() reports its error; nothing is written).
    complete = std::none_of(parts.begin(), parts.end(), [](const Bytes& b) { return b.empty(); });
    if (root() && complete)
      attempt([&] {
        SnapshotFrame all;
        all.step = step;
        for (const Bytes& part : parts) append_frame(part, all);
        frame = std::move(all);
      });
  }
  if (root() && complete)
    attempt([&] {
      namespace fs = std::filesystem;
      const fs::path folder = snapshot_folder(path_);
      fs::create_directories(folder);
      std::ostringstream name;
      name << "step_" << std::setw(12) << std::setfill('0') << step << ".h5";
      const std::uint64_t hash = write_snapshot_file((folder / name.str()).string(), frame);
      // Paths relative to the results file, whose folder also holds the XDMF sidecar.
      const std::string relative = (folder.filename() / name.str()).string();
      if (record_.snapshot_steps.empty() || record_.snapshot_steps.back() < step) {
        record_.snapshot_steps.push_back(step);
        record_.snapshot_files.push_back(relative);
        record_.snapshot_hashes.push_back(hash);
      }
      write_xdmf(xdmf_file(path_), record_.snapshot_steps, record_.snapshot_files,
                 static_cast<int>(frame.meshes.size()),
                 static_cast<int>(mesh_triangles(frame.meshes.front()).size()));
    });
  agree();
}

void Run::capture_chain(std::int64_t step) {
  const auto& batch = sampler_->batch();
  ChainState& c = record_.chain;
  c.step = step;
  c.replica_count = batch.replica_count;
  c.vertex_count = batch.vertex_count;
  c.max_proteins = batch.max_proteins;
  c.positions.clear();
  c.neighbors.clear();
  c.protein_vertex.assign(static_cast<std::size_t>(c.replica_count) * c.max_proteins, -1);
  c.protein_count.assign(c.replica_count, 0);
  c.box.clear();
  const HostConfigurations now = download_configurations(exec_, batch);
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
  c.vertex_step = sampler_->vertex_steps();
  c.box_step = config_.run.box_moves > 0 ? sampler_->box_steps() : std::vector<Real>(c.replica_count, 0.0);
  c.move_counts = counts();
  if (staged()) store_ladders(ladders_, record_.staged);
}

// Refreshes the caches (the resumed run starts from a fresh recomputation too, so both continue
// bitwise alike), records the chain and rewrites the results file atomically.
void Run::checkpoint(std::int64_t step, const std::string& status, const std::string& message) {
  agree();
  attempt([&] {
    const double drift = sampler_->check_energy();
    if (!(drift <= sampler_->settings().energy_tolerance)) {
      std::ostringstream m;
      m << "energy check failed at step " << step << ": relative drift " << drift;
      throw RunFailure(m.str());
    }
    capture_chain(step);
    record_.status = status;
    record_.message = message;
  });
  agree();
  write_rows(pilot_running(step));
}

RunRecord* Run::gathered(RunRecord& storage) {
  if (comm_.size() == 1) return &record_;
  Bytes mine;
  attempt([&] { mine = results_image(record_); });
  const std::vector<Bytes> images = comm_.gather(mine);
  // An empty image: that rank failed, and agree() reports its error rather than a decoding one.
  const bool complete = std::none_of(images.begin(), images.end(), [](const Bytes& b) { return b.empty(); });
  if (root() && complete)
    attempt([&] {
      std::vector<RunRecord> parts;
      for (const Bytes& image : images) parts.push_back(read_results_image(image));
      storage = merge_rows(parts);
    });
  agree();
  return root() ? &storage : nullptr;
}

void Run::write_rows(bool keep_staged_samples) {
  if (comm_.size() == 1) return write_checkpoint(path_, record_, keep_staged_samples);
  RunRecord storage;
  RunRecord* all = gathered(storage);
  if (all)
    attempt([&] {
      all->history = history_;
      write_checkpoint(path_, *all, keep_staged_samples);
      history_ = all->history;
    });
  agree();
  // What write_checkpoint did to the whole record, each rank does to its rows.
  record_.series = TimeSeries{};
  if (!keep_staged_samples) record_.staged.clear_samples();
  last_written_ = record_;
}

bool Run::agree(bool stop_wanted) {
  if (comm_.size() == 1) {
    if (pending_) std::rethrow_exception(std::exchange(pending_, nullptr));
    return stop_wanted;
  }
  // Kinds: 0 none, 1 RunFailure, 2 ConfigError, 3 any other error.
  std::int32_t kind = 0;
  std::string message;
  if (pending_) {
    try {
      std::rethrow_exception(pending_);
    } catch (const ConfigError& e) {
      kind = 2, message = e.what();
    } catch (const RunFailure& e) {
      kind = 1, message = e.what();
    } catch (const std::exception& e) {
      kind = 3, message = e.what();
    } catch (...) {
      kind = 3, message = "unknown error";
    }
  }
  ByteWriter out;
  out.put<std::uint8_t>(stop_wanted ? 1 : 0).put(kind).put_string(message);
  const std::vector<Bytes> all = comm_.all_gather(out.bytes());
  bool stop = false;
  int failed_rank = -1;
  std::int32_t failed_kind = 0;
  std::string failed_message;
  for (std::size_t k = 0; k < all.size(); ++k) {
    ByteReader in(all[k]);
    stop = in.get<std::uint8_t>() != 0 || stop;
    const auto their_kind = in.get<std::int32_t>();
    const std::string their_message = in.get_string();
    if (their_kind != 0 && failed_rank < 0)
      failed_rank = static_cast<int>(k), failed_kind = their_kind, failed_message = their_message;
  }
  if (failed_rank < 0) return stop;
  if (pending_) std::rethrow_exception(std::exchange(pending_, nullptr));
  if (failed_kind == 2) throw ConfigError(failed_message);
  const std::string text = failed_message + " (on rank " + std::to_string(failed_rank) + ")";
  if (failed_kind == 1) throw RunFailure(text);
  throw std::runtime_error(text);
}

std::vector<Action> Run::schedule(std::int64_t total, std::int64_t equilibration) {
  const auto in_production = [this](std::int64_t step) { return production(step); };
  std::vector<Action> actions;
  // First half of equilibration: scale delta towards 30-50 % vertex acceptance every 100 steps.
  if (tune_end_ > 0)
    actions.push_back({"tuner",
                       100,
                       {},
                       {},
                       [this](std::int64_t step) { tune(step); },
                       &summary_.observation_seconds,
                       tune_end_});
  actions.push_back({"observer",
                     config_.output.sample_interval,
                     {},
                     {},
                     [this](std::int64_t step) { observe(step); },
                     &summary_.observation_seconds});
  actions.push_back({"text_log",
                     config_.output.sample_interval,
                     {},
                     {},
                     [this](std::int64_t step) { text_log(step); },
                     &summary_.observation_seconds});
  actions.back().collective = true;
  actions.push_back({"widom",
                     record_.widom_settings.interval,
                     {},
                     in_production,
                     [this](std::int64_t step) { widom(step); },
                     &summary_.widom_seconds});
  if (staged()) {
    const StagedRecord& s = record_.staged;
    actions.push_back({"window_exchange",
                       s.exchange_interval,
                       {equilibration},
                       {},
                       [this](std::int64_t step) { exchange(step); },
                       &summary_.widom_seconds});
    // Production samples, and the pilot's second half (its first relaxes towards the even ladder).
    const std::int64_t pilot_steps = s.pilot_steps;
    actions.push_back({"staged_sampler",
                       s.interval,
                       {},
                       [this, pilot_steps](std::int64_t step) {
                         return production(step) || (step > pilot_steps / 2 && step <= pilot_steps);
                       },
                       [this](std::int64_t step) { staged_sample(step); },
                       &summary_.widom_seconds});
    if (pilot_steps > 0)
      actions.push_back({"pilot",
                         0,
                         {pilot_steps},
                         {},
                         [this](std::int64_t step) { pilot(step); },
                         &summary_.widom_seconds});
    if (pilot_steps > 0) actions.back().collective = true;
  }
  if (config_.output.snapshot_interval > 0)
    actions.push_back({"snapshot_writer",
                       config_.output.snapshot_interval,
                       {},
                       {},
                       [this](std::int64_t step) { snapshot(step); },
                       &summary_.output_seconds});
  if (config_.output.snapshot_interval > 0) actions.back().collective = true;
  if (config_.output.checkpoint_interval > 0)
    actions.push_back({"checkpointer",
                       config_.output.checkpoint_interval,
                       {},
                       [total](std::int64_t step) { return step < total; },
                       [this](std::int64_t step) { checkpoint(step, "running"); },
                       &summary_.output_seconds});
  if (config_.output.checkpoint_interval > 0) actions.back().collective = true;
  // Production starts on a step boundary.
  actions.push_back(
      {"production_start", 0, {equilibration}, {}, [](std::int64_t) {}, &summary_.observation_seconds});
  return actions;
}

bool Run::resume_record() {
  RunRecord all;
  bool completed = false;
  if (root())
    attempt([&] {
      try {
        all = read_results_file(path_);
      } catch (const std::exception& error) {
        throw ConfigError(std::string("--resume: cannot read the results file: ") + error.what());
      }
      // Only the run length may change between a run and its continuation.
      const std::vector<std::string> differing = differing_config_keys(all.config_text, config_.source_text);
      std::string others;
      for (const std::string& key : differing)
        if (key != "run.steps") others += (others.empty() ? "" : ", ") + key;
      if (!others.empty())
        throw ConfigError("--resume: the config differs from the one stored in " + path_ + " in " + others +
                          " (only run.steps may change, to extend the run)");
      std::int64_t total = all.total_steps;
      const bool steps_changed = !differing.empty();
      if (steps_changed && options_.extend_steps > 0)
        throw ConfigError("--extend: run.steps = " + std::to_string(config_.run.steps) +
                          " in the config differs from the stored config's (" + path_ +
                          "); give the new length by --extend or by run.steps, not both");
      if (steps_changed) total = config_.run.steps;
      if (options_.extend_steps > 0) total += options_.extend_steps;
      if (total < all.chain.step)
        throw ConfigError("--resume: run.steps = " + std::to_string(total) +
                          " is below the checkpoint step " + std::to_string(all.chain.step));
      // The continued run gets the length and memory checks of a fresh one (a stored total_steps
      // or an --extend of 2^50 would otherwise start a run that never ends).
      if (total > kMaxRunSteps)
        throw ConfigError("--resume: the run would be " + std::to_string(total) +
                          " steps long, more than run.steps allows ([1, 2^50])");
      {
        RunConfig longer = config_;
        longer.run.steps = total;
        check_host_memory(longer, physical_memory_bytes(), comm_.size(), options_.ranks_on_node);
      }
      if (total != all.total_steps) {
        log("extending " + path_ + " from " + std::to_string(all.total_steps) + " to " +
            std::to_string(total) + " steps (equilibration stays " + std::to_string(all.equilibration_steps) +
            " steps)");
        all.total_steps = total;
        if (all.status == "completed" && total > all.chain.step) all.status = "interrupted";
      }
      all.config_text = config_.source_text;
      if (all.format_version != results_format_version())
        throw ConfigError("--resume: " + path_ + " was written in results format " +
                          std::to_string(all.format_version) + " by memtube " + all.code_version +
                          "; this memtube continues format " + std::to_string(results_format_version()) +
                          " runs only (analyse it, or resume it with the memtube that wrote it)");
      widen_move_counters(all, path_);
      if (all.status == "failed") {
        throw ConfigError("--resume: the run in " + path_ + " failed (" + printable(all.message) +
                          "); a failed run is not resumed, start it again or change the config");
      }
      if (all.status == "completed") {
        // A completed file from before this order of writes may still list segments.
        if (lists_history_segments(path_)) consolidate_results_file(path_, "completed");
        remove_unlisted_segments(path_, {});
        log(path_ + " holds a completed run; nothing to resume");
        completed = true;
      }
      const int per_unit = std::max(1, all.staged.windows);
      if (!completed && static_cast<int>(all.replicas.size()) / per_unit < comm_.size())
        throw ConfigError(too_many_ranks(static_cast<int>(all.replicas.size()) / per_unit));
    });
  agree();
  if (comm_.size() == 1) {
    record_ = std::move(all);
  } else {
    // Each rank's rows of the file, as rank_rows shares them among this many ranks.
    std::vector<Bytes> parts;
    if (root())
      attempt([&] {
        const int rows = static_cast<int>(all.replicas.size()), per_unit = std::max(1, all.staged.windows);
        for (int k = 0; k < comm_.size(); ++k) {
          ByteWriter message;
          message.put<std::uint8_t>(completed ? 1 : 0).put<std::int64_t>(all.chain.step);
          if (!completed)
            message.put_vector(results_image(select_rows(all, rank_rows(rows, per_unit, k, comm_.size()))));
          parts.push_back(message.bytes());
        }
      });
    agree();
    const Bytes mine = comm_.scatter(parts);
    attempt([&] {
      ByteReader in(mine);
      completed = in.get<std::uint8_t>() != 0;
      record_.chain.step = in.get<std::int64_t>();
      if (!completed) record_ = read_results_image(in.get_vector<unsigned char>());
    });
    agree();
  }
  if (completed) return false;
  total_rows_ = 0;
  const int per_unit = std::max(1, record_.staged.windows);
  // The whole table's size: every rank's rows add up (rows are whole units on every rank).
  {
    ByteWriter message;
    message.put<std::int32_t>(static_cast<std::int32_t>(record_.replicas.size()));
    for (const Bytes& b : comm_.all_gather(message.bytes())) {
      ByteReader in(b);
      total_rows_ += in.get<std::int32_t>();
    }
  }
  rows_ = rank_rows(total_rows_, per_unit, comm_.rank(), comm_.size());
  return true;
}

std::string Run::too_many_ranks(int units) const {
  return std::to_string(comm_.size()) + " ranks for " + std::to_string(units) +
         (config_.insertion.staged() ? " window ladders" : " replicas") +
         ": every rank needs at least one (start fewer ranks, or more replicas per point)";
}

RunSummary Run::execute() {
  started_ = last_progress_ = Clock::now();
  summary_.output_file = path_;
  std::vector<ReplicaSetup> setups;
  // Refuse an unwritable destination before any work (rank 0 owns the files).
  if (root())
    attempt([&] {
      const std::filesystem::path folder = std::filesystem::absolute(path_).parent_path();
      if (!std::filesystem::is_directory(folder))
        throw ConfigError("output file " + path_ + ": the folder " + folder.string() + " does not exist");
      if (::access(folder.c_str(), W_OK) != 0)
        throw ConfigError("output file " + path_ + ": the folder " + folder.string() + " is not writable");
      try {
        check_history_folder(path_);
      } catch (const std::invalid_argument& error) {
        throw ConfigError(std::string("output file ") + path_ + ": " + error.what());
      }
    });
  agree();
  if (options_.resume) {
    if (!resume_record()) {
      end_startup();
      summary_.completed = true;
      summary_.first_step = summary_.last_step = record_.chain.step;
      return summary_;
    }
    attempt([&] {
      setups = checkpointed_replicas(record_);
      if (record_.staged.windows > 0) ladders_ = ladders_of(record_);
    });
    agree();
    log("resuming " + path_ + " at step " + std::to_string(record_.chain.step));
  } else {
    const auto points = sweep_points(config_);
    const int per_unit = windows_per_ladder(config_);
    total_rows_ = static_cast<int>(points.size()) * config_.run.replicas * per_unit;
    if (total_rows_ / per_unit < comm_.size()) throw ConfigError(too_many_ranks(total_rows_ / per_unit));
    rows_ = rank_rows(total_rows_, per_unit, comm_.rank(), comm_.size());
    attempt([&] {
      std::vector<ReplicaInfo> infos;
      setups = fresh_replicas(config_, points, infos, rows_);
      RunRecord all = fresh_record(infos);
      all.point_count = static_cast<int>(points.size());
      record_ = comm_.size() == 1 ? std::move(all) : select_rows(all, rows_);
      if (config_.insertion.staged()) ladders_ = ladders_of(record_);
    });
    agree();
    if (root())
      attempt([&] {
        remove_own_snapshots(path_);          // of the run this one replaces, never another file
        remove_unlisted_segments(path_, {});  // segments of a run this one replaces (--force)
      });
    agree();
  }
  record_.mpi_ranks = comm_.size();
  summary_.replicas = total_rows_;
  summary_.vertices = setups.front().mesh.vertex_count();
  log("memtube run: " + std::to_string(record_.point_count) + " sweep points, " +
      std::to_string(total_rows_) + " replicas of " + std::to_string(summary_.vertices) + " vertices on " +
      default_backend_name() +
      (comm_.size() > 1 ? " x " + std::to_string(comm_.size()) + " MPI ranks" : std::string()) + ", " +
      std::to_string(record_.total_steps) + " steps -> " + path_);
  if (staged())
    log("staged insertion: " + std::to_string(total_rows_ / record_.staged.windows) + " ladders of " +
        std::to_string(record_.staged.windows) + " windows, exchange every " +
        std::to_string(record_.staged.exchange_interval) + " steps" +
        (record_.staged.pilot_steps > 0
             ? ", pilot over the first " + std::to_string(record_.staged.pilot_steps) + " steps"
             : ""));

  last_log_time_ = Clock::now();
  last_log_step_ = options_.resume ? record_.chain.step : 0;
  SamplerSettings settings = sampler_settings(config_);
  settings.first_replica = rows_.first;
  // The per-field cache is decided by the whole run's largest field count (replica_batch.hpp).
  int run_fields = 0;
  for (const SweepPoint& point : sweep_points(config_))
    run_fields = std::max(run_fields, point.protein_count);
  if (config_.insertion.staged()) ++run_fields;
  // The decomposition is part of the trajectory: recorded, and a resume must find the same.
  attempt([&] {
    sampler_ =
        std::make_unique<Sampler<Exec>>(exec_, make_replica_batch(exec_, setups, run_fields), settings);
    const auto decomposition = sampler_->decomposition();
    for (std::size_t r = 0; r < decomposition.size(); ++r) {
      ReplicaInfo& info = record_.replicas[r];
      const auto& d = decomposition[r];
      if (options_.resume && info.cells_x > 0 &&
          (info.cells_x != d.cells_x || info.cells_y != d.cells_y ||
           info.protein_checkerboard != d.protein_checkerboard))
        throw ConfigError("--resume: replica " + std::to_string(rows_.first + r) + " ran on a " +
                          std::to_string(info.cells_x) + " x " + std::to_string(info.cells_y) +
                          " checkerboard, this build would use " + std::to_string(d.cells_x) + " x " +
                          std::to_string(d.cells_y) + ", so it cannot continue the same chain");
      info.cells_x = d.cells_x;
      info.cells_y = d.cells_y;
      info.protein_checkerboard = d.protein_checkerboard;
    }
  });
  agree();
  end_startup();
  // The text log (rank 0), opened once the run has passed every check, so that a refused run
  // leaves it as it was.
  // Truncated by a fresh run, continued by a resume.
  if (root()) {
    text_log_.open(text_log_file(path_), options_.resume ? std::ios::app : std::ios::trunc);
    if (text_log_) {
      if (options_.resume)
        text_log_ << "# resumed at step " << record_.chain.step << " of " << record_.total_steps << "\n";
      else
        text_log_ << "# memtube run " << config_.source_name << " -> " << path_
                  << "; per sample: step, mean energy "
                  << "(kT), mean A/A_p, vertex and flip acceptance, steps/s (means over the batch)\n";
    }
  }
  std::int64_t step = options_.resume ? record_.chain.step : 0;
  attempt([&] {
    if (!options_.resume) {
      capture_chain(0);  // the starting state, so that even a failure at step 0 leaves a full file
      record_.chain.window_counts = record_.chain.sample_counts = counts();
      return;
    }
    sampler_->set_step(step);
    sampler_->set_vertex_steps(record_.chain.vertex_step);
    if (config_.run.box_moves > 0) sampler_->set_box_steps(record_.chain.box_step);
    sampler_->restore_statistics(MoveStatistics{record_.chain.move_counts});
    // Snapshots after the checkpoint belong to the lost part of the run; they are written again.
    while (!record_.snapshot_steps.empty() && record_.snapshot_steps.back() > step) {
      record_.snapshot_steps.pop_back();
      record_.snapshot_files.pop_back();
      record_.snapshot_hashes.pop_back();
    }
  });
  agree();
  // Ranks: what a failure writes (every rank at the same state; see the catch below).
  if (comm_.size() > 1) last_written_ = record_;
  summary_.first_step = progress_first_step_ = step;
  {
    const std::int64_t tenth = std::max<std::int64_t>(1, record_.total_steps / 10);
    next_tenth_ = (step / tenth + 1) * tenth;
  }
  tune_end_ = tunes_vertex_step() || tunes_box_step() ? record_.equilibration_steps / 2 : 0;
  const std::int64_t total = record_.total_steps, equilibration = record_.equilibration_steps;

  const std::vector<Action> actions = schedule(total, equilibration);
  try {
    if (!options_.resume) checkpoint(0, "running");
    while (step < total) {
      // Every rank stops at the same step boundary, whichever got the signal.
      if (agree(stop_requested != 0)) {
        checkpoint(step, "interrupted", "stopped by a signal at step " + std::to_string(step));
        summary_.interrupted = true;
        break;
      }
      // Chunks of at most 100 steps keep signals answered quickly.
      std::int64_t next = std::min<std::int64_t>(total, step + 100);
      for (const Action& action : actions) next = std::min(next, action.next_after(step));
      if (options_.abort_after_step > step) next = std::min(next, options_.abort_after_step);

      auto t = Clock::now();
      attempt([&] { sampler_->run(next - step); });
      summary_.sampling_seconds += seconds_since(t);
      step = next;
      if (step == options_.fail_at_step)
        attempt([&] {
          throw RunFailure("replica " + std::to_string(rows_.first) + ": failure injected at step " +
                           std::to_string(step));
        });
      for (const Action& action : actions) {
        if (!action.fires(step)) continue;
        t = Clock::now();
        if (action.collective)
          action.run(step);
        else
          attempt([&] { action.run(step); });
        *action.seconds += seconds_since(t);
      }
      progress(step, false);
      if (step == options_.abort_after_step) {
        summary_.last_step = step;
        summary_.wall_seconds = seconds_since(started_);
        return summary_;
      }
    }
    if (!summary_.interrupted) {
      const auto t = Clock::now();
      // The file says completed only once it is one self-contained file (a kill before leaves a
      // running file at the last step, which a resume completes).
      checkpoint(step, "running");
      if (root()) attempt([&] { consolidate_results_file(path_, "completed"); });
      agree();
      summary_.output_seconds += seconds_since(t);
      summary_.completed = true;
    }
  } catch (const std::exception& error) {
    // Keep every measurement and the last good chain state; the file says why the run stopped.
    // Ranks may have measured different steps when one failed: they go back to what the last
    // checkpoint wrote (the same state on every rank).
    if (comm_.size() > 1) {
      // The snapshot files written since stay listed (rank 0 keeps the list).
      std::vector<std::int64_t> snapshot_steps = std::move(record_.snapshot_steps);
      std::vector<std::string> snapshot_files = std::move(record_.snapshot_files);
      std::vector<std::uint64_t> snapshot_hashes = std::move(record_.snapshot_hashes);
      record_ = last_written_;
      record_.snapshot_steps = std::move(snapshot_steps);
      record_.snapshot_files = std::move(snapshot_files);
      record_.snapshot_hashes = std::move(snapshot_hashes);
    }
    record_.status = "failed";
    record_.message = error.what();
    try {
      write_rows(pilot_running(record_.chain.step));
    } catch (const std::exception& write_error) {
      throw RunFailure(std::string(error.what()) +
                       "; the results file could not be written either: " + write_error.what());
    }
    throw RunFailure(std::string(error.what()) + " (results up to the last checkpoint are in " + path_ + ")");
  }
  progress(step, true);
  if (options_.progress && options_.log && root()) *options_.log << "\n";
  summary_.last_step = step;
  summary_.wall_seconds = seconds_since(started_);
  return summary_;
}

}  // namespace

// A stop requested before the run starts (a signal during setup) is honoured at its first step
// boundary; the request is cleared once the run returns.
RunSummary run_simulation(const RunConfig& config, const RunOptions& options) {
  Run run(config, options);
  try {
    const RunSummary summary = run.execute();
    stop_requested = 0;
    return summary;
  } catch (...) {
    stop_requested = 0;
    throw;
  }
}

void request_stop() noexcept { stop_requested = 1; }

std::string snapshot_folder(const std::string& results_file) {
  std::filesystem::path p(results_file);
  return (p.parent_path() / (p.stem().string() + ".snapshots")).string();
}

bool is_snapshot_file_name(const std::string& name) {
  static const std::regex pattern("step_[0-9]{12}\\.h5(\\.tmp)?");
  return std::regex_match(name, pattern);
}

void remove_own_snapshots(const std::string& results_file) {
  const std::string folder = snapshot_folder(results_file);
  std::error_code error;
  if (!std::filesystem::is_directory(std::filesystem::symlink_status(folder, error))) return;
  bool others = false;
  for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
    if (is_snapshot_file_name(entry.path().filename().string()) &&
        std::filesystem::is_regular_file(entry.symlink_status(error)))
      std::filesystem::remove(entry.path(), error);
    else
      others = true;
  }
  if (!others) std::filesystem::remove(folder, error);  // only when that left it empty
}

std::string text_log_file(const std::string& results_file) {
  std::filesystem::path p(results_file);
  return (p.parent_path() / (p.stem().string() + ".log")).string();
}

std::string xdmf_file(const std::string& results_file) {
  std::filesystem::path p(results_file);
  return (p.parent_path() / (p.stem().string() + ".xdmf")).string();
}

}  // namespace memtube
