// The nearest point of a triangle to a point, and the feature of the triangle it lies on: the
// face's interior, one of the three edges or one of the three vertices. Pure inline functions.
//
// Method: the Voronoi regions of a triangle's features (Ericson 2005, "Real-Time Collision
// Detection", section 5.1.5), tested vertices first, then edges, then the face, with no square
// root and one division. For the triangle (a, b, c) and the point p take the six projections
//   ab_a = (b - a).(p - a)   ac_a = (c - a).(p - a)
//   ab_b = (b - a).(p - b)   ac_b = (c - a).(p - b)
//   ab_c = (b - a).(p - c)   ac_c = (c - a).(p - c)
// * p lies in vertex a's region when it projects behind a onto both edges leaving a:
//   ab_a <= 0 and ac_a <= 0; vertex b's when (a - b).(p - b) = -ab_b <= 0 and
//   (c - b).(p - b) = ac_b - ab_b <= 0; vertex c's when ac_c >= 0 and ab_c <= ac_c.
// * The unnormalised barycentric coordinates of p's projection onto the plane are
//   w_a = ab_b ac_c - ab_c ac_b,  w_b = ab_c ac_a - ab_a ac_c,  w_c = ab_a ac_b - ab_b ac_a
//   (w_a + w_b + w_c = |(b - a) x (c - a)|^2). p lies in edge ab's region when the projection is
//   beyond ab (w_c <= 0) and between the slabs of a and b (ab_a >= 0, ab_b <= 0); the nearest
//   point is then a + t (b - a), t = ab_a / (ab_a - ab_b); likewise for ca (w_b <= 0) and bc
//   (w_a <= 0).
// * Otherwise the projection lies inside: the nearest point is (w_a a + w_b b + w_c c) / sum,
//   evaluated as a + (w_b / sum)(b - a) + (w_c / sum)(c - a).
//
// Features are named by the triangle's vertex order (v0, v1, v2): Edge0 = v0-v1, Edge1 = v1-v2,
// Edge2 = v2-v0 (edge k runs from vertex k to vertex k + 1), so that a mesh's per-triangle edge
// table (mesh/triangle_mesh.hpp, TriangleMesh::triangle_edges) is indexed by the same k.
//
// Snapping. On the line where two regions meet (a point straight above an edge shared by two
// coplanar triangles) rounding decides the region, and the two triangles might both claim their
// face. With snap > 0 a face point whose barycentric coordinate of one vertex is <= snap is moved
// onto the opposite edge, and an edge point whose parameter is within snap of 0 or 1 onto the
// vertex: it moves by at most snap times the triangle's size, and the triangles sharing an edge
// then agree that a point above it lies on the edge (mesh/mesh_contacts.hpp relies on that).
#pragma once

#include <cstdint>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

enum class TriangleFeature : std::uint8_t {
  Face = 0,
  Edge0 = 1,  // v0-v1
  Edge1 = 2,  // v1-v2
  Edge2 = 3,  // v2-v0
  Vertex0 = 4,
  Vertex1 = 5,
  Vertex2 = 6,
};

constexpr bool is_edge(TriangleFeature f) {
  return f == TriangleFeature::Edge0 || f == TriangleFeature::Edge1 || f == TriangleFeature::Edge2;
}
constexpr bool is_vertex(TriangleFeature f) {
  return f == TriangleFeature::Vertex0 || f == TriangleFeature::Vertex1 ||
         f == TriangleFeature::Vertex2;
}
// k of Edge k (0, 1, 2); only for an edge
constexpr int edge_number(TriangleFeature f) {
  return static_cast<int>(f) - static_cast<int>(TriangleFeature::Edge0);
}
// k of Vertex k (0, 1, 2); only for a vertex
constexpr int vertex_number(TriangleFeature f) {
  return static_cast<int>(f) - static_cast<int>(TriangleFeature::Vertex0);
}
constexpr TriangleFeature edge_feature(int k) {
  return static_cast<TriangleFeature>(static_cast<int>(TriangleFeature::Edge0) + k);
}
constexpr TriangleFeature vertex_feature(int k) {
  return static_cast<TriangleFeature>(static_cast<int>(TriangleFeature::Vertex0) + k);
}
constexpr const char* feature_name(TriangleFeature f) {
  switch (f) {
    case TriangleFeature::Face:
      return "face";
    case TriangleFeature::Edge0:
      return "edge 0";
    case TriangleFeature::Edge1:
      return "edge 1";
    case TriangleFeature::Edge2:
      return "edge 2";
    case TriangleFeature::Vertex0:
      return "vertex 0";
    case TriangleFeature::Vertex1:
      return "vertex 1";
    case TriangleFeature::Vertex2:
      return "vertex 2";
  }
  return "?";
}

// The nearest point and its feature; (u, v, w) its barycentric coordinates (point = u v0 + v v1 +
// w v2, all >= 0, sum 1).
struct TriangleNearest {
  Vec3 point;
  TriangleFeature feature = TriangleFeature::Face;
  double u = 1.0, v = 0.0, w = 0.0;
};

