#pragma once
// Link flip (docs/method.md section 4): the edge a-b shared by triangles (a, b, c) and (a, d, b) is
// replaced by c-d; rings stay counter-clockwise: ring(a) loses b, ring(b) loses a, ring(c) gains d
// between a and b, ring(d) gains c between b and a. Only a, b, c, d change geometry.
#include "local_geometry.hpp"
#include "move_constraints.hpp"

namespace memtube {

struct FlipTrial {
  bool allowed = false;
  bool outside_cell = false;  // rejected because a corner is not in the active cell
  int corner[4];              // a, b, c, d
  int degree[4];
  int ring[4][kMaxDegree];     // rings after the flip
  VertexGeometry geometry[4];  // geometry after the flip
};

KOKKOS_INLINE_FUNCTION int ring_position(const int* ring, int degree, int vertex) {
  for (int k = 0; k < degree; ++k) {
    if (ring[k] == vertex) return k;
  }
  return -1;
}

// ring without `vertex` (which must be present)
KOKKOS_INLINE_FUNCTION int ring_without(const int* ring, int degree, int vertex, int* out) {
  int n = 0;
  for (int k = 0; k < degree; ++k) {
    if (ring[k] != vertex) out[n++] = ring[k];
  }
  return n;
}

// ring with `inserted` placed right after `after`, provided `before` follows `after`; -1 if not.
KOKKOS_INLINE_FUNCTION int ring_with(const int* ring, int degree, int after, int before, int inserted,
                                     int* out) {
  const int at = ring_position(ring, degree, after);
  if (at < 0 || ring[(at + 1) % degree] != before) return -1;
  int n = 0;
  for (int k = 0; k < degree; ++k) {
    out[n++] = ring[k];
    if (k == at) out[n++] = inserted;
  }
  return n;
}

// Flip of the edge from `a` through ring slot `slot`, evaluated into `t` (filled in place: the
// trial is large and most flip attempts end early, so it is never returned by value). `in_cell(v)`
// says whether v may take part (all four corners inside the active checkerboard cell).
template <class Batch, class InCell>
KOKKOS_INLINE_FUNCTION void evaluate_flip(FlipTrial& t, const Batch& batch, const PeriodicBox& box,
                                          const MoveConstraints& limits, int replica, int a, int slot,
                                          const InCell& in_cell) {
  t.allowed = false;
  t.outside_cell = false;
  int ring_a[kMaxDegree];
  const int degree_a = load_ring(batch, replica, a, ring_a);
  if (slot >= degree_a) return;  // empty slot of the fixed slot space
  const int b = ring_a[slot];
  const int c = ring_a[(slot + 1) % degree_a];
  const int d = ring_a[(slot + degree_a - 1) % degree_a];
  if (!in_cell(b) || !in_cell(c) || !in_cell(d)) {
    t.outside_cell = true;
    return;
  }
  int ring_b[kMaxDegree], ring_c[kMaxDegree], ring_d[kMaxDegree];
  const int degree_b = load_ring(batch, replica, b, ring_b);
  const int degree_c = load_ring(batch, replica, c, ring_c);
  const int degree_d = load_ring(batch, replica, d, ring_d);
  if (degree_a - 1 < limits.min_degree || degree_b - 1 < limits.min_degree) return;
  if (degree_c + 1 > limits.max_degree || degree_d + 1 > limits.max_degree) return;
  if (ring_position(ring_c, degree_c, d) >= 0) return;  // c-d already linked
  const Vec3 new_bond =
      box.minimum_image(vertex_position(batch, replica, d) - vertex_position(batch, replica, c));
  if (!limits.tether_ok(norm_squared(new_bond))) return;

  t.corner[0] = a;
  t.corner[1] = b;
  t.corner[2] = c;
  t.corner[3] = d;
  t.degree[0] = ring_without(ring_a, degree_a, b, t.ring[0]);
  t.degree[1] = ring_without(ring_b, degree_b, a, t.ring[1]);
  t.degree[2] = ring_with(ring_c, degree_c, a, b, d, t.ring[2]);
  t.degree[3] = ring_with(ring_d, degree_d, b, a, c, t.ring[3]);
  if (t.degree[2] < 0 || t.degree[3] < 0) return;  // inconsistent rings: never flip them
  for (int i = 0; i < 4; ++i) {
    t.geometry[i] =
        trial_geometry(batch, box, replica, t.corner[i], t.ring[i], t.degree[i], -1, Vec3{0, 0, 0});
    if (t.geometry[i].min_face_dot < limits.fold_limit) return;
  }
  t.allowed = true;
}

// Energy change of an allowed flip (fields are unchanged); fills the new energies.
template <class Batch>
KOKKOS_INLINE_FUNCTION Real flip_energy_change(const Batch& batch, int replica, const FlipTrial& t,
                                               Real (&energies)[4]) {
  const BendingParameters bending = bending_of(batch, replica);
  Real change = 0;
  for (int i = 0; i < 4; ++i) {
    const int v = t.corner[i];
    energies[i] = vertex_energy(bending, t.geometry[i].curvature_sum(),
                                batch.spontaneous_curvature(replica, v), t.geometry[i].area);
    change += energies[i] - batch.vertex_energy(replica, v);
  }
  return change;
}

template <class Batch>
KOKKOS_INLINE_FUNCTION void commit_flip(const Batch& batch, int replica, const FlipTrial& t,
                                        const Real (&energies)[4]) {
  for (int i = 0; i < 4; ++i) {
    const int v = t.corner[i];
    batch.degree(replica, v) = t.degree[i];
    for (int k = 0; k < kMaxDegree; ++k) batch.neighbors(replica, v, k) = k < t.degree[i] ? t.ring[i][k] : -1;
    store_vertex(batch, replica, v, t.geometry[i], batch.spontaneous_curvature(replica, v), energies[i]);
  }
}

}  // namespace memtube
