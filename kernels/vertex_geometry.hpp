#pragma once
// Discrete geometry at one vertex from its ccw 1-ring: area, normal and principal curvatures by
// the shape-operator method (Ramakrishnan et al., PRE 81, 041922 (2010); METHOD.md section 2).
// Works on the ring vectors R_k = r_{n_k} - r_v (already minimum-imaged), so a move kernel can
// evaluate a trial position without writing it anywhere.
#include "vec3.hpp"

namespace memtube {

struct VertexGeometry {
  Real area;          // A_v = (1/3) sum of the incident triangle areas
  Vec3 normal;        // area-weighted unit normal
  Real c1, c2;        // principal curvatures, c1 >= c2; a sphere with outward normals gives +1/R
  Real min_face_dot;  // smallest N_f . N_f' over edge-adjacent face pairs of the fan (fold check)
  KOKKOS_INLINE_FUNCTION Real curvature_sum() const { return c1 + c2; }
  KOKKOS_INLINE_FUNCTION Real mean_curvature() const { return 0.5 * (c1 + c2); }
};

// Area and area-weighted unit normal only (cheap part, shared with the cotangent cross-check).
KOKKOS_INLINE_FUNCTION void vertex_area_and_normal(const Vec3* ring_vectors, int degree, Real& area,
                                                   Vec3& normal) {
  Vec3 area_vector{0, 0, 0};  // sum of c_k / 2: its length is the (projected) fan area
  Real face_area_sum = 0;
  for (int k = 0; k < degree; ++k) {
    const Vec3 c = cross(ring_vectors[k], ring_vectors[(k + 1) % degree]);
    face_area_sum += 0.5 * norm(c);
    area_vector = area_vector + 0.5 * c;
  }
  area = face_area_sum / 3.0;
  normal = normalized(area_vector);
}

KOKKOS_INLINE_FUNCTION VertexGeometry shape_operator_geometry(const Vec3* ring_vectors, int degree) {
  VertexGeometry g;
  vertex_area_and_normal(ring_vectors, degree, g.area, g.normal);
  const Vec3 n = g.normal;

  // Tangent basis: the first two columns of the Householder matrix that maps z onto the normal.
  const Vec3 z{0, 0, 1};
  const Vec3 a = z + n, s = z - n;
  Vec3 t1, t2;
  if (norm_squared(a) > norm_squared(s)) {
    const Vec3 w = normalized(a);  // Hh = -(I - 2 w w^T)
    t1 = Vec3{2 * w.x * w.x - 1, 2 * w.y * w.x, 2 * w.z * w.x};
    t2 = Vec3{2 * w.x * w.y, 2 * w.y * w.y - 1, 2 * w.z * w.y};
  } else {
    const Vec3 w = normalized(s);  // Hh = I - 2 w w^T
    t1 = Vec3{1 - 2 * w.x * w.x, -2 * w.y * w.x, -2 * w.z * w.x};
    t2 = Vec3{-2 * w.x * w.y, 1 - 2 * w.y * w.y, -2 * w.z * w.y};
  }

  // Tangent block of S_v = (1/A_v) sum_k (1/2) W_k H_e b_k b_k^T, accumulated without the 3x3 S.
  Real m11 = 0, m12 = 0, m22 = 0;
  g.min_face_dot = 1;
  Vec3 previous_face_normal = normalized(cross(ring_vectors[degree - 1], ring_vectors[0]));
  for (int k = 0; k < degree; ++k) {
    const Vec3 face_normal = normalized(cross(ring_vectors[k], ring_vectors[(k + 1) % degree]));
    const Vec3& f1 = previous_face_normal;  // face (v, n_{k-1}, n_k)
    const Vec3& f2 = face_normal;           // face (v, n_k, n_{k+1})
    const Real edge_length = norm(ring_vectors[k]);
    const Vec3 e = (1.0 / edge_length) * ring_vectors[k];
    g.min_face_dot = Kokkos::fmin(g.min_face_dot, dot(f1, f2));
    const Real sign = dot(e, cross(f1, f2)) < 0 ? -1.0 : 1.0;
    // H_e = 2 l cos(Phi/2) with Phi = pi + s theta, i.e. -2 s l sin(theta/2). sin(theta/2) is
    // |f1 - f2| / 2 for unit normals: exact near flat, where arccos(f1 . f2) loses half the digits.
    const Real half_angle_sine = Kokkos::fmin(1.0, 0.5 * norm(f1 - f2));
    const Real edge_curvature = -2.0 * sign * edge_length * half_angle_sine;
    const Vec3 sum_normals = f1 + f2;
    const Real sum_norm = norm(sum_normals);
    if (sum_norm > 0) {
      const Vec3 edge_normal = (1.0 / sum_norm) * sum_normals;
      const Real weight = dot(n, edge_normal);
      const Vec3 b = cross(e, edge_normal);
      const Vec3 b_tangent = b - dot(n, b) * n;
      const Real b_norm_sq = norm_squared(b_tangent);
      if (b_norm_sq > 0) {
        const Real factor = 0.5 * weight * edge_curvature / b_norm_sq;
        const Real b1 = dot(b_tangent, t1), b2 = dot(b_tangent, t2);
        m11 += factor * b1 * b1;
        m12 += factor * b1 * b2;
        m22 += factor * b2 * b2;
      }
    }
    previous_face_normal = face_normal;
  }
  const Real inverse_area = 1.0 / g.area;
  m11 *= inverse_area;
  m12 *= inverse_area;
  m22 *= inverse_area;
  const Real half_trace = 0.5 * (m11 + m22);
  const Real half_difference = 0.5 * (m11 - m22);
  const Real radius = Kokkos::sqrt(half_difference * half_difference + m12 * m12);
  g.c1 = half_trace + radius;
  g.c2 = half_trace - radius;
  return g;
}

}  // namespace memtube
