#pragma once
// The move counters of the sampler, by index and by name, from one list (pure C++: the results
// file and the series observables name them too). A new counter goes at the end of the list
// (files list a prefix of today's counters, and a resume widens them).
#include <array>

namespace memtube {

// X(name): one per-replica counter (attempts and acceptances since construction or reset).
#define MEMTUBE_MOVE_COUNTERS(X)                                                         \
  X(vertex_attempts)                                                                     \
  X(vertex_accepts)                                                                      \
  X(flip_attempts)                                                                       \
  X(flip_accepts)                                                                        \
  X(host_move_attempts)                                                                  \
  X(host_move_accepts)                                                                   \
  X(exchange_attempts) /* Kawasaki link picks with exactly one occupied end */           \
  X(exchange_accepts)                                                                    \
  X(bucket_overflows)  /* moves rejected because a bead-grid bucket was full */          \
  X(vertex_cell_exits) /* vertex moves rejected for leaving their checkerboard cell */   \
  X(flip_cell_exits)   /* flips rejected because a corner lay outside the active cell */ \
  X(teleport_attempts) /* test-field teleports (a draw of an occupied vertex counts) */  \
  X(teleport_accepts)                                                                    \
  X(undulation_attempts) /* collective undulation moves (kernels/undulation_move.hpp) */ \
  X(undulation_accepts)                                                                  \
  X(box_attempts) /* frame-tension box moves (kernels/box_move.hpp) */                   \
  X(box_accepts)                                                                         \
  X(box_floor_rejects) /* box moves rejected below the box floor */                      \
  X(bump_attempts)     /* collective bumps under a field (kernels/bump_move.hpp) */      \
  X(bump_accepts)

#define MEMTUBE_COUNTER_ENUM(name) name,
enum MoveCounter : int { MEMTUBE_MOVE_COUNTERS(MEMTUBE_COUNTER_ENUM) move_counter_count };
#undef MEMTUBE_COUNTER_ENUM

#define MEMTUBE_COUNTER_NAME(name) #name,
// The counters' names in index order (the results file's /checkpoint/move_counter_names).
inline constexpr std::array<const char*, move_counter_count> kMoveCounterNames{
    MEMTUBE_MOVE_COUNTERS(MEMTUBE_COUNTER_NAME)};
#undef MEMTUBE_COUNTER_NAME

}  // namespace memtube
