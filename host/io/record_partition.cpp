#include "memtube/record_partition.hpp"

#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "memtube/mesh.hpp"

namespace memtube {

namespace {

// Rows [first, first + count) of a (rows, width) row-major array.
template <class T>
std::vector<T> cut(const std::vector<T>& v, std::size_t first, std::size_t count, std::size_t width) {
  if ((first + count) * width > v.size()) throw std::invalid_argument("record partition: array too short");
  return std::vector<T>(v.begin() + first * width, v.begin() + (first + count) * width);
}

// Columns [first, first + count) of every sample of an (S, R) row-major array.
template <class T>
std::vector<T> cut_columns(const std::vector<T>& v, std::size_t samples, std::size_t R, std::size_t first,
                           std::size_t count) {
  if (v.size() != samples * R) throw std::invalid_argument("record partition: (samples, replicas) mismatch");
  std::vector<T> out;
  out.reserve(samples * count);
  for (std::size_t i = 0; i < samples; ++i)
    out.insert(out.end(), v.begin() + i * R + first, v.begin() + i * R + first + count);
  return out;
}

// A per-row array of a part: `get` of the record (a member pointer or a function of the record),
// or `field` of its member `part`.
template <class Get>
const auto& field_of(const RunRecord& p, Get get) {
  return std::invoke(get, p);
}
template <class Part, class Field>
const auto& field_of(const RunRecord& p, Part part, Field field) {
  return std::invoke(field, std::invoke(part, p));
}

// The (S, R_k) arrays of the parts side by side as one (S, sum R_k) array.
template <class... Members>
auto join_columns(const std::vector<RunRecord>& parts, std::size_t samples, Members... members) {
  std::decay_t<decltype(field_of(parts.front(), members...))> out;
  for (std::size_t i = 0; i < samples; ++i)
    for (const RunRecord& p : parts) {
      const auto& v = field_of(p, members...);
      const std::size_t R = p.replicas.size();
      if (v.size() != samples * R)
        throw std::invalid_argument("record partition: (samples, replicas) mismatch");
      out.insert(out.end(), v.begin() + i * R, v.begin() + (i + 1) * R);
    }
  return out;
}

// The per-row arrays of the parts one after the other.
template <class... Members>
auto join(const std::vector<RunRecord>& parts, Members... members) {
  std::decay_t<decltype(field_of(parts.front(), members...))> out;
  for (const RunRecord& p : parts) {
    const auto& v = field_of(p, members...);
    out.insert(out.end(), v.begin(), v.end());
  }
  return out;
}

template <class T>
void shift(std::vector<T>& v, T by) {
  for (T& x : v) x += by;
}

}  // namespace

RowRange rank_rows(int rows, int rows_per_unit, int rank, int ranks) {
  if (rows_per_unit < 1 || rows % rows_per_unit != 0 || ranks < 1 || rank < 0 || rank >= ranks)
    throw std::invalid_argument("rank_rows: " + std::to_string(rows) + " rows in units of " +
                                std::to_string(rows_per_unit) + ", rank " + std::to_string(rank) + " of " +
                                std::to_string(ranks));
  const int units = rows / rows_per_unit, base = units / ranks, extra = units % ranks;
  const int first_unit = rank * base + std::min(rank, extra);
  const int unit_count = base + (rank < extra ? 1 : 0);
  return {first_unit * rows_per_unit, unit_count * rows_per_unit};
}

RunRecord select_rows(const RunRecord& record, RowRange rows) {
  const std::size_t R = record.replicas.size();
  const std::size_t first = static_cast<std::size_t>(rows.first),
                    count = static_cast<std::size_t>(rows.count);
  const int K = record.staged.windows;
  if (rows.first < 0 || rows.count < 1 || first + count > R || (K > 0 && (rows.first % K || rows.count % K)))
    throw std::invalid_argument("select_rows: rows " + std::to_string(rows.first) + " + " +
                                std::to_string(rows.count) + " of " + std::to_string(R) +
                                (K > 0 ? " in ladders of " + std::to_string(K) : std::string()));
  RunRecord out = record;
  out.replicas = cut(record.replicas, first, count, 1);
  TimeSeries& s = out.series;
  const std::size_t S = record.series.samples();
  for (auto& column : s.columns)
    if (!column.empty()) column = cut_columns(column, S, R, first, count);
  const std::size_t bins = record.curvature_bins;
  out.curvature_counts = cut(record.curvature_counts, first, count, bins);
  out.curvature_outside = cut(record.curvature_outside, first, count, 2);
  out.widom = cut(record.widom, first, count, 1);
  out.spectrum = cut(record.spectrum, first, count, 1);
  if (K > 0) {
    StagedRecord& st = out.staged;
    const std::size_t first_ladder = first / K, ladders = count / K;
    if (!st.pilot_lambdas.empty())
      st.pilot_lambdas = cut(record.staged.pilot_lambdas, first_ladder, ladders, K);
    st.lambdas = cut(record.staged.lambdas, first_ladder, ladders, K);
    st.members = cut(record.staged.members, first_ladder, ladders, K);
    st.replica_of_window = cut(record.staged.replica_of_window, first_ladder, ladders, K);
    shift(st.members, -rows.first);
    shift(st.replica_of_window, -rows.first);
    st.last_end = cut(record.staged.last_end, first_ladder, ladders, K);
    st.round_trips = cut(record.staged.round_trips, first_ladder, ladders, K);
    st.attempts = cut(record.staged.attempts, first_ladder, ladders, K - 1);
    st.accepts = cut(record.staged.accepts, first_ladder, ladders, K - 1);
    const std::size_t samples = record.staged.samples();
    st.window = cut_columns(record.staged.window, samples, R, first, count);
    st.a = cut_columns(record.staged.a, samples, R, first, count);
    st.b = cut_columns(record.staged.b, samples, R, first, count);
    st.host_curvature = cut_columns(record.staged.host_curvature, samples, R, first, count);
    st.tubular_fraction = cut_columns(record.staged.tubular_fraction, samples, R, first, count);
  }
  ChainState& c = out.chain;
  const ChainState& from = record.chain;
  if (from.replica_count > 0) {
    const std::size_t N = from.vertex_count, C = record.move_counter_names.size();
    c.replica_count = rows.count;
    c.positions = cut(from.positions, first, count, N * 3);
    c.neighbors = cut(from.neighbors, first, count, N * kMaxDegree);
    c.protein_vertex = cut(from.protein_vertex, first, count, from.max_proteins);
    c.protein_count = cut(from.protein_count, first, count, 1);
    c.vertex_step = cut(from.vertex_step, first, count, 1);
    if (!from.box.empty()) c.box = cut(from.box, first, count, 2);
    if (!from.box_step.empty()) c.box_step = cut(from.box_step, first, count, 1);
    c.move_counts = cut(from.move_counts, first, count, C);
    c.window_counts = cut(from.window_counts, first, count, C);
    c.sample_counts = cut(from.sample_counts, first, count, C);
  }
  return out;
}

RunRecord merge_rows(const std::vector<RunRecord>& parts) {
  if (parts.empty()) throw std::invalid_argument("merge_rows: no parts");
  const RunRecord& head = parts.front();
  for (const RunRecord& p : parts)
    if (p.series.step != head.series.step || p.staged.step != head.staged.step ||
        p.widom_samples != head.widom_samples || p.chain.step != head.chain.step ||
        p.curvature_bins != head.curvature_bins || p.staged.windows != head.staged.windows ||
        p.series.columns.size() != head.series.columns.size() ||
        p.chain.vertex_count != head.chain.vertex_count)
      throw std::invalid_argument("merge_rows: the ranks' records are at different samples or steps");
  RunRecord out = head;
  out.replicas = join(parts, &RunRecord::replicas);
  const std::size_t S = head.series.samples();
  for (std::size_t k = 0; k < out.series.columns.size(); ++k) {
    if (head.series.columns[k].empty()) continue;
    out.series.columns[k] = join_columns(
        parts, S, [k](const RunRecord& p) -> const std::vector<Real>& { return p.series.columns[k]; });
  }
  out.curvature_counts = join(parts, &RunRecord::curvature_counts);
  out.curvature_outside = join(parts, &RunRecord::curvature_outside);
  out.widom = join(parts, &RunRecord::widom);
  out.spectrum = join(parts, &RunRecord::spectrum);
  if (head.staged.windows > 0) {
    StagedRecord& st = out.staged;
    st.pilot_lambdas = join(parts, &RunRecord::staged, &StagedRecord::pilot_lambdas);
    st.lambdas = join(parts, &RunRecord::staged, &StagedRecord::lambdas);
    st.members.clear();
    st.replica_of_window.clear();
    int offset = 0;
    for (const RunRecord& p : parts) {
      for (int m : p.staged.members) st.members.push_back(m + offset);
      for (int m : p.staged.replica_of_window) st.replica_of_window.push_back(m + offset);
      offset += static_cast<int>(p.replicas.size());
    }
    st.last_end = join(parts, &RunRecord::staged, &StagedRecord::last_end);
    st.round_trips = join(parts, &RunRecord::staged, &StagedRecord::round_trips);
    st.attempts = join(parts, &RunRecord::staged, &StagedRecord::attempts);
    st.accepts = join(parts, &RunRecord::staged, &StagedRecord::accepts);
    const std::size_t samples = head.staged.samples();
    st.window = join_columns(parts, samples, &RunRecord::staged, &StagedRecord::window);
    st.a = join_columns(parts, samples, &RunRecord::staged, &StagedRecord::a);
    st.b = join_columns(parts, samples, &RunRecord::staged, &StagedRecord::b);
    st.host_curvature = join_columns(parts, samples, &RunRecord::staged, &StagedRecord::host_curvature);
    st.tubular_fraction = join_columns(parts, samples, &RunRecord::staged, &StagedRecord::tubular_fraction);
  }
  // The chain: fields padded to the largest count of any part.
  ChainState& c = out.chain;
  c.replica_count = static_cast<int>(out.replicas.size());
  c.max_proteins = 0;
  for (const RunRecord& p : parts) c.max_proteins = std::max(c.max_proteins, p.chain.max_proteins);
  c.positions = join(parts, &RunRecord::chain, &ChainState::positions);
  c.neighbors = join(parts, &RunRecord::chain, &ChainState::neighbors);
  c.protein_vertex.assign(static_cast<std::size_t>(c.replica_count) * c.max_proteins, -1);
  std::size_t row = 0;
  for (const RunRecord& p : parts) {
    const std::size_t P = p.chain.max_proteins;
    for (std::size_t r = 0; r < p.replicas.size(); ++r, ++row)
      for (std::size_t k = 0; k < P; ++k)
        c.protein_vertex[row * c.max_proteins + k] = p.chain.protein_vertex[r * P + k];
  }
  c.protein_count = join(parts, &RunRecord::chain, &ChainState::protein_count);
  c.vertex_step = join(parts, &RunRecord::chain, &ChainState::vertex_step);
  c.box = join(parts, &RunRecord::chain, &ChainState::box);
  c.box_step = join(parts, &RunRecord::chain, &ChainState::box_step);
  c.move_counts = join(parts, &RunRecord::chain, &ChainState::move_counts);
  c.window_counts = join(parts, &RunRecord::chain, &ChainState::window_counts);
  c.sample_counts = join(parts, &RunRecord::chain, &ChainState::sample_counts);
  return out;
}

}  // namespace memtube
