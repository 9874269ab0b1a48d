#include "record_consistency.hpp"

#include "memtube/sampler_settings.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "memtube/replica_table.hpp"
#include "memtube/run_config.hpp"
#include "memtube/topology_validator.hpp"
#include "memtube/widom.hpp"

namespace memtube {

namespace {

void require(bool ok, const std::string& dataset, const std::string& what) {
  if (!ok) throw std::runtime_error("damaged results file: " + dataset + ": " + what);
}

bool same_parameters(const MembraneParameters& a, const MembraneParameters& b) {
  return a.kappa == b.kappa && a.sigma_bare == b.sigma_bare && a.c0 == b.c0 && a.epsilon2 == b.epsilon2 &&
         a.field_cutoff == b.field_cutoff && a.link_length == b.link_length &&
         a.frame_tension == b.frame_tension;
}

// Which column of a stored replica row differs from the row its config gives ("" if none).
std::string differing_column(const ReplicaInfo& stored, const ReplicaInfo& expected) {
  if (stored.point != expected.point) return "point";
  if (stored.replica_in_point != expected.replica_in_point) return "replica_in_point";
  if (stored.replica_id != expected.replica_id) return "replica_id";
  if (!same_parameters(stored.parameters, expected.parameters))
    return "kappa, sigma_bare, c0, epsilon2, field_cutoff, link_length, frame_tension";
  if (stored.protein_count != expected.protein_count) return "n_p";
  if (stored.excess_area_target != expected.excess_area_target) return "excess_area_target";
  if (stored.box_x != expected.box_x || stored.box_y != expected.box_y) return "box_x, box_y";
  if (stored.ladder != expected.ladder || stored.window != expected.window) return "ladder, window";
  return "";
}

std::int64_t production_samples(const TimeSeries& series) {
  std::int64_t n = 0;
  for (int p : series.production) n += p != 0;
  return n;
}

// Multiples of `interval` in (after, up_to].
std::int64_t multiples_in(std::int64_t interval, std::int64_t after, std::int64_t up_to) {
  return up_to > after ? up_to / interval - after / interval : 0;
}

// The rows a run of this config has written by its checkpoint step, exactly: a series row at
// every multiple of output.sample_interval, a Widom sample at every multiple of widom.interval in
// production, a staged sample at every multiple of insertion.interval in production (and in the
// pilot's second half while it runs); none after the checkpoint.
void check_sample_schedule(const RunRecord& record, const RunConfig& config) {
  const std::int64_t step = record.chain.step, eq = record.equilibration_steps;
  // A failed run keeps the rows it measured after its last checkpoint (its chain state is the
  // checkpoint's): up to the failure, at most to total_steps.
  const bool failed = record.status == "failed";
  const std::int64_t last = failed ? record.total_steps : step;
  const auto fits = [failed](std::int64_t held, std::int64_t by_checkpoint, std::int64_t by_last) {
    return failed ? held >= by_checkpoint && held <= by_last : held == by_checkpoint;
  };
  const std::int64_t sample = config.output.sample_interval;
  const TimeSeries& series = record.series;
  const auto rows = static_cast<std::int64_t>(series.samples());
  require(fits(rows, step / sample, last / sample), "series/step",
          std::to_string(rows) + " rows, the stored config's schedule (every " + std::to_string(sample) +
              " steps) gives " + std::to_string(step / sample) + " by the checkpoint step " +
              std::to_string(step));
  for (std::size_t i = 0; i < series.samples(); ++i)
    require(series.step[i] == static_cast<std::int64_t>(i + 1) * sample, "series/step",
            "row " + std::to_string(i) + " at step " + std::to_string(series.step[i]) +
                ", the stored config's schedule gives " + std::to_string((i + 1) * sample));
  // (A run without Widom insertions, insertion.method = "staged", takes no Widom sample.)
  const bool widom_on = record.widom_settings.insertions > 0;
  const std::int64_t widom = widom_on ? multiples_in(config.widom.interval, eq, step) : 0,
                     widom_last = widom_on ? multiples_in(config.widom.interval, eq, last) : 0;
  require(fits(record.widom_samples, widom, widom_last), "widom",
          std::to_string(record.widom_samples) + " samples, the stored config's schedule gives " +
              std::to_string(widom));
  if (record.staged.windows == 0) return;
  const StagedRecord& s = record.staged;
  const std::int64_t interval = s.interval, pilot = s.pilot_steps;
  std::int64_t production = 0;
  for (std::size_t i = 0; i < s.samples(); ++i) {
    const std::int64_t t = s.step[i];
    const bool in_production = t > eq, in_pilot = t > pilot / 2 && t <= pilot;
    require(t % interval == 0 && t <= last && (in_production || in_pilot), "staged/step",
            "row " + std::to_string(i) + " at step " + std::to_string(t) +
                " is not a sampling step of the stored config's schedule");
    production += in_production;
  }
  require(fits(production, multiples_in(interval, eq, step), multiples_in(interval, eq, last)), "staged/step",
          std::to_string(production) + " production rows, the stored config's schedule gives " +
              std::to_string(multiples_in(interval, eq, step)));
}

// The log-sum-exp states of one accumulator: empty (max -inf, sum 0) exactly when it holds no
// weight, none without insertions; else the squared weights' max twice the weights' (each is
// -2 dE of the same insertion) and each scaled sum in [1, insertions] (its largest term is 1).
// Two log-sum-exp sums of the same terms, accumulated in other orders: equal to rounding.
bool same_sum(const LogSumExp& a, const LogSumExp& b) {
  if (std::isinf(a.max()) || std::isinf(b.max()))
    return a.max() == b.max() && a.scaled_sum() == b.scaled_sum();
  return a.max() == b.max() &&
         std::abs(a.scaled_sum() - b.scaled_sum()) <= 1e-8 * std::max(a.scaled_sum(), b.scaled_sum());
}
bool same_sums(const WidomEstimate& a, const WidomEstimate& b) {
  return same_sum(a.weights, b.weights) && same_sum(a.squared_weights, b.squared_weights);
}

void check_log_sum_exp(const WidomAccumulator& a, const std::string& dataset, std::size_t replica) {
  std::vector<const WidomEstimate*> slots{&a.overall, &a.planar, &a.tubular};
  for (const WidomEstimate& e : a.by_curvature) slots.push_back(&e);
  for (std::size_t k = 0; k < slots.size(); ++k) {
    const WidomEstimate& e = *slots[k];
    const double m = e.weights.max(), s = e.weights.scaled_sum(), m2 = e.squared_weights.max(),
                 s2 = e.squared_weights.scaled_sum(), n = static_cast<double>(e.insertions);
    const bool empty = std::isinf(m);
    const bool ok = empty ? s == 0 && std::isinf(m2) && s2 == 0
                          : e.insertions > 0 && m2 == 2 * m && s >= 1 && s <= n * (1 + 1e-9) && s2 >= 1 &&
                                s2 <= n * (1 + 1e-9) && s2 <= s * (1 + 1e-9) && s * s <= n * s2 * (1 + 1e-9);
    require(ok, dataset,
            "replica " + std::to_string(replica) + ", slot " + std::to_string(k) +
                ": not the log-sum-exp state of its insertions");
  }
  // Every insertion is planar or tubular: the overall slot is the two combined (to rounding).
  WidomEstimate both = a.planar;
  both.merge(a.tubular);
  require(same_sums(a.overall, both), dataset,
          "replica " + std::to_string(replica) +
              ": the overall slot is not the planar and tubular ones combined");
}

}  // namespace

void check_replica_order(const RunRecord& record) {
  const auto R = static_cast<std::int64_t>(record.replicas.size());
  const std::int64_t windows = std::max(1, record.staged.windows), points = record.point_count;
  require(points >= 1 && R % (points * windows) == 0, "replicas",
          std::to_string(R) + " rows are not " + std::to_string(points) + " points x replicas x " +
              std::to_string(windows) + " windows");
  const std::int64_t per_point = R / points;
  for (std::int64_t r = 0; r < R; ++r) {
    const ReplicaInfo& info = record.replicas[r];
    const std::string row = "row " + std::to_string(r);
    require(info.replica_id == r, "replicas/replica_id",
            row + " holds id " + std::to_string(info.replica_id) + ", expected " + std::to_string(r));
    require(
        info.point == r / per_point, "replicas/point",
        row + " holds point " + std::to_string(info.point) + ", expected " + std::to_string(r / per_point));
    require(info.replica_in_point == (r % per_point) / windows, "replicas/replica_in_point",
            row + " holds replica " + std::to_string(info.replica_in_point) + ", expected " +
                std::to_string((r % per_point) / windows));
    if (record.staged.windows > 0)
      require(info.ladder == r / windows && info.window == r % windows, "replicas/ladder, window",
              row + " is not window " + std::to_string(r % windows) + " of ladder " +
                  std::to_string(r / windows));
  }
}

void check_record_against_config(const RunRecord& record) {
  RunConfig config;
  try {
    config = parse_run_config(record.config_text, record.config_name);
  } catch (const std::exception& error) {
    throw std::runtime_error(std::string("damaged results file: config: not a valid run config (") +
                             error.what() + ")");
  }
  const std::vector<SweepPoint> points = sweep_points(config);
  require(record.point_count == static_cast<int>(points.size()), "point_count",
          std::to_string(record.point_count) + " points, the stored config gives " +
              std::to_string(points.size()));
  require(record.seed == static_cast<std::uint64_t>(config.run.seed), "seed",
          "differs from the stored config's");
  require(record.total_steps >= config.run.steps, "total_steps",
          std::to_string(record.total_steps) + " is below the stored config's run.steps");
  if (record.format_version >= 3) {
    RunConfig first = config;
    first.run.steps = record.first_run_steps;
    require(record.equilibration_steps == equilibration_steps(first), "equilibration_steps",
            std::to_string(record.equilibration_steps) +
                ", the stored config's run.equilibration_fraction of " +
                "first_run_steps = " + std::to_string(record.first_run_steps) + " gives " +
                std::to_string(equilibration_steps(first)));
  }
  const std::vector<ReplicaInfo> rows = replica_table(config, points);
  require(record.replicas.size() == rows.size(), "replicas",
          std::to_string(record.replicas.size()) + " rows, the stored config gives " +
              std::to_string(rows.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::string column = differing_column(record.replicas[r], rows[r]);
    require(column.empty(), "replicas/" + column,
            "row " + std::to_string(r) + " differs from the one the stored config gives");
  }
  const WidomSettings& w = record.widom_settings;
  const int insertions = config.insertion.widom() ? config.widom.insertions : 0;
  require(w.interval == config.widom.interval && w.insertions == insertions &&
              w.curvature_cut == config.widom.curvature_cut &&
              w.block_samples == config.widom.block_samples &&
              w.histogram_bins == config.widom.histogram_bins &&
              w.histogram_min == config.widom.histogram_min && w.histogram_max == config.widom.histogram_max,
          "widom", "settings differ from the stored config's [widom]");
  const StagedRecord& s = record.staged;
  if (config.insertion.staged())
    require(s.windows == config.insertion.windows && s.interval == config.insertion.interval &&
                s.exchange_interval == config.insertion.exchange_interval &&
                s.pilot_steps == config.insertion.pilot_steps,
            "staged", "settings differ from the stored config's [insertion]");
  else
    require(s.windows == 0, "staged", "present, while the stored config has no staged insertion");
  require(record.spectrum_q_max == config.output.spectrum_q_max, "spectrum",
          "q_max differs from the stored config's output.spectrum_q_max");
  require(record.test_area_epsilon == config.output.test_area_epsilon, "series/test_area_epsilon",
          "differs from the stored config's output.test_area_epsilon");
  require(record.curvature_bins == config.output.curvature_bins &&
              record.curvature_min == config.output.curvature_min &&
              record.curvature_max == config.output.curvature_max,
          "curvature_histogram/edges", "differ from the stored config's output.curvature_*");
  check_sample_schedule(record, config);
  // Once the tuner has stopped (half of equilibration; never started without tuning), every series
  // row records the vertex step the checkpoint holds (plain runs: a staged row follows its window,
  // the checkpoint its batch replica).
  if (record.staged.windows == 0 && !record.series.column("vertex_step").empty()) {
    const std::int64_t frozen_after = config.run.tune_vertex_step ? record.equilibration_steps / 2 : 0;
    const std::size_t R = record.replicas.size();
    const std::vector<double>& recorded = record.series.column("vertex_step");
    for (std::size_t i = 0; i < record.series.samples(); ++i)
      for (std::size_t r = 0; r < R && record.series.step[i] > frozen_after; ++r)
        require(recorded[i * R + r] == record.chain.vertex_step[r], "series/vertex_step",
                "row " + std::to_string(i) + ", replica " + std::to_string(r) +
                    ": not the vertex step the tuner left (the stored config's run.tune_vertex_step)");
  }
  // The box: the replica table's without box moves; at constant frame tension at or above the
  // floor the sampler keeps (starting side over starting link length), with a box step in
  // (0, 0.018] (the config's own when not tuned).
  const ChainState& c = record.chain;
  for (std::size_t r = 0; r < c.box_step.size() && r < record.replicas.size(); ++r) {
    const ReplicaInfo& info = record.replicas[r];
    const std::string replica = "replica " + std::to_string(r);
    if (config.run.box_moves == 0) {
      require(c.box[2 * r] == info.box_x && c.box[2 * r + 1] == info.box_y, "checkpoint/box",
              replica + ": not the replica table's box, and the stored config has no box moves");
      require(c.box_step[r] == 0, "checkpoint/box_step", replica + ": not 0 without box moves");
      continue;
    }
    require(c.box[2 * r] >= info.box_floor_x() && c.box[2 * r + 1] >= info.box_floor_y(), "checkpoint/box",
            replica + ": below the box floor (starting side over starting link length)");
    require(c.box_step[r] >= kMinBoxLogAreaStep && c.box_step[r] <= kMaxBoxLogAreaStep, "checkpoint/box_step",
            replica + ": outside [1e-6, 0.018]");
    require(config.run.tune_box_step || c.box_step[r] == config.run.box_step, "checkpoint/box_step",
            replica + ": not the stored config's run.box_step (run.tune_box_step is false)");
  }
  // Every sample's A_p: the box's own without box moves; at or above the floor's with them; and a
  // plain run's sample at the checkpoint step is the checkpoint's box. (The message is built only
  // for a failure: files hold up to S x R = 1e8 samples.)
  {
    const std::size_t R = record.replicas.size(), S = record.series.samples();
    const std::vector<double>& area = record.series.column("projected_area");
    for (std::size_t i = 0; i < S && area.size() == S * R; ++i)
      for (std::size_t r = 0; r < R; ++r) {
        const ReplicaInfo& info = record.replicas[r];
        const double a = area[i * R + r];
        const char* fault = config.run.box_moves == 0
                                ? (a == info.box_x * info.box_y
                                       ? nullptr
                                       : "not the box's area, and the stored config has no box moves")
                            : a < info.box_floor_x() * info.box_floor_y() ? "below the box floor's area"
                            : record.staged.windows == 0 && record.series.step[i] == c.step &&
                                    c.box.size() == 2 * R && a != c.box[2 * r] * c.box[2 * r + 1]
                                ? "the sample at the checkpoint step is not the checkpoint's box"
                                : nullptr;
        if (fault)
          require(false, "series/projected_area",
                  "row " + std::to_string(i) + ", replica " + std::to_string(r) + ": " + fault);
      }
  }
  require(record.chain.vertex_count == config.membrane.nx * config.membrane.ny, "checkpoint/positions",
          std::to_string(record.chain.vertex_count) + " vertices, the stored config gives nx * ny = " +
              std::to_string(config.membrane.nx * config.membrane.ny));
}

namespace {

// P(H): each production sample bins every vertex once; the spectrum has a frame per sample.
void check_histogram_counts(const RunRecord& record) {
  const std::size_t R = record.replicas.size();
  const std::int64_t samples = production_samples(record.series), N = record.chain.vertex_count;
  // Each production sample bins every vertex once (below, inside or above the edges).
  for (std::size_t r = 0; r < R; ++r) {
    // Each part at most the whole before any sum (a sum of stored counts must not overflow).
    std::vector<std::int64_t> parts{record.curvature_outside[2 * r], record.curvature_outside[2 * r + 1]};
    for (int b = 0; b < record.curvature_bins; ++b)
      parts.push_back(record.curvature_counts[r * record.curvature_bins + b]);
    std::int64_t binned = 0;
    for (std::int64_t part : parts) {
      require(part <= samples * N, "curvature_histogram/counts",
              "replica " + std::to_string(r) + ": a bin holds " + std::to_string(part) +
                  " vertices, more than " + std::to_string(samples) + " production samples of " +
                  std::to_string(N));
      binned += part;
    }
    require(binned == samples * N, "curvature_histogram/counts",
            "replica " + std::to_string(r) + " bins " + std::to_string(binned) + " vertices, " +
                std::to_string(samples) + " production samples of " + std::to_string(N) + " give " +
                std::to_string(samples * N));
  }
  for (std::size_t r = 0; r < record.spectrum.size() && record.spectrum_q_max > 0; ++r)
    require(record.spectrum[r].frames == samples, "spectrum/frames",
            "replica " + std::to_string(r) + " has " + std::to_string(record.spectrum[r].frames) +
                " frames, " + std::to_string(samples) + " production samples");
}

void check_widom_counts(const RunRecord& record) {
  // Widom: every sample inserts K test fields into each replica that samples (with staged
  // insertion, the rows of window 0); the classes split the overall count.
  const WidomSettings& w = record.widom_settings;
  const std::int64_t K = w.insertions,
                     blocks = w.block_samples > 0 ? record.widom_samples / w.block_samples : 0;
  require(record.widom_samples <= record.total_steps, "widom", "more samples than steps");
  for (std::size_t r = 0; r < record.widom.size(); ++r) {
    const WidomRecord& wr = record.widom[r];
    check_log_sum_exp(wr.total, "widom/accumulators", r);
    check_log_sum_exp(wr.current_block, "widom/current_block", r);
    for (const WidomAccumulator& b : wr.blocks) check_log_sum_exp(b, "widom/blocks", r);
    // The completed blocks and the current one hold every insertion of the accumulators.
    WidomAccumulator block_sum = wr.current_block;
    for (const WidomAccumulator& b : wr.blocks) {
      block_sum.overall.merge(b.overall);
      block_sum.planar.merge(b.planar);
      block_sum.tubular.merge(b.tubular);
    }
    require(same_sums(block_sum.overall, wr.total.overall) && same_sums(block_sum.planar, wr.total.planar) &&
                same_sums(block_sum.tubular, wr.total.tubular),
            "widom/blocks",
            "replica " + std::to_string(r) + ": the blocks do not add up to the accumulators");
    const bool samples_here = record.replicas[r].window <= 0;
    const std::int64_t expected = samples_here ? record.widom_samples * K : 0;
    const std::string replica = "replica " + std::to_string(r);
    require(wr.total.overall.insertions == expected, "widom/accumulators/insertions",
            replica + ": " + std::to_string(wr.total.overall.insertions) + " insertions, " +
                std::to_string(record.widom_samples) + " samples of " + std::to_string(K) + " give " +
                std::to_string(expected));
    // Every part at most the whole before any sum (sums of stored counts must not overflow).
    std::vector<std::int64_t> parts{wr.total.planar.insertions, wr.total.tubular.insertions,
                                    wr.current_block.overall.insertions};
    for (const WidomEstimate& e : wr.total.by_curvature) parts.push_back(e.insertions);
    for (const WidomAccumulator& b : wr.blocks) parts.push_back(b.overall.insertions);
    for (std::int64_t part : parts)
      require(part <= expected, "widom/accumulators/insertions",
              replica + ": a count of " + std::to_string(part) + " insertions, more than the " +
                  std::to_string(expected) + " it is part of");
    require(wr.total.planar.insertions + wr.total.tubular.insertions == wr.total.overall.insertions,
            "widom/accumulators/insertions", replica + ": the planar and tubular counts do not add up");
    std::int64_t binned = 0;
    for (const WidomEstimate& e : wr.total.by_curvature) binned += e.insertions;
    require(binned <= wr.total.overall.insertions, "widom/accumulators/insertions",
            replica + ": more binned insertions than insertions");
    require(static_cast<std::int64_t>(wr.blocks.size()) == blocks, "widom/blocks",
            replica + ": " + std::to_string(wr.blocks.size()) + " blocks, " +
                std::to_string(record.widom_samples) + " samples of " + std::to_string(w.block_samples) +
                " per block give " + std::to_string(blocks));
    std::int64_t in_blocks = wr.current_block.overall.insertions;
    for (const WidomAccumulator& b : wr.blocks) in_blocks += b.overall.insertions;
    require(in_blocks == wr.total.overall.insertions, "widom/blocks",
            replica + ": the blocks hold other insertions than the accumulators");
  }
}

void check_move_counts(const RunRecord& record) {
  const std::size_t R = record.replicas.size();
  const ChainState& c = record.chain;
  const std::int64_t N = c.vertex_count;
  // Cumulative move counters: acceptances never exceed attempts, and the counts kept at the start
  // of the tuning window and at the last sample never exceed the current ones.
  const std::size_t C = record.move_counter_names.size();
  for (std::size_t k = 0; k < C; ++k) {
    const std::string& name = record.move_counter_names[k];
    const std::string suffix = "_accepts";
    std::size_t attempts = C;
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      for (std::size_t j = 0; j < C; ++j)
        if (record.move_counter_names[j] == name.substr(0, name.size() - suffix.size()) + "_attempts")
          attempts = j;
    for (std::size_t r = 0; r < R; ++r) {
      const std::int64_t now = c.move_counts[r * C + k];
      // A step tries at most 3N of any move (N vertex moves, 3N flips and link picks), one host move
      // per field and at most 100 teleports or undulation moves.
      require(now <= c.step * (3 * N + c.max_proteins + 100), "checkpoint/move_counts",
              "replica " + std::to_string(r) + ": " + std::to_string(now) + " " + name + " in " +
                  std::to_string(c.step) + " steps");
      require(attempts == C || now <= c.move_counts[r * C + attempts], "checkpoint/move_counts",
              "replica " + std::to_string(r) + ": more " + name + " than attempts");
      require(c.window_counts[r * C + k] <= now && c.sample_counts[r * C + k] <= now,
              "checkpoint/window_counts",
              "replica " + std::to_string(r) + ": " + name + " above the current count");
    }
  }
}

// Exchange attempts, accepts and round trips against the exchange events.
void check_exchange_counts(const RunRecord& record) {
  const ChainState& c = record.chain;
  const StagedRecord& s = record.staged;
  // At most one exchange attempt per neighbour pair and exchange event; a round trip takes two.
  const std::int64_t events = s.exchange_interval > 0 ? c.step / s.exchange_interval + 1 : 0;
  for (std::size_t i = 0; i < s.accepts.size(); ++i) {
    require(s.attempts[i] <= events, "staged/exchange_attempts",
            std::to_string(s.attempts[i]) + " attempts, more than the " + std::to_string(events) +
                " exchange events");
    require(s.accepts[i] <= s.attempts[i], "staged/exchange_accepts", "more accepts than attempts");
  }
  for (std::int64_t trips : s.round_trips)
    require(
        trips <= events, "staged/round_trips",
        std::to_string(trips) + " round trips, more than the " + std::to_string(events) + " exchange events");
  // A round trip in production takes its replica down through at least K - 1 accepted swaps (the
  // way up may have begun before), each moving two replicas: trips (K - 1) <= 2 swaps.
  for (std::size_t l = 0; s.windows > 1 && (l + 1) * s.windows <= s.round_trips.size(); ++l) {
    std::int64_t trips = 0, swaps = 0;
    for (int k = 0; k < s.windows; ++k) trips += s.round_trips[l * s.windows + k];
    for (int k = 0; k + 1 < s.windows; ++k) swaps += s.accepts[l * (s.windows - 1) + k];
    require(trips * (s.windows - 1) <= 2 * swaps, "staged/round_trips",
            "ladder " + std::to_string(l) + ": " + std::to_string(trips) + " round trips from " +
                std::to_string(swaps) + " accepted swaps");
  }
}

// The staged samples against the ladders: shares of N vertices, one window per member, the
// crossings of each window boundary, the ladder state at the checkpoint step.
void check_staged_samples(const RunRecord& record) {
  const std::size_t R = record.replicas.size();
  const ChainState& c = record.chain;
  const std::int64_t N = c.vertex_count;
  const StagedRecord& s = record.staged;
  // The tubular share of a staged sample counts vertices: a multiple of 1/N.
  for (std::size_t j = 0; j < s.tubular_fraction.size(); ++j) {
    const double count = s.tubular_fraction[j] * static_cast<double>(N);
    require(std::abs(count - std::round(count)) <= 1e-6, "staged/tubular_fraction",
            "index " + std::to_string(j) + ": " + std::to_string(s.tubular_fraction[j]) + " is no share of " +
                std::to_string(N) + " vertices");
  }
  // At every staged sample the members of a ladder hold its K windows, one each.
  const std::size_t windows = s.windows;
  for (std::size_t i = 0; i < s.samples() && windows > 0; ++i)
    for (std::size_t l = 0; l * windows < s.members.size(); ++l) {
      std::vector<char> held(windows, 0);
      for (std::size_t k = 0; k < windows; ++k) {
        const int w = s.window[i * R + s.members[l * windows + k]];
        require(!held[w], "staged/window",
                "sample " + std::to_string(i) + ": two replicas of ladder " + std::to_string(l) +
                    " in window " + std::to_string(w));
        held[w] = 1;
      }
    }
  // Every accepted swap across the boundary between windows k and k + 1 moves one replica up
  // across it and one down, and no other swap moves a replica across it: a member in a window
  // <= k at one sample and above k at the next crossed it at least once, so the crossings
  // between production samples (the counters start with production) up to the checkpoint bound
  // exchange_accepts from below.
  // One pass over the samples: a member that rose from window w to w' crossed boundaries w .. w' - 1.
  for (std::size_t l = 0; windows > 1 && l * windows < s.members.size(); ++l) {
    std::vector<std::int64_t> crossings(windows - 1, 0);
    for (std::size_t i = 0; i + 1 < s.samples() && s.step[i + 1] <= c.step; ++i)
      for (std::size_t j = 0; j < windows && s.step[i] > record.equilibration_steps; ++j) {
        const int member = s.members[l * windows + j];
        for (int k = s.window[i * R + member]; k < s.window[(i + 1) * R + member]; ++k) ++crossings[k];
      }
    for (std::size_t k = 0; k + 1 < windows; ++k)
      require(crossings[k] <= s.accepts[l * (windows - 1) + k], "staged/exchange_accepts",
              "ladder " + std::to_string(l) + ", windows " + std::to_string(k) + "-" + std::to_string(k + 1) +
                  ": " + std::to_string(s.accepts[l * (windows - 1) + k]) +
                  " accepted swaps, but the samples show " + std::to_string(crossings[k]) + " crossings");
  }
  // A sample at the checkpoint step is taken after that step's exchange (run_driver's action
  // order): its windows are the checkpoint's ladder state, replica_of_window inverted.
  for (std::size_t i = 0; windows > 0 && i < s.samples(); ++i) {
    if (s.step[i] != c.step) continue;
    for (std::size_t l = 0; l * windows < s.replica_of_window.size(); ++l)
      for (std::size_t k = 0; k < windows; ++k) {
        const int r = s.replica_of_window[l * windows + k];
        require(s.window[i * R + r] == int(k), "staged/replica_of_window",
                "ladder " + std::to_string(l) + ", window " + std::to_string(k) + ": replica " +
                    std::to_string(r) + ", but the sample at the checkpoint step puts it in window " +
                    std::to_string(s.window[i * R + r]));
      }
  }
}

}  // namespace

void check_record_counts(const RunRecord& record) {
  check_histogram_counts(record);
  check_widom_counts(record);
  check_move_counts(record);
  check_exchange_counts(record);
  check_staged_samples(record);
}

void check_checkpoint_state(const RunRecord& record) {
  const ChainState& c = record.chain;
  const std::size_t N = c.vertex_count, P = c.max_proteins;
  const bool staged = record.staged.windows > 0;
  for (int r = 0; r < c.replica_count; ++r) {
    const ReplicaInfo& info = record.replicas[r];
    const std::string replica = "replica " + std::to_string(r);
    Mesh mesh;
    mesh.box.length = {info.box_x, info.box_y};
    if (!c.box.empty()) mesh.box.length = {c.box[2 * r], c.box[2 * r + 1]};  // the box now (format 4)
    mesh.box.periodic = {true, true};
    mesh.positions.resize(N);
    mesh.rings.resize(N);
    for (std::size_t v = 0; v < N; ++v) {
      for (int k = 0; k < 3; ++k) mesh.positions[v][k] = c.positions[(r * N + v) * 3 + k];
      bool padded = false;
      for (int j = 0; j < kMaxDegree; ++j) {
        const int u = c.neighbors[(r * N + v) * kMaxDegree + j];
        require(!(padded && u >= 0), "checkpoint/neighbors",
                replica + ": vertex " + std::to_string(v) + ": a neighbour after the -1 padding");
        padded = padded || u < 0;
        if (u >= 0) mesh.rings[v].push_back(u);
      }
    }
    TopologyRules rules;
    rules.check_tethers = true;  // the sampler's bounds (SamplerSettings: 1 < l^2 < 3)
    const TopologyReport report = validate_topology(mesh, rules);
    require(report.ok(), "checkpoint/positions, neighbors",
            replica + ": not a valid membrane (" + (report.problems.empty() ? "" : report.problems.front()) +
                ")");
    const int fields = info.protein_count + (staged ? 1 : 0);
    require(c.protein_count[r] == fields, "checkpoint/protein_count",
            replica + ": " + std::to_string(c.protein_count[r]) + " fields, its row gives " +
                std::to_string(fields));
    std::set<int> hosts;
    for (std::size_t k = 0; k < P; ++k) {
      const int v = c.protein_vertex[r * P + k];
      const bool counted = static_cast<int>(k) < c.protein_count[r];
      require(counted ? v >= 0 : v == -1, "checkpoint/protein_vertex",
              replica + ": slot " + std::to_string(k) + (counted ? " has no vertex" : " is not padding"));
      if (counted)
        require(hosts.insert(v).second, "checkpoint/protein_vertex",
                replica + ": two fields on vertex " + std::to_string(v));
    }
  }
}

}  // namespace memtube
