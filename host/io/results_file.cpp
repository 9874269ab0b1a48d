#include "memtube/results_file.hpp"

#include <sys/stat.h>
#include "memtube/undulation_spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <utility>

#include "hdf5_io.hpp"
#include "memtube/autocorrelation.hpp"
#include "memtube/curvature_histogram.hpp"
#include "memtube/run_config.hpp"
#include "memtube/sampler_settings.hpp"
#include "memtube/series_observables.hpp"
#include "record_consistency.hpp"
#include "results_layout.hpp"

namespace memtube {

using hdf5::Location;

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// A damaged or inconsistent results file: refused with the dataset and what is wrong, before any
// array is indexed.
void require(bool ok, const std::string& dataset, const std::string& what) {
  if (!ok) throw std::runtime_error("damaged results file: " + dataset + ": " + what);
}

std::string count_text(std::size_t n) { return std::to_string(n); }

template <class T>
bool all_finite(const std::vector<T>& v) {
  for (const T& x : v)
    if (!std::isfinite(static_cast<double>(x))) return false;
  return true;
}

const WidomEstimate& estimate_of(const WidomAccumulator& a, int slot) {
  if (slot == 0) return a.overall;
  if (slot == 1) return a.planar;
  if (slot == 2) return a.tubular;
  return a.by_curvature[slot - 3];
}
WidomEstimate& estimate_of(WidomAccumulator& a, int slot) {
  return const_cast<WidomEstimate&>(estimate_of(static_cast<const WidomAccumulator&>(a), slot));
}

// Raw accumulator state (exactly what resuming needs): five arrays over (accumulators, slots).
struct RawEstimates {
  std::vector<double> log_max, scaled_sum, squared_log_max, squared_scaled_sum;
  std::vector<std::int64_t> insertions;

