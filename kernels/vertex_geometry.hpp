#pragma once
// Discrete geometry at one vertex from its ccw 1-ring: area, normal and principal curvatures by
// the shape-operator method (Ramakrishnan et al., PRE 81, 041922 (2010); docs/method.md section 2).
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
  // Face normals N_f = c_k / |c_k| with c_k = R_k x R_{k+1}: the same products give the area and
  // the area-weighted normal, so each is computed once.
  Vec3 face_products[kMaxDegree], face_normals[kMaxDegree];
  Vec3 area_vector{0, 0, 0};
  Real face_area_sum = 0;
  for (int k = 0; k < degree; ++k) {
    const Vec3 c = cross(ring_vectors[k], ring_vectors[k + 1 < degree ? k + 1 : 0]);
    const Real length = norm(c);
    face_area_sum += length;
    area_vector = area_vector + c;
    face_products[k] = c;
    face_normals[k] = (1.0 / length) * c;
  }
  g.area = face_area_sum / 6.0;  // (1/3) of the sum of the triangle areas |c_k| / 2
  g.normal = normalized(area_vector);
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
  // Per edge R_k between faces f1 = (v, n_{k-1}, n_k) and f2 = (v, n_k, n_{k+1}), with
  // u = f1 + f2 (|u| = 2 cos(theta/2)) and d = f1 - f2 (|d| = 2 sin(theta/2), exact near flat):
  // edge normal u / |u|, W = n . u / |u|, H_e = -2 s l sin(theta/2) = -s |R_k| |d|, and b_k is
  // along R_k x u, whose tangent components are (b . t1, b . t2) because t1, t2 are normal to n.
  // b b^T / |b_t|^2 does not depend on the length of b, so b needs no normalisation.
  Real m11 = 0, m12 = 0, m22 = 0;
  Real min_face_dot = 1;
  for (int k = 0; k < degree; ++k) {
    const Vec3& f1 = face_normals[k > 0 ? k - 1 : degree - 1];
    const Vec3& f2 = face_normals[k];
    const Vec3& edge = ring_vectors[k];
    const Vec3 u = f1 + f2, d = f1 - f2;
    const Real u_squared = norm_squared(u), d_squared = norm_squared(d);
    const Real face_dot = 0.25 * (u_squared - d_squared);  // f1 . f2 for unit normals
    min_face_dot = face_dot < min_face_dot ? face_dot : min_face_dot;
    if (!(u_squared > 0)) continue;  // faces folded flat onto each other: no edge normal
    const Vec3 b = cross(edge, u);
    const Real b1 = dot(b, t1), b2 = dot(b, t2);
    const Real b_squared = b1 * b1 + b2 * b2;
    if (!(b_squared > 0)) continue;
    // s = sign of R_k . (f1 x f2), the same as the side of face f1 on which n_{k+1} lies.
    const Real sign =
        dot(face_products[k > 0 ? k - 1 : degree - 1], ring_vectors[k + 1 < degree ? k + 1 : 0]) < 0 ? -1.0
                                                                                                     : 1.0;
    // (1/2) W H_e / |b_t|^2 = -(1/2) s (n . u) |R_k| |d| / (|u| |b_t|^2)
    // one division and one root: |R_k| |d| / (|u| |b_t|^2) = sqrt(|R_k|^2 |d|^2 / (|u|^2 |b_t|^4))
    const Real factor = -0.5 * sign * dot(n, u) *
                        Kokkos::sqrt(norm_squared(edge) * d_squared / (u_squared * b_squared * b_squared));
    m11 += factor * b1 * b1;
    m12 += factor * b1 * b2;
    m22 += factor * b2 * b2;
  }
  g.min_face_dot = min_face_dot;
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
