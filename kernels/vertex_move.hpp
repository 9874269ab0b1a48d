#pragma once
// Displacement of one vertex (docs/method.md section 4): hard constraints, then the trial geometry of
// the vertex and its ring (the complete set whose curvature changes).
#include "bead_grid.hpp"
#include "local_geometry.hpp"
#include "move_constraints.hpp"

namespace memtube {

struct VertexMoveTrial {
  bool allowed = false;      // every hard constraint holds
  bool bucket_full = false;  // rejected only because the bead grid had no room
  int degree = 0;
  int ring[kMaxDegree];
  int new_bucket = -1;
  VertexGeometry centre;                  // the moved vertex
  VertexGeometry neighbours[kMaxDegree];  // its ring, in ring order
};

// Evaluates moving `vertex` to `trial` (already wrapped into the box): tethers, beads, bucket
// room, then geometry and folds. Reads only.
template <class Batch, class Grid>
KOKKOS_INLINE_FUNCTION VertexMoveTrial evaluate_vertex_move(const Batch& batch, const PeriodicBox& box,
                                                            const Grid& grid, const MoveConstraints& limits,
                                                            int replica, int vertex, const Vec3& trial) {
  VertexMoveTrial t;
  t.degree = load_ring(batch, replica, vertex, t.ring);
  for (int k = 0; k < t.degree; ++k) {
    const Vec3 bond = box.minimum_image(vertex_position(batch, replica, t.ring[k]) - trial);
    if (!limits.tether_ok(norm_squared(bond))) return t;
  }
  if (grid.overlaps(batch.positions, trial, vertex, limits.bead_diameter_squared)) return t;
  t.new_bucket = grid.bucket_of(trial);
  if (t.new_bucket != grid.state.vertex_bucket(replica, vertex) && !grid.has_room(t.new_bucket)) {
    t.bucket_full = true;
    return t;
  }
  t.centre = trial_geometry(batch, box, replica, vertex, t.ring, t.degree, vertex, trial);
  if (t.centre.min_face_dot < limits.fold_limit) return t;
  for (int k = 0; k < t.degree; ++k) {
    int ring[kMaxDegree];
    const int degree = load_ring(batch, replica, t.ring[k], ring);
    t.neighbours[k] = trial_geometry(batch, box, replica, t.ring[k], ring, degree, vertex, trial);
    if (t.neighbours[k].min_face_dot < limits.fold_limit) return t;
  }
  t.allowed = true;
  return t;
}

// Wraps a position into the primary box on the periodic axes (positions stay in [0, L)).
KOKKOS_INLINE_FUNCTION Vec3 wrap_into_box(const PeriodicBox& box, Vec3 r) {
  if (box.periodic_x) r.x = wrap_coordinate(r.x, box.length_x);
  if (box.periodic_y) r.y = wrap_coordinate(r.y, box.length_y);
  return r;
}

// Moves the vertex: position, bead bucket, and the caches of the vertex and its ring. Fields of
// the ring are unchanged (the moved vertex hosts no field); `centre_field` is H0 at the vertex.
template <class Batch, class Grid>
KOKKOS_INLINE_FUNCTION void commit_vertex_move(const Batch& batch, const Grid& grid, int replica, int vertex,
                                               const Vec3& trial, const VertexMoveTrial& t, Real centre_field,
                                               Real centre_energy, const Real* neighbour_energies) {
  batch.positions(replica, vertex, 0) = trial.x;
  batch.positions(replica, vertex, 1) = trial.y;
  batch.positions(replica, vertex, 2) = trial.z;
  const int old_bucket = grid.state.vertex_bucket(replica, vertex);
  if (t.new_bucket != old_bucket) {
    grid.remove(vertex, old_bucket);
    grid.insert(vertex, t.new_bucket);
  }
  store_vertex(batch, replica, vertex, t.centre, centre_field, centre_energy);
  for (int k = 0; k < t.degree; ++k) {
    const int u = t.ring[k];
    store_vertex(batch, replica, u, t.neighbours[k], batch.spontaneous_curvature(replica, u),
                 neighbour_energies[k]);
  }
}

// Energy change of a move of a vertex that hosts no field: its own field value changes with its
// position, the ring keeps its fields. Fills the new energies for commit_vertex_move.
template <class Batch>
KOKKOS_INLINE_FUNCTION Real free_vertex_energy_change(const Batch& batch, int replica, int vertex,
                                                      const VertexMoveTrial& t, Real centre_field,
                                                      Real& centre_energy, Real* neighbour_energies) {
  const BendingParameters bending = bending_of(batch, replica);
  centre_energy = vertex_energy(bending, t.centre.curvature_sum(), centre_field, t.centre.area);
  Real change = centre_energy - batch.vertex_energy(replica, vertex);
  for (int k = 0; k < t.degree; ++k) {
    const int u = t.ring[k];
    neighbour_energies[k] = vertex_energy(bending, t.neighbours[k].curvature_sum(),
                                          batch.spontaneous_curvature(replica, u), t.neighbours[k].area);
    change += neighbour_energies[k] - batch.vertex_energy(replica, u);
  }
  return change;
}

}  // namespace memtube
