#pragma once
// The move counters of the sampler, by index (pure C++: the results file and the series
// observables name them too).

namespace memtube {

// Per-replica move counters (attempts and acceptances since construction or reset).
enum MoveCounter : int {
  vertex_attempts = 0,
  vertex_accepts,
  flip_attempts,
  flip_accepts,
  host_move_attempts,
  host_move_accepts,
  exchange_attempts,  // Kawasaki link picks with exactly one occupied end
  exchange_accepts,
  bucket_overflows,   // moves rejected because a bead-grid bucket was full
  vertex_cell_exits,  // vertex moves rejected for leaving their checkerboard cell
  flip_cell_exits,    // flips rejected because a corner lay outside the active cell
  teleport_attempts,  // test-field teleports (a draw of an occupied vertex counts, rejected)
  teleport_accepts,
  undulation_attempts,  // collective undulation moves (kernels/undulation_move.hpp)
  undulation_accepts,
  move_counter_count
};

}  // namespace memtube
