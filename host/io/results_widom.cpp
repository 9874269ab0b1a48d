// /widom: the Widom accumulators (raw log-sum-exp parts, exactly what a resume needs), their
// blocks, and the pooled and per-replica summaries.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <utility>

#include "memtube/autocorrelation.hpp"
#include "memtube/curvature_histogram.hpp"
#include "memtube/run_config.hpp"
#include "memtube/sampler_settings.hpp"
#include "memtube/series_observables.hpp"
#include "memtube/undulation_spectrum.hpp"
#include "record_consistency.hpp"
#include "results_groups.hpp"
#include "results_layout.hpp"

namespace memtube {

namespace {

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

}  // namespace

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

}  // namespace memtube
