#pragma once
// Counter-based random numbers (Random123 Philox4x32-10): key = seed, counter = (replica, step,
// phase|cell, trial|purpose). No RNG state is stored, so a trajectory depends only on the seed and
// the schedule, never on thread count or scheduling.
#include <Random123/philox.h>
#include <Random123/u01fixedpt.h>

#include <cstdint>

#include <Kokkos_Macros.hpp>
#include "memtube/types.hpp"

namespace memtube {

// Phases of one MC step (part of the counter).
enum class RandomPhase : std::uint32_t {
  checkerboard = 1,
  vertex_moves = 2,
  link_flips = 3,
  host_vertex_moves = 4,
  protein_hops = 5,
  widom = 6,
  test_field_teleports = 7,
  window_exchanges = 8,  // host side: replica exchange between staged-insertion windows
  undulation_moves = 9,
  box_moves = 10,   // frame-tension box moves (kernels/box_move.hpp)
  bump_moves = 11,  // collective bumps under a field (kernels/bump_move.hpp)
};

struct RandomStream {
  std::uint64_t seed;
  std::uint32_t replica;
  std::uint32_t step;

  // Four independent 32-bit words for (phase, cell, trial, purpose).
  KOKKOS_INLINE_FUNCTION r123::Philox4x32::ctr_type words(RandomPhase phase, std::uint32_t cell,
                                                          std::uint32_t trial, std::uint32_t purpose) const {
    r123::Philox4x32 generator;
    const r123::Philox4x32::key_type key = {
        {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}};
    const r123::Philox4x32::ctr_type counter = {
        {replica, step, (static_cast<std::uint32_t>(phase) << 24) | cell, (trial << 4) | purpose}};
    return generator(counter, key);
  }
};

// Uniform in (0, 1).
KOKKOS_INLINE_FUNCTION Real uniform_open(std::uint32_t bits) { return u01fixedpt_open_open_32_double(bits); }

// Uniform integer in [0, n) from 32 random bits (multiply-shift: no division, no modulo bias
// beyond 2^-32).
KOKKOS_INLINE_FUNCTION int uniform_index(std::uint32_t bits, int n) {
  return static_cast<int>((static_cast<std::uint64_t>(bits) * static_cast<std::uint64_t>(n)) >> 32);
}

}  // namespace memtube