namespace detail {

// The nearest point of the edge from vertex k to vertex k + 1 at parameter t (0 at vertex k),
// snapped onto a vertex where t is within snap of an end.
inline TriangleNearest on_edge(int k, double t, const Vec3& a, const Vec3& b, const Vec3& c,
                               double snap) {
  const Vec3& from = k == 0 ? a : (k == 1 ? b : c);
  const Vec3& to = k == 0 ? b : (k == 1 ? c : a);
  TriangleNearest n;
  double bary[3] = {0.0, 0.0, 0.0};
  if (t <= snap) {
    n.point = from;
    n.feature = vertex_feature(k);
    bary[k] = 1.0;
  } else if (t >= 1.0 - snap) {
    n.point = to;
    n.feature = vertex_feature((k + 1) % 3);
    bary[(k + 1) % 3] = 1.0;
  } else {
    n.point = from + t * (to - from);
    n.feature = edge_feature(k);
    bary[k] = 1.0 - t;
    bary[(k + 1) % 3] = t;
  }
  n.u = bary[0];
  n.v = bary[1];
  n.w = bary[2];
  return n;
}

inline TriangleNearest at_vertex(int k, const Vec3& a, const Vec3& b, const Vec3& c) {
  TriangleNearest n;
  n.point = k == 0 ? a : (k == 1 ? b : c);
  n.feature = vertex_feature(k);
  n.u = k == 0 ? 1.0 : 0.0;
  n.v = k == 1 ? 1.0 : 0.0;
  n.w = k == 2 ? 1.0 : 0.0;
  return n;
}

// The parameter of p's projection onto the segment from `from` to `to`, clamped to [0, 1] (0 for
// a segment of zero length).
inline double segment_parameter(const Vec3& p, const Vec3& from, const Vec3& to) {
  const Vec3 d = to - from;
  const double l2 = norm2(d);
  if (!(l2 > 0.0)) return 0.0;
  const double t = dot(p - from, d) / l2;
  return t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
}

}  // namespace detail

// The point of the triangle (a, b, c) nearest to p, and its feature (see the top of the file).
// snap >= 0 is the relative width of the band around edges and vertices in which a point counts
// as on them (0: the exact regions). A triangle of zero area gives the nearest point of its edges.
inline TriangleNearest nearest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                           const Vec3& c, double snap = 0.0) {
  const Vec3 ab = b - a, ac = c - a;
  const Vec3 pa = p - a;
  const double ab_a = dot(ab, pa), ac_a = dot(ac, pa);
  if (ab_a <= 0.0 && ac_a <= 0.0) return detail::at_vertex(0, a, b, c);

  const Vec3 pb = p - b;
  const double ab_b = dot(ab, pb), ac_b = dot(ac, pb);
  if (ab_b >= 0.0 && ac_b <= ab_b) return detail::at_vertex(1, a, b, c);

  const double w_c = ab_a * ac_b - ab_b * ac_a;
  if (w_c <= 0.0 && ab_a >= 0.0 && ab_b <= 0.0)
    return detail::on_edge(0, ab_a / (ab_a - ab_b), a, b, c, snap);

  const Vec3 pc = p - c;
  const double ab_c = dot(ab, pc), ac_c = dot(ac, pc);
  if (ac_c >= 0.0 && ab_c <= ac_c) return detail::at_vertex(2, a, b, c);

  const double w_b = ab_c * ac_a - ab_a * ac_c;
  if (w_b <= 0.0 && ac_a >= 0.0 && ac_c <= 0.0)  // edge 2, from c (t = 0) to a (t = 1)
    return detail::on_edge(2, 1.0 - ac_a / (ac_a - ac_c), a, b, c, snap);

  const double w_a = ab_b * ac_c - ab_c * ac_b;
  const double along_bc = ac_b - ab_b, beyond_c = ab_c - ac_c;  // (c-b).(p-b), (b-c).(p-c)
  if (w_a <= 0.0 && along_bc >= 0.0 && beyond_c >= 0.0)
    return detail::on_edge(1, along_bc / (along_bc + beyond_c), a, b, c, snap);

  const double sum = w_a + w_b + w_c;
  if (!(sum > 0.0)) {
    // zero area (or rounding on a sliver): the nearest of the three edges' points
    TriangleNearest best;
    double best_d2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const Vec3& from = k == 0 ? a : (k == 1 ? b : c);
      const Vec3& to = k == 0 ? b : (k == 1 ? c : a);
      const TriangleNearest n =
          detail::on_edge(k, detail::segment_parameter(p, from, to), a, b, c, snap);
      const double d2 = norm2(p - n.point);
      if (k == 0 || d2 < best_d2) {
        best = n;
        best_d2 = d2;
      }
    }
    return best;
  }
  const double u = w_a / sum, v = w_b / sum, w = w_c / sum;
  if (snap > 0.0 && (u <= snap || v <= snap || w <= snap)) {
    // within the band of an edge (one coordinate small) or of a vertex (two small)
    const int small = (u <= snap) + (v <= snap) + (w <= snap);
    if (small >= 2) return detail::at_vertex(u > snap ? 0 : (v > snap ? 1 : 2), a, b, c);
    // the edge opposite the small coordinate: u -> edge 1 (b-c), v -> edge 2 (c-a), w -> edge 0
    if (u <= snap) return detail::on_edge(1, detail::segment_parameter(p, b, c), a, b, c, snap);
    if (v <= snap) return detail::on_edge(2, detail::segment_parameter(p, c, a), a, b, c, snap);
    return detail::on_edge(0, detail::segment_parameter(p, a, b), a, b, c, snap);
  }
  TriangleNearest n;
  n.point = a + v * ab + w * ac;  // exact in the plane's constant coordinate if axis-aligned
  n.feature = TriangleFeature::Face;
  n.u = u;
  n.v = v;
  n.w = w;
  return n;
}

}  // namespace wetdem