  void append(const WidomEstimate& e) {
    log_max.push_back(e.weights.max());
    scaled_sum.push_back(e.weights.scaled_sum());
    squared_log_max.push_back(e.squared_weights.max());
    squared_scaled_sum.push_back(e.squared_weights.scaled_sum());
    insertions.push_back(e.insertions);
  }
  WidomEstimate at(std::size_t i) const {
    WidomEstimate e;
    e.weights = LogSumExp::from_parts(log_max[i], scaled_sum[i]);
    e.squared_weights = LogSumExp::from_parts(squared_log_max[i], squared_scaled_sum[i]);
    e.insertions = insertions[i];
    return e;
  }
  void write(const Location& g, const std::vector<hsize_t>& dims) const {
    g.write("log_weight_max", log_max, dims);
    g.write("scaled_weight_sum", scaled_sum, dims);
    g.write("log_squared_weight_max", squared_log_max, dims);
    g.write("scaled_squared_weight_sum", squared_scaled_sum, dims);
    g.write("insertions", insertions, dims);
  }
  static RawEstimates read(const Location& g) {
    return {g.read<double>("log_weight_max"), g.read<double>("scaled_weight_sum"),
            g.read<double>("log_squared_weight_max"), g.read<double>("scaled_squared_weight_sum"),
            g.read<std::int64_t>("insertions")};
  }
};

template <class T, class F>
std::vector<T> column(const std::vector<ReplicaInfo>& replicas, F&& f) {
  std::vector<T> out;
  for (const auto& r : replicas) out.push_back(static_cast<T>(f(r)));
  return out;
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? std::nan("") : s / v.size();
}
double std_of(const std::vector<double>& v) {
  if (v.size() < 2) return std::nan("");
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

void write_widom(const Location& file, const RunRecord& record) {
  const Location g = file.create_group("widom");
  const WidomSettings& s = record.widom_settings;
  g.set_attribute("interval", std::int64_t(s.interval));
  g.set_attribute("insertions_per_sample", std::int64_t(s.insertions));
  g.set_attribute("curvature_cut", s.curvature_cut);
  g.set_attribute("block_samples", std::int64_t(s.block_samples));
  g.set_attribute("samples", record.widom_samples);
  const hsize_t R = record.widom.size(), slots = 3 + s.histogram_bins;
  std::vector<double> edges;
  for (int b = 0; b <= s.histogram_bins; ++b)
    edges.push_back(s.histogram_min + (s.histogram_max - s.histogram_min) * b / s.histogram_bins);
  g.write("curvature_edges", edges);

  RawEstimates total, current, blocks;
  for (const auto& w : record.widom) {
    for (hsize_t k = 0; k < slots; ++k) total.append(estimate_of(w.total, k));
    for (int k = 0; k < 3; ++k) current.append(estimate_of(w.current_block, k));
  }
  const hsize_t block_count = R > 0 ? record.widom.front().blocks.size() : 0;
  for (hsize_t b = 0; b < block_count; ++b)
    for (const auto& w : record.widom)
      for (int k = 0; k < 3; ++k) blocks.append(estimate_of(w.blocks[b], k));
  total.write(g.create_group("accumulators"), {R, slots});
  current.write(g.create_group("current_block"), {R, 3});
  blocks.write(g.create_group("blocks"), {block_count, R, 3});

  // Derived estimates per replica and per point.
  const char* names[3] = {"ex", "p", "t"};
  std::vector<double> by_curvature;
  for (const auto& w : record.widom)
    for (int b = 0; b < s.histogram_bins; ++b)
      by_curvature.push_back(w.total.by_curvature[b].excess_chemical_potential());
  g.write("mu_by_curvature", by_curvature, {R, hsize_t(s.histogram_bins)});
  for (int k = 0; k < 3; ++k) {
    std::vector<double> mu, error, ess;
    std::vector<std::int64_t> insertions;
    std::vector<std::vector<double>> per_point(record.point_count);
    for (std::size_t r = 0; r < R; ++r) {
      const WidomSummary summary = summarize_widom(record.widom[r], static_cast<WidomKind>(k));
      mu.push_back(summary.mu);
      error.push_back(summary.block_error);
      ess.push_back(summary.effective_sample_size);
      insertions.push_back(summary.insertions);
      if (std::isfinite(summary.mu)) per_point[record.replicas[r].point].push_back(summary.mu);
    }
    const std::string n = names[k];
    g.write("mu_" + n, mu);
    g.write("mu_" + n + "_block_error", error);
    g.write("ess_" + n, ess);
    g.write("insertions_" + n, insertions);
    std::vector<double> point_mean, point_std;
    for (const auto& values : per_point) {
      point_mean.push_back(mean_of(values));
      point_std.push_back(std_of(values));
    }
    g.write("point_mu_" + n + "_mean", point_mean);
    g.write("point_mu_" + n + "_std", point_std);
  }
}

void read_widom(const Location& file, RunRecord& record) {
  const Location g = file.open_group("widom");
  WidomSettings& s = record.widom_settings;
  s.interval = static_cast<int>(g.integer_attribute("interval"));
  s.insertions = static_cast<int>(g.integer_attribute("insertions_per_sample"));
  s.curvature_cut = g.real_attribute("curvature_cut");
  s.block_samples = static_cast<int>(g.integer_attribute("block_samples"));
  record.widom_samples = g.integer_attribute("samples");
  const auto edges = g.read<double>("curvature_edges");
  // Before front() and back(): an empty edge list crashed every reader.
  require(edges.size() >= 2 && edges.size() <= 100001 && all_finite(edges) && edges.back() > edges.front(),
          "widom/curvature_edges", count_text(edges.size()) + " edges");
  s.histogram_bins = static_cast<int>(edges.size()) - 1;
  s.histogram_min = edges.front();
  s.histogram_max = edges.back();
  const std::size_t R = record.replicas.size(), slots = 3 + s.histogram_bins;
  const RawEstimates total = RawEstimates::read(g.open_group("accumulators"));
  const RawEstimates current = RawEstimates::read(g.open_group("current_block"));
  const Location blocks_group = g.open_group("blocks");
  const RawEstimates blocks = RawEstimates::read(blocks_group);
  const auto block_dims = blocks_group.dims("insertions");
  require(s.block_samples >= 1 && s.interval >= 1 && s.insertions >= 0 && record.widom_samples >= 0 &&
              std::isfinite(s.curvature_cut),
          "widom", "attributes out of range");
  // Types, shapes and log-sum-exp states (a maximum, -inf when empty; a scaled sum >= 0) are the
  // layout's; the block count comes from the blocks' first axis.
  require(block_dims.size() == 3 || (block_dims.size() == 1 && block_dims[0] == 0), "widom/blocks",
          "expected (blocks, replicas, 3)");
  const std::size_t block_count = block_dims.size() == 3 ? block_dims[0] : 0;
  for (const auto* e : {&total, &current, &blocks})
    require(e->log_max.size() == e->insertions.size(), "widom", "accumulator arrays of different lengths");
  require(total.insertions.size() == R * slots && current.insertions.size() == R * 3 &&
              blocks.insertions.size() == block_count * R * 3,
          "widom/accumulators", "not (replicas, slots)");
  record.widom.assign(R, WidomRecord{WidomAccumulator(s), {}, WidomAccumulator(s)});
  for (std::size_t r = 0; r < R; ++r) {
    auto& w = record.widom[r];
    for (std::size_t k = 0; k < slots; ++k) estimate_of(w.total, k) = total.at(r * slots + k);
    for (int k = 0; k < 3; ++k) estimate_of(w.current_block, k) = current.at(r * 3 + k);
    for (std::size_t b = 0; b < block_count; ++b) {
      WidomAccumulator block(s);
      for (int k = 0; k < 3; ++k) estimate_of(block, k) = blocks.at((b * R + r) * 3 + k);
      w.blocks.push_back(block);
    }
  }
}

void write_spectrum(const Location& file, const RunRecord& record) {
  const Location g = file.create_group("spectrum");
  g.set_attribute("q_max", record.spectrum_q_max);
  std::vector<std::int64_t> offsets{0}, frames;
  std::vector<int> n, m;
  std::vector<double> qx, qy, q, hh, h_h0, h0h0, hh_sum, h_h0_sum, h0h0_sum;
  for (const auto& s : record.spectrum) {
    offsets.push_back(offsets.back() + static_cast<std::int64_t>(s.q.size()));
    frames.push_back(s.frames);
    for (std::size_t i = 0; i < s.q.size(); ++i) {
      n.push_back(s.q[i].n);
      m.push_back(s.q[i].m);
      qx.push_back(s.q[i].qx);
      qy.push_back(s.q[i].qy);
      q.push_back(s.q[i].q);
      hh_sum.push_back(s.hh[i]);
      h_h0_sum.push_back(s.h_h0[i]);
      h0h0_sum.push_back(s.h0h0[i]);
      const double f = s.frames > 0 ? 1.0 / s.frames : std::nan("");
      hh.push_back(s.hh[i] * f);
      h_h0.push_back(s.h_h0[i] * f);
      h0h0.push_back(s.h0h0[i] * f);
    }
  }
  g.write("offsets", offsets);
  g.write("frames", frames);
  g.write("n", n);
  g.write("m", m);
  g.write("qx", qx);
  g.write("qy", qy);
  g.write("q", q);
  g.write("hh", hh);
  g.write("h_h0", h_h0);
  g.write("h0h0", h0h0);
  g.write("hh_sum", hh_sum);
  g.write("h_h0_sum", h_h0_sum);
  g.write("h0h0_sum", h0h0_sum);
}

void read_spectrum(const Location& file, RunRecord& record) {
  const Location g = file.open_group("spectrum");
  record.spectrum_q_max = g.real_attribute("q_max");
  const auto offsets = g.read<std::int64_t>("offsets");
  const auto frames = g.read<std::int64_t>("frames");
  const auto n = g.read<int>("n"), m = g.read<int>("m");
  const auto qx = g.read<double>("qx"), qy = g.read<double>("qy"), q = g.read<double>("q");
  const auto hh = g.read<double>("hh_sum"), h_h0 = g.read<double>("h_h0_sum"),
             h0h0 = g.read<double>("h0h0_sum");
  const std::size_t K = q.size(), R = record.replicas.size();
  require(offsets.size() == R + 1, "spectrum/offsets",
          count_text(offsets.size()) + " entries for " + count_text(R) + " replicas");
  require(frames.size() == R, "spectrum/frames",
          count_text(frames.size()) + " entries for " + count_text(R) + " replicas");
  require(n.size() == K && m.size() == K && qx.size() == K && qy.size() == K && hh.size() == K &&
              h_h0.size() == K && h0h0.size() == K,
          "spectrum", "mode arrays of different lengths");
  require(offsets.front() == 0 && offsets.back() == static_cast<std::int64_t>(K), "spectrum/offsets",
          "must run from 0 to the mode count " + count_text(K));
  for (std::size_t r = 0; r + 1 < offsets.size(); ++r)
    require(offsets[r] <= offsets[r + 1], "spectrum/offsets", "not increasing");
  for (auto f : frames) require(f >= 0, "spectrum/frames", "negative frame count");
  // The config's range (output.spectrum_q_max in [0, 10]): the modes below are listed from it.
  require(std::isfinite(record.spectrum_q_max) && record.spectrum_q_max >= 0 && record.spectrum_q_max <= 10,
          "spectrum", "q_max out of range");
  record.spectrum.clear();
  for (std::size_t r = 0; r + 1 < offsets.size(); ++r) {
    // The modes are those of the replica's box and q_max, exactly: a resumed run indexes its
    // transform grid with n and m (a mode out of the grid would write out of bounds).
    const ReplicaInfo& info = record.replicas[r];
    const std::vector<WaveVector> expected =
        record.spectrum_q_max > 0
            ? wave_vectors(Box{{info.box_x, info.box_y}, {true, true}}, record.spectrum_q_max)
            : std::vector<WaveVector>{};
    require(offsets[r + 1] - offsets[r] == static_cast<std::int64_t>(expected.size()), "spectrum/offsets",
            "replica " + count_text(r) + " holds " + std::to_string(offsets[r + 1] - offsets[r]) +
                " modes, its box and q_max give " + count_text(expected.size()));
    for (std::size_t k = 0; k < expected.size(); ++k) {
      const std::size_t i = static_cast<std::size_t>(offsets[r]) + k;
      const WaveVector& w = expected[k];
      const bool same = n[i] == w.n && m[i] == w.m && std::abs(qx[i] - w.qx) <= 1e-9 * (1 + std::abs(w.qx)) &&
                        std::abs(qy[i] - w.qy) <= 1e-9 * (1 + std::abs(w.qy)) &&
                        std::abs(q[i] - w.q) <= 1e-9 * (1 + w.q);
      require(same, "spectrum/n, m, qx, qy, q",
              "mode " + count_text(i) + " is not mode " + count_text(k) + " of replica " + count_text(r) +
                  "'s box");
      require(std::isfinite(hh[i]) && hh[i] >= 0 && std::isfinite(h0h0[i]) && h0h0[i] >= 0 &&
                  std::isfinite(h_h0[i]),
              "spectrum/hh_sum, h_h0_sum, h0h0_sum", "mode " + count_text(i) + ": not a sum of squares");
    }
    SpectrumAccumulator s;
    s.reference_area = info.box_x * info.box_y;
    s.frames = frames[r];
    for (auto i = offsets[r]; i < offsets[r + 1]; ++i) {
      s.q.push_back({n[i], m[i], qx[i], qy[i], q[i]});
      s.hh.push_back(hh[i]);
      s.h_h0.push_back(h_h0[i]);
      s.h0h0.push_back(h0h0[i]);
    }
    record.spectrum.push_back(std::move(s));
  }
}

// series/: step, production and one (samples, R) dataset per series observable the run records;
// also the layout of a history segment's series.
void write_series(const Location& file, const TimeSeries& s, hsize_t R, Real test_area_epsilon,
                  int format_version) {
  const Location g = file.create_group("series");
  const std::vector<hsize_t> dims{s.samples(), R};
  g.write("step", s.step);
  g.write("production", s.production);
  if (test_area_epsilon > 0) g.set_attribute("test_area_epsilon", static_cast<double>(test_area_epsilon));
  const auto& table = series_observables();
  for (std::size_t k = 0; k < table.size(); ++k)
    if (records(table[k], test_area_epsilon, format_version))
      g.write(table[k].name, s.column(table[k].name), dims);
}

// Reads series/ with every column checked against the sample count; the steps are checked once
// the whole series (segments and inline rows) is assembled (check_series_steps). Sets
// test_area_epsilon when the series holds test-area samples.
TimeSeries read_series(const Location& file, std::size_t R, Real& test_area_epsilon, int format_version) {
  const Location g = file.open_group("series");
  TimeSeries s;
  s.step = g.read<std::int64_t>("step");
  s.production = g.read<int>("production");
  const std::size_t S = s.step.size();
  require(s.production.size() == S, "series/production",
          count_text(s.production.size()) + " for " + count_text(S) + " samples");
  const auto& table = series_observables();
  bool test_area = H5Aexists(g.id(), "test_area_epsilon") > 0;
  for (const SeriesObservable& o : table) test_area = test_area || (o.needs_test_area && g.has(o.name));
  if (test_area) {
    test_area_epsilon = g.real_attribute("test_area_epsilon");
    require(test_area_epsilon > 0 && test_area_epsilon <= kMaxTestAreaEpsilon, "series/test_area_epsilon",
            "out of range");
  }
  s.columns.resize(table.size());
  for (std::size_t k = 0; k < table.size(); ++k) {
    if (!records(table[k], test_area ? test_area_epsilon : 0, format_version)) continue;
    const std::string name = table[k].name;
    require(g.has(name), "series/" + name, "missing");
    s.columns[k] = g.read<double>(name);
    require(s.columns[k].size() == S * R, "series/" + name,
            "a (samples, replicas) array holds " + count_text(s.columns[k].size()) + " values, not " +
                count_text(S * R));
  }
  return s;
}

void check_series_steps(const RunRecord& record) {
  const TimeSeries& s = record.series;
  for (std::size_t i = 0; i < s.samples(); ++i) {
    require(s.step[i] >= 0 && s.step[i] <= record.total_steps && (i == 0 || s.step[i] > s.step[i - 1]),
            "series/step", "steps must increase within [0, total_steps]");
    require(s.production[i] == (s.step[i] > record.equilibration_steps ? 1 : 0), "series/production",
            "disagrees with the steps and equilibration_steps");
  }
  const auto& table = series_observables();
  for (std::size_t k = 0; k < table.size(); ++k)
    if (records(table[k], record.test_area_epsilon, record.format_version))
      require(s.column(table[k].name).size() == s.samples() * record.replicas.size(),
              std::string("series/") + table[k].name, "present in only part of the series");
}

template <class T>
void append_to(std::vector<T>& to, const std::vector<T>& from) {
  to.insert(to.end(), from.begin(), from.end());
}

void append_series(TimeSeries& to, const TimeSeries& from) {
  append_to(to.step, from.step);
  append_to(to.production, from.production);
  for (const SeriesObservable& o : series_observables()) append_to(to.column(o.name), from.column(o.name));
}

// The test-field samples of staged insertion: step (S), the rest (S, R).
void write_staged_samples(const Location& g, const StagedRecord& s, hsize_t R) {
  const hsize_t S = s.samples();
  g.write("step", s.step);
  g.write("window", s.window, {S, R});
  g.write("a", s.a, {S, R});
  g.write("b", s.b, {S, R});
  g.write("host_curvature", s.host_curvature, {S, R});
  g.write("tubular_fraction", s.tubular_fraction, {S, R});
}

// Reads the samples into `s`, checked against R and the window count s.windows.
void read_staged_samples(const Location& g, StagedRecord& s, std::size_t R) {
  s.step = g.read<std::int64_t>("step");
  s.window = g.read<int>("window");
  s.a = g.read<double>("a");
  s.b = g.read<double>("b");
  s.host_curvature = g.read<double>("host_curvature");
  s.tubular_fraction = g.read<double>("tubular_fraction");
  const std::size_t S = s.step.size();
  if (s.window.size() != S * R || s.a.size() != S * R || s.b.size() != S * R ||
      s.host_curvature.size() != S * R || s.tubular_fraction.size() != S * R)
    throw std::runtime_error("staged/sample arrays are inconsistent");
  for (int w : s.window)
    if (w < 0 || w >= s.windows) throw std::runtime_error("staged/window is inconsistent");
  for (const auto* values : {&s.a, &s.b, &s.host_curvature, &s.tubular_fraction})
    for (double v : *values)
      if (!std::isfinite(v)) throw std::runtime_error("staged/sample values are not finite");
}

// Moves the sample arrays of `from` into `to` (the ladders stay); `from` keeps no samples.
void move_staged_samples(StagedRecord& to, StagedRecord& from) {
  to.step = std::exchange(from.step, {});
  to.window = std::exchange(from.window, {});
  to.a = std::exchange(from.a, {});
  to.b = std::exchange(from.b, {});
  to.host_curvature = std::exchange(from.host_curvature, {});
  to.tubular_fraction = std::exchange(from.tubular_fraction, {});
}

void append_staged_samples(StagedRecord& to, const StagedRecord& from) {
  append_to(to.step, from.step);
  append_to(to.window, from.window);
  append_to(to.a, from.a);
  append_to(to.b, from.b);
  append_to(to.host_curvature, from.host_curvature);
  append_to(to.tubular_fraction, from.tubular_fraction);
}

void write_staged(const Location& file, const RunRecord& record) {
  const StagedRecord& s = record.staged;
  if (s.windows == 0) return;
  const Location g = file.create_group("staged");
  const hsize_t L = s.ladders(), K = s.windows, R = record.replicas.size();
  g.set_attribute("windows", std::int64_t(s.windows));
  g.set_attribute("interval", std::int64_t(s.interval));
  g.set_attribute("exchange_interval", std::int64_t(s.exchange_interval));
  g.set_attribute("pilot_steps", s.pilot_steps);
  g.write("lambdas", s.lambdas, {L, K});
  if (!s.pilot_lambdas.empty()) g.write("pilot_lambdas", s.pilot_lambdas, {L, K});
  g.write("members", s.members, {L, K});
  g.write("replica_of_window", s.replica_of_window, {L, K});
  g.write("exchange_attempts", s.attempts, {L, K - 1});
  g.write("exchange_accepts", s.accepts, {L, K - 1});
  g.write("last_end", s.last_end, {L, K});
  g.write("round_trips", s.round_trips, {L, K});
  write_staged_samples(g, s, R);
}

void read_staged(const Location& file, RunRecord& record, bool part) {
  if (!file.has("staged")) return;
  const Location g = file.open_group("staged");
  StagedRecord& s = record.staged;
  s.windows = static_cast<int>(g.integer_attribute("windows"));
  s.interval = static_cast<int>(g.integer_attribute("interval"));
  s.exchange_interval = static_cast<int>(g.integer_attribute("exchange_interval"));
  s.pilot_steps = g.integer_attribute("pilot_steps");
  require(s.interval >= 1 && s.exchange_interval >= 1 && s.pilot_steps >= 0, "staged",
          "interval, exchange_interval or pilot_steps out of range");
  s.lambdas = g.read<double>("lambdas");
  if (g.has("pilot_lambdas")) s.pilot_lambdas = g.read<double>("pilot_lambdas");
  s.members = g.read<int>("members");
  s.replica_of_window = g.read<int>("replica_of_window");
  s.attempts = g.read<std::int64_t>("exchange_attempts");
  s.accepts = g.read<std::int64_t>("exchange_accepts");
  s.last_end = g.read<int>("last_end");
  s.round_trips = g.read<std::int64_t>("round_trips");
  // Every array against the others: a damaged file is refused, never indexed out of range.
  const std::size_t R = record.replicas.size(), K = s.windows;
  auto bad = [&](const std::string& what) {
    throw std::runtime_error("staged/" + what + " is inconsistent");
  };
  if (K < 2 || K > 256 || s.members.size() % K != 0 || s.members.size() != R) bad("windows or members");
  const std::size_t L = s.members.size() / K;
  if (s.lambdas.size() != L * K || s.replica_of_window.size() != L * K || s.last_end.size() != L * K ||
      s.round_trips.size() != L * K || s.attempts.size() != L * (K - 1) || s.accepts.size() != L * (K - 1) ||
      (!s.pilot_lambdas.empty() && s.pilot_lambdas.size() != L * K))
    bad("ladder arrays");
  // Rows are laid out ladder by ladder: row = ladder x K + window, and row r starts as batch replica r
  // (a part's rows start at ladder replicas/ladder[0] of the whole run).
  const int first_ladder = part && R > 0 ? record.replicas[0].ladder : 0;
  for (std::size_t r = 0; r < R; ++r)
    if (record.replicas[r].ladder != first_ladder + static_cast<int>(r / K) ||
        record.replicas[r].window != static_cast<int>(r % K) || s.members[r] != static_cast<int>(r))
      bad("members or replicas/ladder, replicas/window");
  for (std::size_t l = 0; l < L; ++l) {
    std::vector<int> seen;
    for (std::size_t k = 0; k < K; ++k) {
      const int r = s.replica_of_window[l * K + k];
      if (std::find(s.members.begin() + l * K, s.members.begin() + (l + 1) * K, r) ==
              s.members.begin() + (l + 1) * K ||
          std::find(seen.begin(), seen.end(), r) != seen.end())
        bad("replica_of_window");
      seen.push_back(r);
      if (k > 0 && !(s.lambdas[l * K + k] > s.lambdas[l * K + k - 1])) bad("lambdas");
      if ((k == 0 && s.lambdas[l * K] != 0) || (k + 1 == K && s.lambdas[l * K + k] != 1))
        bad("lambdas (ends 0 and 1)");
    }
  }
  read_staged_samples(g, s, R);
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

// Relative names inside the results folder only: never a path elsewhere on the machine.
bool is_local_name(const std::string& f) {
  return !f.empty() && f.front() != '/' && f.find("..") == std::string::npos;
}

// Puts the rows of the segments listed in history/ before the file's own rows, each segment checked
// against its listed row counts and the replica table.
void assemble_history(const Location& file, const std::string& path, RunRecord& record) {
  const Location g = file.open_group("history");
  const std::vector<std::string> files = split_lines(g.read_string("files"));
  const auto series_rows = g.read<std::int64_t>("series_rows");
  const auto staged_rows = g.read<std::int64_t>("staged_rows");
  const auto after_step = g.read<std::int64_t>("after_step"), up_to_step = g.read<std::int64_t>("up_to_step");
  const auto content_hash = g.read<std::int64_t>("content_fnv1a64");
  for (std::size_t n :
       {series_rows.size(), staged_rows.size(), after_step.size(), up_to_step.size(), content_hash.size()})
    require(n == files.size(), "history", count_text(files.size()) + " files, " + count_text(n) + " entries");
  for (std::size_t i = 0; i < files.size(); ++i)
    require(after_step[i] == (i == 0 ? 0 : up_to_step[i - 1]) && up_to_step[i] > after_step[i],
            "history/after_step", "segment " + count_text(i) + " does not start where the previous one ends");
  require(files.empty() || up_to_step.back() >= record.chain.step, "history/up_to_step",
          "the segments end before the checkpoint step");
  const std::size_t R = record.replicas.size();
  TimeSeries series;
  StagedRecord staged;
  staged.windows = record.staged.windows;
  for (std::size_t i = 0; i < files.size(); ++i) {
    require(is_local_name(files[i]) && files[i].find('/') == std::string::npos, "history/files",
            "\"" + files[i] + "\" is not a segment name");
    const std::string segment_path = (std::filesystem::path(history_folder(path)) / files[i]).string();
    std::unique_ptr<Location> segment;
    try {
      // The whole file against the hash listed when it was written: damage anywhere in it (the
      // chunk index included, which HDF5 does not checksum) or another run's segment is refused.
      if (hdf5::file_hash(segment_path) != static_cast<std::uint64_t>(content_hash[i]))
        throw std::runtime_error("its content differs from the one the results file lists");
      segment = std::make_unique<Location>(Location::open_file(segment_path));
    } catch (const std::exception& error) {
      throw std::runtime_error("damaged results file: history segment " + segment_path + " cannot be read (" +
                               error.what() + ")");
    }
    require(segment->has("series") && H5Aexists(segment->id(), "format") > 0 &&
                segment->string_attribute("format") == "memtube-history",
            "history/files", files[i] + " is not a memtube history segment");
    {
      LayoutSymbols symbols{{"R", static_cast<std::int64_t>(R)}};
      if (staged.windows > 0) symbols["M"] = staged.windows;
      check_results_layout(*segment, symbols, "history segment " + files[i] + ": ");
    }
    require(segment->integer_attribute("after_step") == after_step[i] &&
                segment->integer_attribute("up_to_step") == up_to_step[i],
            "history/files", files[i] + " holds other steps than the results file lists");
    // Rows of one kind: inside the segment's steps, as many as the results file lists.
    auto check_rows = [&](const std::vector<std::int64_t>& steps, std::int64_t listed,
                          const std::string& kind) {
      for (std::int64_t step : steps)
        require(step > after_step[i] && step <= up_to_step[i], "history",
                files[i] + ": a row outside its steps");
      require(static_cast<std::int64_t>(steps.size()) == listed, "history/" + kind + "_rows",
              files[i] + " holds " + count_text(steps.size()) + " " + kind + " rows, the file lists " +
                  std::to_string(listed));
    };
    Real epsilon = 0;
    const TimeSeries part = read_series(*segment, R, epsilon, record.format_version);
    check_rows(part.step, series_rows[i], "series");
    require(epsilon == record.test_area_epsilon || part.samples() == 0, "history",
            files[i] + ": test-area epsilon differs from the results file's");
    append_series(series, part);
    StagedRecord part_staged;
    part_staged.windows = staged.windows;
    if (staged.windows > 0 && segment->has("staged"))
      read_staged_samples(segment->open_group("staged"), part_staged, R);
    check_rows(part_staged.step, staged_rows[i], "staged");
    append_staged_samples(staged, part_staged);
  }
  const std::int64_t end = files.empty() ? 0 : up_to_step.back();
  require(record.series.step.empty() || record.series.step.front() > end, "series/step",
          "rows of the results file overlap its last history segment");
  // Staged rows stay inline while the pilot runs, across checkpoints: they follow the last staged
  // row of the segments, not the last segment's end.
  require(
      record.staged.step.empty() || staged.step.empty() || record.staged.step.front() > staged.step.back(),
      "staged/step", "rows of the results file overlap the staged rows of its history segments");
  append_series(series, record.series);
  record.series = std::move(series);
  append_staged_samples(staged, record.staged);
  move_staged_samples(record.staged, staged);
  record.history.clear();
}

}  // namespace

WidomSummary summarize_widom(const WidomRecord& record, WidomKind kind) {
  const int slot = static_cast<int>(kind);
  const WidomEstimate& e = estimate_of(record.total, slot);
  WidomSummary s;
  s.mu = e.excess_chemical_potential();
  s.effective_sample_size = e.effective_sample_size();
  s.insertions = e.insertions;
  std::vector<double> block_mu;
  for (const auto& b : record.blocks) {
    const double mu = estimate_of(b, slot).excess_chemical_potential();
    if (std::isfinite(mu)) block_mu.push_back(mu);
  }
  s.block_error = block_mu.size() >= 2 ? std_of(block_mu) / std::sqrt(double(block_mu.size())) : std::nan("");
  return s;
}

PooledWidom pool_widom(const std::vector<const WidomRecord*>& replicas, WidomKind kind,
                       int bootstrap_samples) {
  const int slot = static_cast<int>(kind);
  PooledWidom p;
  WidomEstimate pooled;
  std::vector<double> own;
  std::vector<const WidomEstimate*> blocks;
  for (const WidomRecord* r : replicas) {
    const WidomEstimate& e = estimate_of(r->total, slot);
    pooled.merge(e);
    const double mu = e.excess_chemical_potential();
    if (std::isfinite(mu)) own.push_back(mu);
    for (const auto& b : r->blocks) blocks.push_back(&estimate_of(b, slot));
  }
  p.mu = pooled.excess_chemical_potential();
  p.effective_sample_size = pooled.effective_sample_size();
  p.insertions = pooled.insertions;
  p.replicas = static_cast<int>(own.size());
  p.replica_spread = own.size() >= 2 ? std_of(own) : std::nan("");
  p.converged = p.effective_sample_size >= kMinConvergedWidomEss;
  std::vector<double> resampled;
  if (blocks.size() >= 2) {
    std::mt19937_64 engine(20080101);
    std::uniform_int_distribution<std::size_t> pick(0, blocks.size() - 1);
    for (int b = 0; b < bootstrap_samples; ++b) {
      WidomEstimate sample;
      for (std::size_t i = 0; i < blocks.size(); ++i) sample.merge(*blocks[pick(engine)]);
      const double mu = sample.excess_chemical_potential();
      if (std::isfinite(mu)) resampled.push_back(mu);
    }
  }
  // Resamples without any weight (all blocks empty of weight) leave the error undefined.
  p.bootstrap_error = resampled.size() >= 2 && resampled.size() == static_cast<std::size_t>(bootstrap_samples)
                          ? std_of(resampled)
                          : std::nan("");
  return p;
}

namespace {

// Provenance: format, versions, seed, lengths, status and the config text.
void write_attributes(const Location& file, const RunRecord& record) {
  file.set_attribute("format", record.format);
  file.set_attribute("format_version", std::int64_t(record.format_version));
  file.set_attribute("code_version", record.code_version);
  file.set_attribute("config_name", record.config_name);
  file.set_attribute("seed", static_cast<std::int64_t>(record.seed));
  file.set_attribute("mpi_ranks", std::int64_t(record.mpi_ranks));
  file.set_attribute("total_steps", record.total_steps);
  file.set_attribute("equilibration_steps", record.equilibration_steps);
  if (record.format_version >= 3) file.set_attribute("first_run_steps", record.first_run_steps);
  file.set_attribute("status", record.status);
  file.set_attribute("message", record.message);
  file.set_attribute("point_count", std::int64_t(record.point_count));
  file.write_string("config", record.config_text);
}

void write_replica_table(const Location& file, const RunRecord& record) {
  const Location g = file.create_group("replicas");
  const auto& rs = record.replicas;
  g.write("point", column<int>(rs, [](auto& r) { return r.point; }));
  g.write("replica_in_point", column<int>(rs, [](auto& r) { return r.replica_in_point; }));
  g.write("replica_id", column<std::uint32_t>(rs, [](auto& r) { return r.replica_id; }));
  g.write("kappa", column<double>(rs, [](auto& r) { return r.parameters.kappa; }));
  g.write("sigma_bare", column<double>(rs, [](auto& r) { return r.parameters.sigma_bare; }));
  g.write("c0", column<double>(rs, [](auto& r) { return r.parameters.c0; }));
  g.write("epsilon2", column<double>(rs, [](auto& r) { return r.parameters.epsilon2; }));
  g.write("field_cutoff", column<double>(rs, [](auto& r) { return r.parameters.field_cutoff; }));
  g.write("link_length", column<double>(rs, [](auto& r) { return r.parameters.link_length; }));
  g.write("n_p", column<int>(rs, [](auto& r) { return r.protein_count; }));
  g.write("excess_area_target", column<double>(rs, [](auto& r) { return r.excess_area_target; }));
  if (record.format_version >= 4)
    g.write("frame_tension", column<double>(rs, [](auto& r) { return r.parameters.frame_tension; }));
  g.write("box_x", column<double>(rs, [](auto& r) { return r.box_x; }));
  g.write("box_y", column<double>(rs, [](auto& r) { return r.box_y; }));
  g.write("projected_area", column<double>(rs, [](auto& r) { return r.box_x * r.box_y; }));
  if (std::all_of(rs.begin(), rs.end(), [](const ReplicaInfo& r) { return r.cells_x > 0; })) {
    g.write("checkerboard_cells_x", column<int>(rs, [](auto& r) { return r.cells_x; }));
    g.write("checkerboard_cells_y", column<int>(rs, [](auto& r) { return r.cells_y; }));
    g.write("protein_checkerboard", column<int>(rs, [](auto& r) { return r.protein_checkerboard; }));
  }
  if (record.staged.windows > 0) {
    g.write("ladder", column<int>(rs, [](auto& r) { return r.ladder; }));
    g.write("window", column<int>(rs, [](auto& r) { return r.window; }));
  }
}

void write_histogram(const Location& file, const RunRecord& record) {
  const Location g = file.create_group("curvature_histogram");
  std::vector<double> edges, density;
  for (int b = 0; b <= record.curvature_bins; ++b)
    edges.push_back(record.curvature_min +
                    (record.curvature_max - record.curvature_min) * b / record.curvature_bins);
  const double width = (record.curvature_max - record.curvature_min) / record.curvature_bins;
  for (std::size_t r = 0; r < record.replicas.size(); ++r) {
    const auto first = record.curvature_counts.begin() + r * record.curvature_bins;
    const std::vector<double> counts(first, first + record.curvature_bins);
    const double outside =
        static_cast<double>(record.curvature_outside[2 * r] + record.curvature_outside[2 * r + 1]);
    for (double d : curvature_density(counts, outside, width)) density.push_back(d);
  }
  const std::vector<hsize_t> dims{record.replicas.size(), hsize_t(record.curvature_bins)};
  g.write("edges", edges);
  g.write("counts", record.curvature_counts, dims);
  g.write("outside", record.curvature_outside, {record.replicas.size(), 2});
  g.write("density", density, dims);
}

void write_snapshot_list(const Location& file, const RunRecord& record) {
  const Location g = file.create_group("snapshots");
  g.write("step", record.snapshot_steps);
  g.write_string("files", join_lines(record.snapshot_files));
  if (record.format_version >= 3) {
    std::vector<std::int64_t> hashes(record.snapshot_hashes.begin(), record.snapshot_hashes.end());
    g.write("content_fnv1a64", hashes);
  }
}

// The history segments the file lists (docs/output.md).
void write_history_list(const Location& file, const RunRecord& record) {
  if (record.history.empty()) return;
  const Location g = file.create_group("history");
  std::vector<std::string> files;
  std::vector<std::int64_t> series_rows, staged_rows, after_step, up_to_step, content_hash;
  for (const HistorySegment& h : record.history) {
    files.push_back(h.file);
    content_hash.push_back(static_cast<std::int64_t>(h.content_hash));
    series_rows.push_back(h.series_rows);
    staged_rows.push_back(h.staged_rows);
    after_step.push_back(h.after_step);
    up_to_step.push_back(h.up_to_step);
  }
  g.write_string("files", join_lines(files));
  g.write("series_rows", series_rows);
  g.write("staged_rows", staged_rows);
  g.write("after_step", after_step);
  g.write("up_to_step", up_to_step);
  g.write("content_fnv1a64", content_hash);
}

void write_checkpoint_state(const Location& file, const RunRecord& record) {
  const Location g = file.create_group("checkpoint");
  const ChainState& c = record.chain;
  const hsize_t R = c.replica_count, N = c.vertex_count;
  g.set_attribute("step", c.step);
  // Every row of the run, in segments and inline: a lost /history is noticed.
  std::int64_t series_rows = static_cast<std::int64_t>(record.series.samples()),
               staged_rows = static_cast<std::int64_t>(record.staged.samples());
  for (const HistorySegment& h : record.history) series_rows += h.series_rows, staged_rows += h.staged_rows;
  g.set_attribute("series_rows", series_rows);
  g.set_attribute("staged_rows", staged_rows);
  g.write_string("move_counter_names", join_lines(record.move_counter_names));
  const hsize_t counters = record.move_counter_names.size();
  g.write("positions", c.positions, {R, N, 3});
  g.write("neighbors", c.neighbors, {R, N, hsize_t(kMaxDegree)});
  g.write("protein_vertex", c.protein_vertex, {R, hsize_t(c.max_proteins)});
  g.write("protein_count", c.protein_count);
  g.write("vertex_step", c.vertex_step);
  if (record.format_version >= 4) {
    g.write("box", c.box, {R, 2});
    g.write("box_step", c.box_step);
  }
  g.write("move_counts", c.move_counts, {R, counters});
  g.write("window_counts", c.window_counts, {R, counters});
  g.write("sample_counts", c.sample_counts, {R, counters});
}

// The groups in this order (the file's bytes depend on it).
void write_record(const Location& file, const RunRecord& record) {
  write_attributes(file, record);
  write_replica_table(file, record);
  write_series(file, record.series, record.replicas.size(), record.test_area_epsilon, record.format_version);
  write_histogram(file, record);
  write_widom(file, record);
  write_spectrum(file, record);
  write_staged(file, record);
  write_snapshot_list(file, record);
  write_history_list(file, record);
  write_checkpoint_state(file, record);
}

}  // namespace

void write_results_file(const std::string& path, const RunRecord& record) {
  hdf5::write_atomically(path, [&](const Location& file) { write_record(file, record); });
}

std::vector<unsigned char> results_image(const RunRecord& record) {
  const Location file = Location::create_in_memory("record image");
  write_record(file, record);
  return file.image();
}

int results_format_version() {
  int version = 3;
  for (const SeriesObservable& o : series_observables()) version = std::max(version, o.since_format);
  return version;
}

std::string history_folder(const std::string& results_file) { return results_file + ".history"; }

namespace {

bool is_segment_name(const std::string& name) {
  return name.rfind("segment_", 0) == 0 && (name.ends_with(".h5") || name.ends_with(".h5.tmp"));
}

bool is_hdf5_image(const std::filesystem::path& path) { return starts_with_hdf5_signature(path.string()); }

}  // namespace

bool starts_with_hdf5_signature(const std::string& path) {
  static const std::string signature("\x89HDF\r\n\x1a\n", 8);
  std::string head(signature.size(), '\0');
  std::ifstream(path, std::ios::binary).read(head.data(), static_cast<std::streamsize>(head.size()));
  return head == signature;
}

bool lists_history_segments(const std::string& path) {
  try {
    return Location::open_file(path).has("history");
  } catch (const std::exception&) {
    return false;
  }
}

void check_history_folder(const std::string& results_file) {
  namespace fs = std::filesystem;
  const fs::path folder = history_folder(results_file);
  std::error_code error;
  const fs::file_status status = fs::symlink_status(folder, error);
  if (!fs::exists(status)) return;
  if (fs::is_symlink(status) || !fs::is_directory(status))
    throw std::invalid_argument(folder.string() +
                                " exists and is not a folder (a symlink or another file): memtube keeps the "
                                "history segments of " +
                                results_file + " there; move it away");
  // A file named like a segment that is not one would be replaced by the run's segment of that name.
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    // (An empty file is a temporary a kill left at its creation.)
    if (is_segment_name(name) && !(fs::is_regular_file(entry.symlink_status(error)) &&
                                   (is_hdf5_image(entry.path()) || fs::file_size(entry.path(), error) == 0)))
      throw std::invalid_argument(
          folder.string() + " holds " + name +
          ", which is not a memtube history segment; move it away (nothing was changed)");
  }
}

void remove_unlisted_segments(const std::string& path, const std::vector<HistorySegment>& keep) {
  namespace fs = std::filesystem;
  const fs::path folder = history_folder(path);
  std::error_code error;
  if (!fs::is_directory(fs::symlink_status(folder, error))) return;
  std::vector<std::string> listed;
  for (const HistorySegment& h : keep) listed.push_back(fs::path(h.file).filename().string());
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    // A segment (or its temporary) a crash left: named so and an HDF5 image, or empty (a user's
    // file of that name stays).
    const bool ours =
        is_segment_name(name) && (is_hdf5_image(entry.path()) || fs::file_size(entry.path(), error) == 0);
    if (ours && entry.is_regular_file(error) && std::find(listed.begin(), listed.end(), name) == listed.end())
      fs::remove(entry.path(), error);
  }
  if (keep.empty()) fs::remove(folder, error);  // only when empty
}

