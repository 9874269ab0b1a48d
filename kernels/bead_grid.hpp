#pragma once
// Bead self-avoidance (every vertex pair |r_u - r_v|^2 > a0^2): buckets at least kBucketWidthFactor a0
// wide in x and y (periodic, as the box) and a0 tall in z, z hashed modulo a fixed count so no z
// range is needed. A bead within a0 of a point lies in the 3 x 3 x 3 buckets around it, and so
// does one within a0 after the xy coordinates shrink by up to 0.99 % (the test-area method caps it at 0.5 %).
#include "memtube/sampler.hpp"
#include "periodic_box.hpp"

namespace memtube {

// Bucket width in bead diameters (> 1: see the header comment).
constexpr Real kBucketWidthFactor = 1.01;

// What went wrong with the bead grid of a replica (SamplerState::grid_error); the host stops the
// run at the next check. The larger code wins when both happen.
enum GridError : int { grid_ok = 0, grid_build_overflow = 1, grid_move_into_full_bucket = 2 };

template <class State>
struct BeadGrid {
  State state;
  int replica;
  int buckets_x, buckets_y;
  Real width_x, width_y;
  PeriodicBox box;

  static constexpr int z_buckets = State::z_buckets;

  static_assert((z_buckets & (z_buckets - 1)) == 0, "z buckets hash by a bit mask");

  // Index in [0, n); neighbours of a bucket are at most one step outside (no integer division).
  KOKKOS_INLINE_FUNCTION static int wrap(int i, int n) {
    if (i < 0) return i >= -n ? i + n : ((i % n) + n) % n;
    return i < n ? i : (i < 2 * n ? i - n : i % n);
  }
  KOKKOS_INLINE_FUNCTION static int wrap_z(int k) { return k & (z_buckets - 1); }
  KOKKOS_INLINE_FUNCTION int axis_index(Real x, Real length, Real width, int n, bool periodic) const {
    if (periodic) x = wrap_coordinate(x, length);
    return wrap(floor_to_int(x / width), n);
  }
  KOKKOS_INLINE_FUNCTION int bucket_of(const Vec3& r) const {
    const int i = axis_index(r.x, box.length_x, width_x, buckets_x, box.periodic_x);
    const int j = axis_index(r.y, box.length_y, width_y, buckets_y, box.periodic_y);
    const int k = wrap_z(floor_to_int(r.z));
    return i + buckets_x * (j + buckets_y * k);
  }

  // True if a bead other than `self` lies within sqrt(diameter_squared) of r.
  template <class Positions>
  KOKKOS_INLINE_FUNCTION bool overlaps(const Positions& positions, const Vec3& r, int self,
                                       Real diameter_squared) const {
    return any_near(positions, r, self, [&](const Vec3& d) { return norm_squared(d) <= diameter_squared; });
  }

  // True if `test(d)` holds for the minimum-image difference d = r_other - r of some bead other
  // than `self` in the 3 x 3 x 3 buckets around r (every bead closer than a bucket width).
  template <class Positions, class Test>
  KOKKOS_INLINE_FUNCTION bool any_near(const Positions& positions, const Vec3& r, int self,
                                       const Test& test) const {
    return any_in_buckets(positions, r, self, floor_to_int(r.z) - 1, 3,
                          [&](int, const Vec3& d) { return test(d); });
  }

  // True if `test(other, d)` holds for some bead other than `self` in the 3 x 3 bucket columns
  // around r in x and y, at every z bucket: every bead closer than a bucket width in x and y,
  // whatever its height (collective height moves).
  template <class Positions, class Test>
  KOKKOS_INLINE_FUNCTION bool any_in_columns(const Positions& positions, const Vec3& r, int self,
                                             const Test& test) const {
    return any_in_buckets(positions, r, self, 0, z_buckets, test);
  }

  // The 3 x 3 buckets around r in x and y (each once where an axis has fewer than 3) at the z
  // buckets first_z, ..., first_z + z_count - 1 (hashed), in that order.
  template <class Positions, class Test>
  KOKKOS_INLINE_FUNCTION bool any_in_buckets(const Positions& positions, const Vec3& r, int self, int first_z,
                                             int z_count, const Test& test) const {
    const int i0 = axis_index(r.x, box.length_x, width_x, buckets_x, box.periodic_x);
    const int j0 = axis_index(r.y, box.length_y, width_y, buckets_y, box.periodic_y);
    const int span_x = buckets_x < 3 ? buckets_x : 3, span_y = buckets_y < 3 ? buckets_y : 3;
    for (int dk = 0; dk < z_count; ++dk) {
      const int k = wrap_z(first_z + dk);
      for (int dj = 0; dj < span_y; ++dj) {
        const int j = span_y == 3 ? wrap(j0 + dj - 1, buckets_y) : dj;
        for (int di = 0; di < span_x; ++di) {
          const int i = span_x == 3 ? wrap(i0 + di - 1, buckets_x) : di;
          const int bucket = i + buckets_x * (j + buckets_y * k);
          const int size = state.bucket_size(replica, bucket);
          for (int m = 0; m < size; ++m) {
            const int other = state.bucket_members(replica, bucket, m);
            if (other == self) continue;
            const Vec3 d = box.minimum_image(Vec3{positions(replica, other, 0), positions(replica, other, 1),
                                                  positions(replica, other, 2)} -
                                             r);
            if (test(other, d)) return true;
          }
        }
      }
    }
    return false;
  }

  KOKKOS_INLINE_FUNCTION bool has_room(int bucket) const {
    return state.bucket_size(replica, bucket) < state.bucket_limit;
  }

  // A sweep move rejected for want of room would break detailed balance: the sweeps flag it
  // (never silent); evaluate_vertex_move only reports bucket_full, so diagnostics do not.
  KOKKOS_INLINE_FUNCTION void report_full_bucket() const {
    Kokkos::atomic_max(&state.grid_error(replica), static_cast<int>(grid_move_into_full_bucket));
  }

  KOKKOS_INLINE_FUNCTION void insert(int vertex, int bucket) const {
    const int size = state.bucket_size(replica, bucket);
    state.bucket_members(replica, bucket, size) = vertex;
    state.bucket_size(replica, bucket) = size + 1;
    state.vertex_bucket(replica, vertex) = bucket;
  }

  KOKKOS_INLINE_FUNCTION void remove(int vertex, int bucket) const {
    const int last = state.bucket_size(replica, bucket) - 1;
    for (int m = 0; m <= last; ++m) {
      if (state.bucket_members(replica, bucket, m) == vertex) {
        state.bucket_members(replica, bucket, m) = state.bucket_members(replica, bucket, last);
        break;
      }
    }
    state.bucket_size(replica, bucket) = last;
  }
};

template <class State>
KOKKOS_INLINE_FUNCTION BeadGrid<State> bead_grid_of(const State& state, int replica, const PeriodicBox& box) {
  const int bx = state.buckets_per_axis(replica, 0), by = state.buckets_per_axis(replica, 1);
  return BeadGrid<State>{state, replica, bx, by, box.length_x / bx, box.length_y / by, box};
}

}  // namespace memtube
