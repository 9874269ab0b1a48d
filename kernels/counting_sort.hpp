#pragma once
// Groups the vertices of one replica by an integer key (a checkerboard cell, a field column):
// offsets(replica, g) .. offsets(replica, g + 1) index members(replica, .), vertices in index
// order inside each group. Serial, O(N + groups): the order never depends on threads.
#include <Kokkos_Macros.hpp>

namespace memtube {

template <class Offsets, class Members, class KeyOf>
KOKKOS_INLINE_FUNCTION void group_vertices(const Offsets& offsets, const Members& members, int replica,
                                           int vertex_count, int groups, const KeyOf& key_of) {
  for (int g = 0; g <= groups; ++g) offsets(replica, g) = 0;
  for (int v = 0; v < vertex_count; ++v) offsets(replica, key_of(v) + 1) += 1;
  for (int g = 0; g < groups; ++g) offsets(replica, g + 1) += offsets(replica, g);
  // offsets(g) walks forward while filling, then is shifted back.
  for (int v = 0; v < vertex_count; ++v) {
    const int g = key_of(v);
    members(replica, offsets(replica, g)) = v;
    offsets(replica, g) += 1;
  }
  for (int g = groups; g > 0; --g) offsets(replica, g) = offsets(replica, g - 1);
  offsets(replica, 0) = 0;
}

}  // namespace memtube
