#pragma once
// Energy changes of the Kawasaki exchanges evaluated since the replica last changed. Drawing the
// same (field, target) pair again gives the same dE bit for bit, so it is looked up instead of
// recomputed: with ~84 eligible picks of ~84 pairs per step (n_P = 14) about a third repeat.
// Cleared on every accepted exchange; a full memo simply stops remembering.
#include <Kokkos_Macros.hpp>

#include "memtube/types.hpp"

namespace memtube {

struct ExchangeMemo {
  static constexpr int capacity = 64;
  int size = 0;
  int protein[capacity];
  int target[capacity];
  Real energy_change[capacity];

  KOKKOS_INLINE_FUNCTION bool find(int p, int t, Real& change) const {
    for (int i = 0; i < size; ++i) {
      if (protein[i] == p && target[i] == t) {
        change = energy_change[i];
        return true;
      }
    }
    return false;
  }
  KOKKOS_INLINE_FUNCTION void remember(int p, int t, Real change) {
    if (size == capacity) return;
    protein[size] = p;
    target[size] = t;
    energy_change[size] = change;
    ++size;
  }
  KOKKOS_INLINE_FUNCTION void clear() { size = 0; }
};

}  // namespace memtube