void write_checkpoint(const std::string& path, RunRecord& record, bool keep_staged_samples) {
  namespace fs = std::filesystem;
  TimeSeries& series = record.series;
  StagedRecord& staged = record.staged;
  const bool flush_staged = !keep_staged_samples && staged.samples() > 0;
  const std::vector<HistorySegment> before = record.history;
  // A checkpoint past the last segment without new rows (a signal between two samples) still gets a
  // segment, an empty one: the segments must reach the checkpoint step, or a lost one would go
  // unnoticed.
  const bool uncovered = !record.history.empty() && record.chain.step > record.history.back().up_to_step;
  if (series.samples() > 0 || flush_staged || uncovered) {
    std::int64_t last = -1;
    if (series.samples() > 0) last = series.step.back();
    if (flush_staged) last = std::max(last, staged.step.back());
    HistorySegment segment;
    segment.after_step = record.history.empty() ? 0 : record.history.back().up_to_step;
    segment.up_to_step = std::max(last, record.chain.step);
    segment.series_rows = static_cast<std::int64_t>(series.samples());
    segment.staged_rows = flush_staged ? static_cast<std::int64_t>(staged.samples()) : 0;
    // Named by the steps it covers and its row counts: a name is reused only for the very same
    // rows (a resumed run rewrites its history from step 0 on, under other names than before).
    std::ostringstream name;
    name << "segment_" << segment.after_step << "_" << segment.up_to_step << "_" << segment.series_rows << "_"
         << segment.staged_rows << ".h5";
    segment.file = name.str();
    const hsize_t R = record.replicas.size();
    check_history_folder(path);
    fs::create_directories(history_folder(path));
    segment.content_hash = hdf5::write_atomically(
        (fs::path(history_folder(path)) / segment.file).string(), [&](const Location& file) {
          file.set_attribute("format", std::string("memtube-history"));
          file.set_attribute("format_version", std::int64_t(1));
          file.set_attribute("after_step", segment.after_step);
          file.set_attribute("up_to_step", segment.up_to_step);
          write_series(file, series, R, record.test_area_epsilon, record.format_version);
          if (flush_staged) write_staged_samples(file.create_group("staged"), staged, R);
        });
    record.history.push_back(segment);
  }
  // The results file without the rows now in segments; on failure the record is as it was.
  TimeSeries rows = std::move(series);
  series = TimeSeries{};
  StagedRecord staged_rows;
  if (flush_staged) move_staged_samples(staged_rows, staged);
  try {
    write_results_file(path, record);
  } catch (...) {
    series = std::move(rows);
    if (flush_staged) append_staged_samples(staged, staged_rows);
    record.history = before;
    throw;
  }
  remove_unlisted_segments(path, record.history);
}

