#pragma once
// Columns of the xy plane for the range queries of the field moves: with a cutoff r_c a field
// reaches only the vertices within r_c of its host, so a move of it visits the columns that come
// that close instead of all N vertices. Columns are about r_c / 3 wide; exact sums (no cutoff) use
// one column, i.e. every vertex in index order. Built serially once per protein phase (positions
// of free vertices do not change in it); a host that moves afterwards stays listed in its old
// column, and the queries widen by `slack`, the summed xy displacement of such moves.
#include "counting_sort.hpp"
#include "periodic_box.hpp"

namespace memtube {

// Columns per axis for a box side and a field cutoff (<= 0: exact sums, one column).
KOKKOS_INLINE_FUNCTION int field_columns_per_axis(Real length, Real cutoff) {
  if (!(cutoff > 0)) return 1;
  const int columns = static_cast<int>(length / (cutoff / 3));
  return columns < 1 ? 1 : (columns > 64 ? 64 : columns);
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

  // Distance along a periodic axis from x to the column [index w, (index + 1) w).
  KOKKOS_INLINE_FUNCTION static Real axis_gap(Real x, int index, Real width, Real length, int columns) {
    if (columns == 1) return 0;
    Real d = x - (index + 0.5) * width;
    d -= length * Kokkos::floor(d / length + 0.5);
    const Real gap = Kokkos::fabs(d) - 0.5 * width;
    return gap > 0 ? gap : 0;
  }

  // Calls visit(w) for every vertex of the columns whose xy distance from `centre` is below
  // `radius` (every vertex within `radius` in 3D is among them), columns in index order.
  template <class Visit>
  KOKKOS_INLINE_FUNCTION void for_each_near(const Vec3& centre, Real radius, const Visit& visit) const {
    const Real radius_squared = radius * radius;
    for (int j = 0; j < columns_y; ++j) {
      const Real gap_y = axis_gap(centre.y, j, width_y, box.length_y, columns_y);
      if (gap_y * gap_y >= radius_squared) continue;
      for (int i = 0; i < columns_x; ++i) {
        const Real gap_x = axis_gap(centre.x, i, width_x, box.length_x, columns_x);
        if (gap_x * gap_x + gap_y * gap_y >= radius_squared) continue;
        const int column = i + columns_x * j;
        const int end = state.column_offsets(replica, column + 1);
        for (int m = state.column_offsets(replica, column); m < end; ++m)
          visit(state.column_members(replica, m));
      }
    }
  }
};

template <class State>
KOKKOS_INLINE_FUNCTION FieldColumns<State> field_columns_of(const State& state, int replica,
                                                            const PeriodicBox& box) {
  const int cx = state.field_columns_per_axis(replica, 0), cy = state.field_columns_per_axis(replica, 1);
  return FieldColumns<State>{state, replica, cx, cy, box.length_x / cx, box.length_y / cy, box};
}

}  // namespace memtube
