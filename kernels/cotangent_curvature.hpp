#pragma once
// Independent cross-check of the mean curvature: cotangent Laplace-Beltrami operator with the
// mixed Voronoi area (Meyer, Desbrun, Schroeder, Barr 2003). C1 + C2 = K_v . N_v.
#include "vertex_geometry.hpp"

namespace memtube {

KOKKOS_INLINE_FUNCTION Real cotangent_of_angle(const Vec3& u, const Vec3& w) {
  return dot(u, w) / norm(cross(u, w));
}

// Mean curvature H = (C1 + C2)/2 at the vertex with ring vectors R_k, normal from the fan.
KOKKOS_INLINE_FUNCTION Real cotangent_mean_curvature(const Vec3* ring_vectors, int degree) {
  Vec3 laplacian{0, 0, 0};  // sum over faces of cot-weighted (r_v - r_j)
  Real mixed_area = 0;
  for (int k = 0; k < degree; ++k) {
    const Vec3 ra = ring_vectors[k], rb = ring_vectors[(k + 1) % degree];  // face (v, a, b)
    const Vec3 ab = rb - ra;
    const Real cot_at_a = cotangent_of_angle(-1.0 * ra, ab);         // angle at a, opposite v-b
    const Real cot_at_b = cotangent_of_angle(-1.0 * rb, -1.0 * ab);  // angle at b, opposite v-a
    laplacian = laplacian - cot_at_b * ra - cot_at_a * rb;
    const Real face_area = 0.5 * norm(cross(ra, rb));
    const bool obtuse_at_v = dot(ra, rb) < 0;
    const bool obtuse_elsewhere = cot_at_a < 0 || cot_at_b < 0;
    if (obtuse_at_v) {
      mixed_area += 0.5 * face_area;
    } else if (obtuse_elsewhere) {
      mixed_area += 0.25 * face_area;
    } else {
      mixed_area += 0.125 * (norm_squared(ra) * cot_at_b + norm_squared(rb) * cot_at_a);
    }
  }
  Real area;
  Vec3 normal;
  vertex_area_and_normal(ring_vectors, degree, area, normal);
  const Vec3 mean_curvature_normal = (0.5 / mixed_area) * laplacian;
  return 0.5 * dot(mean_curvature_normal, normal);
}

}  // namespace memtube