void consolidate_results_file(const std::string& path, const std::string& status) {
  RunRecord record = read_results_file(path);
  record.status = status;
  write_results_file(path, record);
  remove_unlisted_segments(path, {});
}

namespace {

// `part`: the rows of some ranks only (read_results_image), so not every sweep point has a replica,
// and rows are never in history segments.
// Root attributes: format, version and provenance.
void read_attributes(const Location& file, const std::string& path, RunRecord& record) {
  if (!file.has("checkpoint") || !file.has("replicas"))
    throw std::runtime_error(path + " is not a memtube results file (no replicas/ or checkpoint/ group)");
  record.format = file.string_attribute("format");
  if (record.format != "memtube-results") throw std::runtime_error(path + " is not a memtube results file");
  record.format_version = static_cast<int>(file.integer_attribute("format_version"));
  if (record.format_version < 1 || record.format_version > results_format_version())
    throw std::runtime_error(path + ": results format version " + std::to_string(record.format_version) +
                             " is not supported (this memtube reads versions 1 to " +
                             std::to_string(results_format_version()) + ")");
  record.code_version = file.string_attribute("code_version");
  record.config_name = file.string_attribute("config_name");
  record.seed = static_cast<std::uint64_t>(file.integer_attribute("seed"));
  // Since MPI runs (2026-12-17); older files were written by one process.
  record.mpi_ranks =
      file.has_attribute("mpi_ranks") ? static_cast<int>(file.integer_attribute("mpi_ranks")) : 1;
  require(record.mpi_ranks >= 1, "mpi_ranks", "not a rank count");
  record.total_steps = file.integer_attribute("total_steps");
  record.equilibration_steps = file.integer_attribute("equilibration_steps");
  // Format 3 records the length the equilibration was computed from; older formats do not.
  require(file.has_attribute("first_run_steps") == (record.format_version >= 3), "first_run_steps",
          record.format_version >= 3 ? "missing (format 3 records it)"
                                     : "present in a format " + std::to_string(record.format_version) +
                                           " file, which does not record it");
  if (record.format_version >= 3) {
    record.first_run_steps = file.integer_attribute("first_run_steps");
    require(record.first_run_steps >= 1 && record.first_run_steps <= kMaxRunSteps, "first_run_steps",
            std::to_string(record.first_run_steps) + ", expected a run length in [1, 2^50]");
  }
  record.status = file.string_attribute("status");
  record.message = file.string_attribute("message");
  record.point_count = static_cast<int>(file.integer_attribute("point_count"));
  record.config_text = file.read_string("config");
}

// The replica table (types, shapes and ranges already checked by the layout).
void read_replica_table(const Location& file, RunRecord& record, bool part) {
  const Location g = file.open_group("replicas");
  const auto point = g.read<int>("point"), in_point = g.read<int>("replica_in_point"),
             n_p = g.read<int>("n_p");
  const auto id = g.read<std::uint32_t>("replica_id");
  const auto kappa = g.read<double>("kappa"), sigma = g.read<double>("sigma_bare"), c0 = g.read<double>("c0"),
             eps2 = g.read<double>("epsilon2"), cutoff = g.read<double>("field_cutoff"),
             link = g.read<double>("link_length"), target = g.read<double>("excess_area_target"),
             bx = g.read<double>("box_x"), by = g.read<double>("box_y");
  require(g.has("frame_tension") == (record.format_version >= 4), "replicas/frame_tension",
          record.format_version >= 4 ? "missing (format 4 records it)"
                                     : "present in a format " + std::to_string(record.format_version) +
                                           " file, which does not record it");
  const std::vector<double> tension =
      record.format_version >= 4 ? g.read<double>("frame_tension") : std::vector<double>{};
  const std::size_t R = point.size();
  require(R >= 1, "replicas/point", "no replicas");
  require(record.point_count >= 1, "point_count", "no sweep point");
  std::vector<char> seen(record.point_count, 0);
  for (std::size_t r = 0; r < R; ++r) {
    require(point[r] < record.point_count, "replicas/point",
            "replica " + count_text(r) + " names point " + std::to_string(point[r]) + " of " +
                std::to_string(record.point_count));
    seen[point[r]] = 1;
    ReplicaInfo info;
    info.point = point[r];
    info.replica_in_point = in_point[r];
    info.replica_id = id[r];
    info.parameters = {kappa[r], sigma[r], c0[r], eps2[r], cutoff[r], link[r]};
    info.protein_count = n_p[r];
    info.excess_area_target = target[r];
    if (!tension.empty()) info.parameters.frame_tension = tension[r];
    info.box_x = bx[r];
    info.box_y = by[r];
    record.replicas.push_back(info);
  }
  for (int p = 0; p < record.point_count && !part; ++p)
    require(
        seen[p], "point_count",
        std::to_string(record.point_count) + " points, but point " + std::to_string(p) + " has no replica");
  if (g.has("checkerboard_cells_x")) {
    const auto cx = g.read<int>("checkerboard_cells_x"), cy = g.read<int>("checkerboard_cells_y"),
               fields = g.read<int>("protein_checkerboard");
    for (std::size_t r = 0; r < R; ++r) {
      record.replicas[r].cells_x = cx[r];
      record.replicas[r].cells_y = cy[r];
      record.replicas[r].protein_checkerboard = fields[r];
    }
  }
  if (g.has("window")) {
    const auto ladder = g.read<int>("ladder"), window = g.read<int>("window");
    for (std::size_t r = 0; r < R; ++r) {
      record.replicas[r].ladder = ladder[r];
      record.replicas[r].window = window[r];
    }
  }
}

void read_histogram(const Location& file, RunRecord& record) {
  const Location g = file.open_group("curvature_histogram");
  const auto edges = g.read<double>("edges");
  require(edges.size() >= 2 && edges.size() <= 100001 && edges.back() > edges.front(),
          "curvature_histogram/edges", "fewer than two increasing edges");
  record.curvature_bins = static_cast<int>(edges.size()) - 1;
  record.curvature_min = edges.front();
  record.curvature_max = edges.back();
  record.curvature_counts = g.read<std::int64_t>("counts");
  record.curvature_outside = g.read<std::int64_t>("outside");
}

void read_snapshot_list(const Location& file, RunRecord& record) {
  const Location g = file.open_group("snapshots");
  record.snapshot_steps = g.read<std::int64_t>("step");
  record.snapshot_files = split_lines(g.read_string("files"));
  require(record.snapshot_files.size() == record.snapshot_steps.size(), "snapshots/files",
          count_text(record.snapshot_files.size()) + " files for " +
              count_text(record.snapshot_steps.size()) + " steps");
  // Format 3 lists each snapshot file's hash; older files have none (and may not hold one: a
  // relabelled format 3 file would switch the check off).
  const bool hashed = g.has("content_fnv1a64");
  require(hashed == (record.format_version >= 3), "snapshots/content_fnv1a64",
          record.format_version >= 3 ? "missing (format 3 lists a hash per snapshot file)"
                                     : "present in a format " + std::to_string(record.format_version) +
                                           " file, which has no snapshot hashes");
  record.snapshot_hashes.clear();
  if (hashed) {
    const auto hashes = g.read<std::int64_t>("content_fnv1a64");
    require(hashes.size() == record.snapshot_steps.size(), "snapshots/content_fnv1a64",
            count_text(hashes.size()) + " hashes for " + count_text(record.snapshot_steps.size()) + " steps");
    record.snapshot_hashes.assign(hashes.begin(), hashes.end());
  }
  for (std::size_t i = 0; i < record.snapshot_steps.size(); ++i) {
    require(record.snapshot_steps[i] <= record.total_steps &&
                (i == 0 || record.snapshot_steps[i] > record.snapshot_steps[i - 1]),
            "snapshots/step", "steps must increase within [0, total_steps]");
    require(is_local_name(record.snapshot_files[i]), "snapshots/files",
            "\"" + record.snapshot_files[i] + "\" is not a snapshot name next to the results file");
  }
}

// The chain state (types, shapes and index ranges already checked by the layout).
void read_checkpoint_state(const Location& file, RunRecord& record) {
  const Location g = file.open_group("checkpoint");
  ChainState& c = record.chain;
  c.step = g.integer_attribute("step");
  record.move_counter_names = split_lines(g.read_string("move_counter_names"));
  const auto dims = g.dims("positions");
  require(dims.size() == 3 && g.dims("protein_vertex").size() == 2, "checkpoint/positions",
          "not (replicas, vertices, 3)");
  c.replica_count = static_cast<int>(dims[0]);
  c.vertex_count = static_cast<int>(dims[1]);
  c.max_proteins = static_cast<int>(g.dims("protein_vertex")[1]);
  c.positions = g.read<double>("positions");
  c.neighbors = g.read<int>("neighbors");
  c.protein_vertex = g.read<int>("protein_vertex");
  c.protein_count = g.read<int>("protein_count");
  c.vertex_step = g.read<double>("vertex_step");
  require(g.has("box") == (record.format_version >= 4) && g.has("box_step") == (record.format_version >= 4),
          "checkpoint/box, box_step",
          record.format_version >= 4 ? "missing (format 4 records them)"
                                     : "present in a format " + std::to_string(record.format_version) +
                                           " file, which does not record them");
  if (record.format_version >= 4) {
    c.box = g.read<double>("box");
    c.box_step = g.read<double>("box_step");
  }
  c.move_counts = g.read<std::int64_t>("move_counts");
  c.window_counts = g.read<std::int64_t>("window_counts");
  c.sample_counts = g.read<std::int64_t>("sample_counts");
  const std::size_t R = c.replica_count, N = c.vertex_count, P = c.max_proteins,
                    C = record.move_counter_names.size();
  require(R == record.replicas.size(), "checkpoint/positions",
          count_text(R) + " replicas, the replica table has " + count_text(record.replicas.size()));
  require(N >= 3, "checkpoint/positions", "fewer than 3 vertices");
  for (std::size_t r = 0; r < R; ++r) {
    require(record.replicas[r].protein_count < static_cast<int>(N), "replicas/n_p",
            "replica " + count_text(r) + ": more fields than vertices");
    for (int k = 0; k < c.protein_count[r]; ++k)
      require(c.protein_vertex[r * P + k] >= 0, "checkpoint/protein_vertex", "a counted field has no vertex");
  }
  require(C >= 1 && c.move_counts.size() == R * C, "checkpoint/move_counts", "not (replicas, counters)");
  require(c.step <= record.total_steps, "checkpoint", "step outside [0, total_steps]");
}

void check_status(const RunRecord& record) {
  require(record.total_steps >= 1 && record.equilibration_steps >= 0 &&
              record.equilibration_steps < record.total_steps,
          "total_steps, equilibration_steps", "out of range");
  require(record.chain.step >= 0, "checkpoint", "step outside [0, total_steps]");
  require(
      record.status == "running" || record.status == "completed" || record.status == "interrupted" ||
          record.status == "failed",
      "status",
      std::string(1, '"') + printable(record.status) + "\" is not running, completed, interrupted or failed");
  require(
      record.status != "completed" || record.chain.step == record.total_steps, "status",
      "completed at step " + std::to_string(record.chain.step) + " of " + std::to_string(record.total_steps));
}

// The run's row totals recorded at the checkpoint against the rows the file and its history hold.
void check_row_totals(const Location& file, const RunRecord& record) {
  const Location g = file.open_group("checkpoint");
  require(g.integer_attribute("series_rows") == static_cast<std::int64_t>(record.series.samples()),
          "checkpoint/series_rows",
          "the run has " + std::to_string(g.integer_attribute("series_rows")) +
              " series rows, the file and its history hold " + count_text(record.series.samples()));
  require(g.integer_attribute("staged_rows") == static_cast<std::int64_t>(record.staged.samples()),
          "checkpoint/staged_rows",
          "the run has " + std::to_string(g.integer_attribute("staged_rows")) +
              " staged rows, the file and its history hold " + count_text(record.staged.samples()));
}

RunRecord read_record(const Location& file, const std::string& path, bool part) {
  RunRecord record;
  read_attributes(file, path, record);
  // Format 1 lacks what format 2 added: a file that holds it is not format 1 (its version would
  // switch off format 2's checks).
  if (record.format_version == 1)
    for (const char* name : {"history", "series/mean_curvature_squared"})
      require(!file.has(name), "format_version",
              std::string("1, but the file holds /") + name + ", which format 1 files do not have");
  // Every dataset's type, shape and values as declared (results_layout.toml), before any is used.
  LayoutSymbols symbols;
  if (!part) symbols["U"] = record.point_count;
  check_results_layout(file, symbols, "");
  read_replica_table(file, record, part);
  record.series = read_series(file, record.replicas.size(), record.test_area_epsilon, record.format_version);
  read_histogram(file, record);
  read_widom(file, record);
  read_spectrum(file, record);
  read_staged(file, record, part);
  if (record.staged.windows == 0)
    for (const ReplicaInfo& info : record.replicas)
      require(info.window < 0 && info.ladder < 0, "staged", "missing, while replicas/window names windows");
  read_snapshot_list(file, record);
  read_checkpoint_state(file, record);
  check_status(record);
  if (file.has("history")) {
    require(!part, "history", "in a partial record");
    assemble_history(file, path, record);
  }
  if (record.format_version >= 2) check_row_totals(file, record);
  check_series_steps(record);
  for (std::size_t i = 1; i < record.staged.step.size(); ++i)
    require(record.staged.step[i] > record.staged.step[i - 1], "staged/step", "steps must increase");
  if (!part) {
    check_replica_order(record);
    if (record.format_version >= 2) check_record_against_config(record);
    check_record_counts(record);
    check_checkpoint_state(record);
  }
  return record;
}

}  // namespace

