#pragma once
// Small 3-vector for kernels (Eigen stays on the host).
#include <Kokkos_Core.hpp>

#include "memtube/types.hpp"

namespace memtube {

struct Vec3 {
  Real x, y, z;
};

KOKKOS_INLINE_FUNCTION Vec3 operator+(const Vec3& a, const Vec3& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
KOKKOS_INLINE_FUNCTION Vec3 operator-(const Vec3& a, const Vec3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
KOKKOS_INLINE_FUNCTION Vec3 operator*(Real s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
KOKKOS_INLINE_FUNCTION Real dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
KOKKOS_INLINE_FUNCTION Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
KOKKOS_INLINE_FUNCTION Real norm_squared(const Vec3& a) { return dot(a, a); }
KOKKOS_INLINE_FUNCTION Real norm(const Vec3& a) { return Kokkos::sqrt(dot(a, a)); }
// Unit vector along a; a must be non-zero.
KOKKOS_INLINE_FUNCTION Vec3 normalized(const Vec3& a) { return (1.0 / norm(a)) * a; }

}  // namespace memtube
