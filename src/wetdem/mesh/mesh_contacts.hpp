// The contacts of a sphere (a particle: centre x, radius r) with a triangle mesh: one contact per
// smooth piece of surface the sphere touches, each with its gap, normal, contact point and the
// mesh feature (face, edge or vertex) it lies on.
//
// For every candidate triangle T the nearest point q of T to x (mesh/triangle_geometry.hpp) lies
// on a feature of T: its face, one of its edges or one of its vertices. As a contact:
//   gap      s = |x - q| - r                 [m]  (negative: overlap)
//   normal   n = (x - q) / |x - q|           [-]  from the surface to the centre (T's normal
//                                                 where x lies on the surface itself)
//   point    q                               [m]
// The triangles' nearest points are not the contacts: the triangles around an edge or a vertex
// report it once each, and a triangle beside the place where the sphere touches reports a point
// of its border that the sphere does not push against. The rule:
//
//   A contact is a point of the surface where the distance to x has a local minimum. q is one
//   when it is the nearest point of every triangle around it:
//   * a face point always is (its triangle is the only one about it);
//   * a point of edge e counts when every triangle sharing e reports e as its nearest feature
//     (or, within the snap band, one of e's two ends), and then once for e;
//   * a vertex counts when every triangle sharing it reports that vertex, and then once.
//
// Source: the face > edge > vertex order of Kremmer & Favier (2001, "A method for representing
// boundaries in discrete element modelling, part I", Int. J. Numer. Meth. Engng 51, 1407-1421):
// an edge or vertex contact is kept only where no triangle about it has a face contact. That
// faces-only rule is not enough: it would also keep an edge or vertex whose neighbour's nearest
// point lies elsewhere (and so nearer). The rule above drops those too. So
//   * a sphere over a flat mesh gets one contact wherever it sits: over a face; over an edge
//     shared by two coplanar triangles (both report the edge: one edge contact, gap h - r); over
//     a vertex shared by a fan (all report it: one); and just beside a fan's centre, over a spoke
//     (the spoke's two triangles report the spoke, the others the centre vertex, which is
//     dropped: the faces-only rule keeps it as a second contact);
//   * in a concave (inner) edge, two face contacts, each along its face's normal;
//   * over a convex edge (outside both faces' slabs), one edge contact, along the line from the
//     edge to the centre (the bisector where x is on it); over a convex corner one vertex
//     contact. A face split by the diagonal that misses the corner has a triangle whose nearest
//     point lies on the diagonal while its neighbour reports the corner: dropped (the faces-only
//     rule keeps it).
// Where x lies on a border between two regions (straight over a shared edge, in a tilted plane)
// rounding can make both triangles claim their face, two contacts where there is one: the nearest
// points are computed with a snap band (snap = 1e-9 of the triangle's size,
// mesh/triangle_geometry.hpp), inside which both report the edge.
//
// The rule needs the nearest point of every triangle about an edge or vertex; those the candidate
// list lacks are evaluated from the mesh's adjacency, so the result depends on the list only
// through the contacts it holds (a list that holds every triangle within r + reach of x, as the
// triangle grid gives, finds them all). The contacts come in the order of their triangles
// (ascending), each named by the lowest candidate that reports its feature; `kind` and
// `feature_index` (the mesh's triangle, edge or vertex) identify the feature, a contact record's
// key.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "wetdem/core/vec3.hpp"
#include "wetdem/mesh/triangle_geometry.hpp"
#include "wetdem/mesh/triangle_mesh.hpp"

namespace wetdem {

enum class MeshFeatureKind : std::uint8_t { Face = 0, Edge = 1, Vertex = 2 };

struct MeshContact {
  double gap = 0.0;                                 // |x - q| - r [m]
  Vec3 normal;                                      // unit, from the surface to the centre [-]
  Vec3 point;                                       // q, on the surface [m]
  std::uint32_t triangle = 0;                       // the lowest candidate reporting the feature
  TriangleFeature feature = TriangleFeature::Face;  // the feature on that triangle
  MeshFeatureKind kind = MeshFeatureKind::Face;
  std::uint32_t feature_index = 0;  // the mesh's triangle, edge or vertex index
};

// The relative snap band of the nearest points (mesh/triangle_geometry.hpp).
inline constexpr double mesh_feature_snap = 1e-9;

// Buffers kept between calls, so the per-particle call does not allocate.
struct MeshContactScratch {
  struct Evaluated {
    std::uint32_t triangle;
    TriangleNearest nearest;
  };
  std::vector<Evaluated> evaluated;  // the candidates, ascending, then those looked up beside
  std::vector<std::pair<MeshFeatureKind, std::uint32_t>> decided;  // edges, vertices done
};

// The contacts of the sphere (centre, radius) with the mesh whose gap s <= reach (0: touching;
// > 0: also those within reach, e.g. a bridge's rupture distance), found among the candidate
// triangles (indices of the mesh, in any order, repeats allowed; e.g. TriangleGrid::candidates
// of a grid whose reach is at least radius + reach). They are appended to `contacts` (which is
// not cleared).
// With smooth_cos < 1, contacts whose triangles share a corner and whose normals differ by less
// than the angle of that cosine (n_a . n_b >= smooth_cos) are one smooth surface (a faceted
// cylinder's neighbouring facets): of each such group, chained through shared corners, only the
// deepest contact is kept (ties: the lowest triangle), as a smooth surface touches a sphere once.
// A concave corner steeper than the angle keeps a contact on each face.
void find_mesh_contacts(const TriangleMesh& mesh, const Vec3& centre, double radius, double reach,
                        std::span<const std::uint32_t> candidates, MeshContactScratch& scratch,
                        std::vector<MeshContact>& contacts, double smooth_cos = 1.0);

// The contact at the nearest point `near` of triangle t to the sphere (centre, radius), as
// find_mesh_contacts makes it, named as the triangle's face (a face point is always a contact;
// find_mesh_contacts renames an edge's or a vertex's).
MeshContact contact_at(const TriangleMesh& mesh, std::uint32_t t, const TriangleNearest& near,
                       const Vec3& centre, double radius);

// The same, into a new vector.
std::vector<MeshContact> find_mesh_contacts(const TriangleMesh& mesh, const Vec3& centre,
                                            double radius, double reach,
                                            std::span<const std::uint32_t> candidates);

}  // namespace wetdem