namespace {

// Which file `path` names now. A writer replaces it by rename; the inode number alone can be
// reused at once, so the change times and the size come with it.
std::vector<long long> file_identity(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {};
  return {static_cast<long long>(st.st_ino),         static_cast<long long>(st.st_size),
          static_cast<long long>(st.st_mtim.tv_sec), static_cast<long long>(st.st_mtim.tv_nsec),
          static_cast<long long>(st.st_ctim.tv_sec), static_cast<long long>(st.st_ctim.tv_nsec)};
}

}  // namespace

std::string printable(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "\\x%02x", c);
      out += code;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::vector<std::string> listed_snapshot_files(const std::string& path) {
  const Location file = Location::open_file(path);
  return split_lines(file.open_group("snapshots").read_string("files"));
}

RunRecord read_results_file(const std::string& path) {
  // A running file lists history segments; when the run completes it is replaced by the
  // consolidated file and the segments are removed. A reader between the two finds a listed
  // segment gone: if the results file was replaced meanwhile, the new one is read (once).
  const auto before = file_identity(path);
  try {
    return read_record(Location::open_file(path), path, false);
  } catch (const std::runtime_error& error) {
    const bool segment = std::string(error.what()).find("history segment") != std::string::npos;
    if (!segment || file_identity(path) == before) throw;
    return read_record(Location::open_file(path), path, false);
  }
}

RunRecord read_results_image(const std::vector<unsigned char>& image) {
  return read_record(Location::open_image(image, "record image"), "record image", true);
}

bool is_results_file(const std::string& path) {
  try {
    const Location file = Location::open_file(path);
    return file.string_attribute("format") == "memtube-results";
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace memtube
