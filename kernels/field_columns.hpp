#pragma once
// Columns of the xy plane for the range queries of the field moves: with a cutoff r_c a field
// reaches only the vertices within r_c of its host, so a move of it visits the columns that come
// that close instead of all N vertices. Columns are about r_c / 4 wide; exact sums (no cutoff) use
// one column, i.e. every vertex in index order. Built serially before the host moves and again
// before the exchanges (free vertices do not move in the protein phase); a host that moves
// after a build stays listed in its old column, and the queries widen by `slack`, the summed xy
// displacement of such moves.
// The same columns also index the fields by their host's position (built at the start of each
// step: hosts do not move in the vertex and flip phases), so H0 at a point sums only the fields
// whose hosts come within r_c of it: O(r_c^2) per vertex move instead of O(n_P).
#include "counting_sort.hpp"
#include "periodic_box.hpp"

namespace memtube {

inline constexpr int kMaxColumnsPerAxis = 256;

// Columns per axis for a box side and a field cutoff (<= 0: exact sums, one column). A quarter
// of r_c: the visited columns cover about 1.4 times the area of the field's disc.
KOKKOS_INLINE_FUNCTION int field_columns_per_axis(Real length, Real cutoff) {
  if (!(cutoff > 0)) return 1;
  const int columns = static_cast<int>(length / (cutoff / 4));
  return columns < 1 ? 1 : (columns > kMaxColumnsPerAxis ? kMaxColumnsPerAxis : columns);
}

template <class State>
struct FieldColumns {
  State state;
  int replica;
  int columns_x, columns_y;
  Real width_x, width_y;
  PeriodicBox box;

  KOKKOS_INLINE_FUNCTION int column_of(Real x, Real y) const {
    int i = static_cast<int>(x / width_x), j = static_cast<int>(y / width_y);
    i = i < 0 ? 0 : (i < columns_x ? i : columns_x - 1);  // positions stay in [0, L)
    j = j < 0 ? 0 : (j < columns_y ? j : columns_y - 1);
    return i + columns_x * j;
  }

  template <class Batch>
  KOKKOS_INLINE_FUNCTION void build(const Batch& batch) const {
    group_vertices(
        state.column_offsets, state.column_members, replica, batch.vertex_count, columns_x * columns_y,
        [&](int v) { return column_of(batch.positions(replica, v, 0), batch.positions(replica, v, 1)); });
  }

  // Fields grouped by the column of their host, in field order inside a column.
  template <class Batch>
  KOKKOS_INLINE_FUNCTION void build_hosts(const Batch& batch) const {
    group_vertices(state.host_offsets, state.host_members, replica, batch.protein_count(replica),
                   columns_x * columns_y, [&](int p) {
                     const int host = batch.protein_vertex(replica, p);
                     return column_of(batch.positions(replica, host, 0), batch.positions(replica, host, 1));
                   });
  }

  // Calls visit(p) for every field whose host column comes within `radius` of (x, y) along both
  // axes (every host within `radius` of the point is among them); one column: all fields in
  // field order.
  template <class Visit>
  KOKKOS_INLINE_FUNCTION void for_each_field_near(Real x, Real y, Real radius, const Visit& visit) const {
    int first_x, last_x, first_y, last_y;
    axis_range(x, radius, width_x, columns_x, first_x, last_x);
    axis_range(y, radius, width_y, columns_y, first_y, last_y);
    for (int b = first_y; b <= last_y; ++b) {
      const int j = wrapped(b, columns_y);
      for (int a = first_x; a <= last_x; ++a) {
        const int column = wrapped(a, columns_x) + columns_x * j;
        const int end = state.host_offsets(replica, column + 1);
        for (int m = state.host_offsets(replica, column); m < end; ++m) visit(state.host_members(replica, m));
      }
    }
  }

  // Column indices (unwrapped, first <= last, at most `columns` of them) that hold the points of
  // (x - radius, x + radius); the margin covers the rounding of column_of.
  KOKKOS_INLINE_FUNCTION static void axis_range(Real x, Real radius, Real width, int columns, int& first,
                                                int& last) {
    const Real margin = 1e-9 * (radius + width);
    const Real low = Kokkos::floor((x - radius - margin) / width),
               high = Kokkos::floor((x + radius + margin) / width);
    if (columns == 1 || high - low + 1 >= columns) {
      first = 0;
      last = columns - 1;
      return;
    }
    first = static_cast<int>(low);
    last = static_cast<int>(high);
  }
  KOKKOS_INLINE_FUNCTION static int wrapped(int index, int columns) {
    const int i = index % columns;
    return i < 0 ? i + columns : i;
  }

  // Distance along a periodic axis from x to the column [index w, (index + 1) w).
  KOKKOS_INLINE_FUNCTION static Real axis_gap(Real x, int index, Real width, Real length, Real inverse,
                                              int columns) {
    if (columns == 1) return 0;
    const Real d = PeriodicBox::nearest_image(x - (index + 0.5) * width, length, inverse);
    const Real gap = Kokkos::fabs(d) - 0.5 * width;
    return gap > 0 ? gap : 0;
  }

  // Calls visit(w) for every vertex of the columns whose xy distance from `a` or from `b` is
  // below `radius` (every vertex within `radius` of either point in 3D is among them), columns
  // in index order.
  template <class Visit>
  KOKKOS_INLINE_FUNCTION void for_each_near(const Vec3& a, const Vec3& b, Real radius,
                                            const Visit& visit) const {
    const Real radius_squared = radius * radius;
    Real gaps_x[2][kMaxColumnsPerAxis];
    for (int i = 0; i < columns_x; ++i) {
      gaps_x[0][i] = square(axis_gap(a.x, i, width_x, box.length_x, box.inverse_x, columns_x));
      gaps_x[1][i] = square(axis_gap(b.x, i, width_x, box.length_x, box.inverse_x, columns_x));
    }
    for (int j = 0; j < columns_y; ++j) {
      const Real gap_a = square(axis_gap(a.y, j, width_y, box.length_y, box.inverse_y, columns_y));
      const Real gap_b = square(axis_gap(b.y, j, width_y, box.length_y, box.inverse_y, columns_y));
      if (gap_a >= radius_squared && gap_b >= radius_squared) continue;
      for (int i = 0; i < columns_x; ++i) {
        if (gaps_x[0][i] + gap_a >= radius_squared && gaps_x[1][i] + gap_b >= radius_squared) continue;
        const int column = i + columns_x * j;
        const int end = state.column_offsets(replica, column + 1);
        for (int m = state.column_offsets(replica, column); m < end; ++m)
          visit(state.column_members(replica, m));
      }
    }
  }

  KOKKOS_INLINE_FUNCTION static Real square(Real x) { return x * x; }
};

template <class State>
KOKKOS_INLINE_FUNCTION FieldColumns<State> field_columns_of(const State& state, int replica,
                                                            const PeriodicBox& box) {
  const int cx = state.field_columns_per_axis(replica, 0), cy = state.field_columns_per_axis(replica, 1);
  return FieldColumns<State>{state, replica, cx, cy, box.length_x / cx, box.length_y / cy, box};
}

}  // namespace memtube
