#pragma once
// Scalar types and fixed sizes shared by host and kernel code (no Kokkos here, so that pure-C++
// host translation units can include it).

namespace memtube {

using Real = double;

// Fixed maximum vertex degree of the ring storage. Link flips cap degrees at a configurable value
// <= kMaxDegree; lattices and test meshes are checked against it when uploaded.
inline constexpr int kMaxDegree = 10;

inline constexpr Real kPi = 3.14159265358979323846;

}  // namespace memtube
