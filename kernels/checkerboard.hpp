#pragma once
// Spatial checkerboard in the xy projection (DESIGN.md): an even number of cells per axis, each
// wider than the reach of a move, a random grid origin per step, four colours
// (x parity + 2 y parity). Same-colour cells are a full cell apart, so their moves commute.
#include "periodic_box.hpp"

namespace memtube {

struct CheckerboardGrid {
  int cells_x, cells_y;
  Real width_x, width_y;  // cell widths
  Real shift_x, shift_y;  // grid origin
  Real length_x, length_y;

  // Cell of a point (any x, y; wrapped periodically).
  KOKKOS_INLINE_FUNCTION int cell_of(Real x, Real y) const {
    const Real u = wrap_coordinate(x - shift_x, length_x), w = wrap_coordinate(y - shift_y, length_y);
    int i = static_cast<int>(u / width_x), j = static_cast<int>(w / width_y);
    i = i < cells_x ? i : cells_x - 1;  // guards u == length_x after rounding
    j = j < cells_y ? j : cells_y - 1;
    return i + cells_x * j;
  }
  KOKKOS_INLINE_FUNCTION int colour_of(int cell) const {
    if (cells_x == 1 && cells_y == 1) return 0;  // single cell: everything in one (serial) colour
    const int i = cell % cells_x, j = cell / cells_x;
    return (i % 2) + 2 * (j % 2);
  }
  KOKKOS_INLINE_FUNCTION int cell_count() const { return cells_x * cells_y; }
};

// Largest even cell count with cells at least min_width wide; 1 (one serial cell) if even two
// cells would be too narrow or the axis is not periodic.
KOKKOS_INLINE_FUNCTION int checkerboard_cells(Real length, bool periodic, Real min_width) {
  if (!periodic) return 1;
  int cells = static_cast<int>(length / min_width);
  cells -= cells % 2;
  return cells >= 2 ? cells : 1;
}

}  // namespace memtube
