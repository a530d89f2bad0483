// Sphere-mesh contacts (mesh/mesh_contacts.hpp), one contact per smooth region: a flat square of
// two triangles (on its shared edge, and anywhere over it), a flat fan of four (on the shared
// vertex, beside it over a spoke, anywhere over it), two faces meeting in a 90 degree concave
// edge (two contacts), a cube's convex edge (one edge contact along the bisector) and convex
// corner (one vertex contact, whichever way its faces are split), the reach, and a candidate
// list that lacks a neighbour.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>
#include <random>

#include "unit/mesh_shapes.hpp"
#include "wetdem/mesh/mesh_contacts.hpp"
#include "wetdem/mesh/triangle_mesh.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

std::vector<std::uint32_t> all_triangles(const TriangleMesh& mesh) {
  std::vector<std::uint32_t> all(mesh.triangle_count());
  std::iota(all.begin(), all.end(), 0u);
  return all;
}

std::vector<MeshContact> contacts(const TriangleMesh& mesh, const Vec3& x, double r,
                                  double reach = 0.0) {
  return find_mesh_contacts(mesh, x, r, reach, all_triangles(mesh));
}

// The unit square at z = 0 as two triangles sharing the diagonal from (0, 0) to (1, 1).
TriangleMesh flat_square() {
  const Vec3 p[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  return mesh_of({{p[0], p[1], p[2]}, {p[0], p[2], p[3]}}).mesh;
}

// A fan of four triangles about the origin with spokes along +x, +y, -x, -y (a diamond).
TriangleMesh flat_fan() {
  const Vec3 o{0, 0, 0}, px{1, 0, 0}, py{0, 1, 0}, nx{-1, 0, 0}, ny{0, -1, 0};
  return mesh_of({{o, px, py}, {o, py, nx}, {o, nx, ny}, {o, ny, px}}).mesh;
}

}  // namespace

TEST(MeshContacts, FlatSquareSharedEdgeGivesOneContact) {
  const TriangleMesh mesh = flat_square();
  const double r = 0.1, h = 0.09;
  const auto cs = contacts(mesh, {0.5, 0.5, h}, r);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, MeshFeatureKind::Edge);
  EXPECT_NEAR(cs[0].gap, h - r, 1e-15);
  EXPECT_NEAR(cs[0].normal.z, 1.0, 1e-15);
  EXPECT_NEAR(cs[0].point.x, 0.5, 1e-15);
  EXPECT_NEAR(cs[0].point.y, 0.5, 1e-15);
  EXPECT_EQ(cs[0].triangle, 0u);  // the lower of the edge's two triangles
  // the feature index is the mesh's diagonal edge
  const auto& ends = mesh.edge_vertices[cs[0].feature_index];
  EXPECT_EQ(mesh.vertices[ends[0]] + mesh.vertices[ends[1]], Vec3(1, 1, 0));
}

TEST(MeshContacts, FlatSquareAnywhereGivesOneContactWithTheExactGap) {
  const TriangleMesh mesh = flat_square();
  const double r = 0.1;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> in(0.02, 0.98), height(0.01, 0.0999);
  int on_edge = 0;
  for (int i = 0; i < 3000; ++i) {
    const double t = in(rng);
    // every third point exactly over the diagonal, the others anywhere
    const Vec3 x = i % 3 == 0 ? Vec3{t, t, height(rng)} : Vec3{t, in(rng), height(rng)};
    const auto cs = contacts(mesh, x, r);
    ASSERT_EQ(cs.size(), 1u) << "at (" << x.x << ", " << x.y << ", " << x.z << ")";
    EXPECT_NEAR(cs[0].gap, x.z - r, 1e-15);
    EXPECT_NEAR(cs[0].normal.z, 1.0, 1e-12);
    on_edge += cs[0].kind == MeshFeatureKind::Edge;
  }
  EXPECT_GE(on_edge, 1000);  // the diagonal's points all give the edge
  // beyond the square's border: one contact with the border edge
  const auto side = contacts(mesh, {1.05, 0.4, 0.05}, r);
  ASSERT_EQ(side.size(), 1u);
  EXPECT_EQ(side[0].kind, MeshFeatureKind::Edge);
  EXPECT_NEAR(side[0].gap, std::sqrt(0.05 * 0.05 * 2) - r, 1e-15);
}

TEST(MeshContacts, FlatFanSharedVertexGivesOneContact) {
  const TriangleMesh mesh = flat_fan();
  const double r = 0.1, h = 0.07;
  const auto cs = contacts(mesh, {0, 0, h}, r);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, MeshFeatureKind::Vertex);
  EXPECT_EQ(mesh.vertices[cs[0].feature_index], Vec3(0, 0, 0));
  EXPECT_NEAR(cs[0].gap, h - r, 1e-15);
  EXPECT_NEAR(cs[0].normal.z, 1.0, 1e-15);
}

TEST(MeshContacts, FlatFanBesideTheVertexOverASpokeGivesOneContact) {
  // over the +x spoke, 0.02 from the centre: the spoke's two triangles report the spoke, the
  // other two the centre vertex (0.02 farther sideways). A rule that keeps a vertex contact
  // whenever no face has one would count the vertex too; the vertex is no local minimum.
  const TriangleMesh mesh = flat_fan();
  const double r = 0.1, h = 0.07;
  const auto cs = contacts(mesh, {0.02, 0, h}, r);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, MeshFeatureKind::Edge);
  EXPECT_NEAR(cs[0].gap, h - r, 1e-15);
  EXPECT_NEAR(cs[0].point.x, 0.02, 1e-15);
  // anywhere over the fan's inside: one contact, the exact gap
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> in(-0.9, 0.9), height(0.01, 0.0999);
  for (int i = 0; i < 3000; ++i) {
    Vec3 x{in(rng), in(rng), height(rng)};
    if (std::abs(x.x) + std::abs(x.y) > 0.9) continue;
    if (i % 4 == 0) x.y = 0.0;        // over a spoke
    if (i % 4 == 1) x.x = x.y = 0.0;  // over the centre
    const auto c = contacts(mesh, x, r);
    ASSERT_EQ(c.size(), 1u) << "at (" << x.x << ", " << x.y << ", " << x.z << ")";
    EXPECT_NEAR(c[0].gap, x.z - r, 1e-15);
  }
}

TEST(MeshContacts, ConcaveInnerEdgeGivesTwoFaceContacts) {
  // a floor (z = 0) and a wall (x = 0) meeting at 90 degrees along the y axis
  const Vec3 o{0, 0, 0}, f1{1, 0, 0}, f2{1, 1, 0}, f3{0, 1, 0}, w2{0, 1, 1}, w3{0, 0, 1};
  const TriangleMesh mesh = mesh_of({{o, f1, f2}, {o, f2, f3}, {o, f3, w2}, {o, w2, w3}}).mesh;
  const double r = 0.1;
  const auto cs = contacts(mesh, {0.09, 0.3, 0.08}, r);
  ASSERT_EQ(cs.size(), 2u);
  for (const auto& c : cs) EXPECT_EQ(c.kind, MeshFeatureKind::Face);
  // the floor's contact (triangle 1: the half with y > x) and the wall's (triangle 2: z < y)
  EXPECT_EQ(cs[0].triangle, 1u);
  EXPECT_NEAR(cs[0].gap, 0.08 - r, 1e-15);
  EXPECT_NEAR(cs[0].normal.z, 1.0, 1e-15);
  EXPECT_EQ(cs[1].triangle, 2u);
  EXPECT_NEAR(cs[1].gap, 0.09 - r, 1e-15);
  EXPECT_NEAR(cs[1].normal.x, 1.0, 1e-15);
  // on the bisector, two equal contacts; the concave edge itself gives none
  const auto bis = contacts(mesh, {0.08, 0.6, 0.08}, r);
  ASSERT_EQ(bis.size(), 2u);
  EXPECT_NEAR(bis[0].gap, bis[1].gap, 1e-15);
  EXPECT_NEAR(dot(bis[0].normal, bis[1].normal), 0.0, 1e-14);
}

TEST(MeshContacts, ConvexCubeEdgeGivesOneEdgeContactAlongTheBisector) {
  const TriangleMesh mesh = mesh_of(cube_triangles({0, 0, 0}, {1, 1, 1})).mesh;
  const double r = 0.1, a = 0.05;
  const auto cs = contacts(mesh, {1 + a, 0.3, 1 + a}, r);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, MeshFeatureKind::Edge);
  EXPECT_NEAR(cs[0].gap, a * std::sqrt(2.0) - r, 1e-15);
  EXPECT_NEAR(cs[0].normal.x, std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(cs[0].normal.y, 0.0, 1e-15);
  EXPECT_NEAR(cs[0].normal.z, std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(norm(cs[0].point - Vec3{1, 0.3, 1}), 0.0, 1e-15);
  const auto& ends = mesh.edge_vertices[cs[0].feature_index];
  EXPECT_EQ(mesh.vertices[ends[0]].x, 1.0);
  EXPECT_EQ(mesh.vertices[ends[0]].z, 1.0);
  EXPECT_EQ(mesh.vertices[ends[1]].x, 1.0);
  EXPECT_EQ(mesh.vertices[ends[1]].z, 1.0);
  // over a face of the cube: one face contact
  const auto face = contacts(mesh, {0.4, 0.7, 1.06}, r);
  ASSERT_EQ(face.size(), 1u);
  EXPECT_EQ(face[0].kind, MeshFeatureKind::Face);
  EXPECT_NEAR(face[0].gap, 0.06 - r, 1e-15);
}

TEST(MeshContacts, ConvexCornerGivesOneVertexContactWhicheverTheSplit) {
  // faces split along the diagonals that hold the corner (1, 1, 1), and along the others: then
  // a triangle of each face beside the corner has its nearest point on its diagonal, which the
  // corner's triangle does not share as its nearest feature, and it gives no contact
  const Vec3 corner{1, 1, 1};
  for (const Vec3* avoid : {static_cast<const Vec3*>(nullptr), &corner}) {
    const TriangleMesh mesh = mesh_of(cube_triangles({0, 0, 0}, {1, 1, 1}, avoid)).mesh;
    const double r = 0.1, a = 0.04;
    // a reach beyond the whole cube: every triangle's nearest point is within it
    const auto cs = contacts(mesh, {1 + a, 1 + a, 1 + a}, r, 10.0);
    ASSERT_EQ(cs.size(), 1u) << (avoid ? "split away from the corner" : "split at the corner");
    EXPECT_EQ(cs[0].kind, MeshFeatureKind::Vertex);
    EXPECT_EQ(mesh.vertices[cs[0].feature_index], corner);
    EXPECT_NEAR(cs[0].gap, a * std::sqrt(3.0) - r, 1e-15);
    EXPECT_NEAR(cs[0].normal.x, 1 / std::sqrt(3.0), 1e-15);
  }
}

TEST(MeshContacts, ReachCountsNearContactsAndTheCandidatesNeedNotHoldTheNeighbours) {
  const TriangleMesh mesh = flat_square();
  const double r = 0.1;
  const Vec3 above{0.3, 0.6, r + 0.05};
  EXPECT_TRUE(contacts(mesh, above, r).empty());
  const auto near = contacts(mesh, above, r, 0.06);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_NEAR(near[0].gap, 0.05, 1e-15);
  // on the shared edge with only one of its triangles as candidate: the other is looked up
  const std::uint32_t only[1] = {1};
  const auto cs = find_mesh_contacts(mesh, {0.5, 0.5, 0.09}, r, 0.0, only);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, MeshFeatureKind::Edge);
  EXPECT_EQ(cs[0].triangle, 1u);
  // repeated candidates, in any order, give the same contacts
  const std::uint32_t twice[4] = {1, 0, 1, 0};
  MeshContactScratch scratch;
  std::vector<MeshContact> out;
  find_mesh_contacts(mesh, {0.5, 0.5, 0.09}, r, 0.0, twice, scratch, out);
  find_mesh_contacts(mesh, {0.2, 0.7, 0.09}, r, 0.0, twice, scratch, out);  // appended
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].triangle, 0u);
  EXPECT_EQ(out[0].kind, MeshFeatureKind::Edge);
  EXPECT_EQ(out[1].kind, MeshFeatureKind::Face);
  EXPECT_EQ(out[1].triangle, 1u);
}

TEST(MeshContacts, CentreOnTheSurfaceTakesTheTriangleNormal) {
  const TriangleMesh mesh = flat_square();
  const auto cs = contacts(mesh, {0.7, 0.2, 0.0}, 0.1);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].gap, -0.1);
  EXPECT_EQ(cs[0].normal, mesh.normals[cs[0].triangle]);
}

TEST(MeshContacts, RotatedFlatSquaresGiveOneContactOverTheirSharedEdge) {
  // flat quads of random shape in random planes, the sphere's centre straight above a point of
  // the shared edge (as rounded): the edge's two triangles must agree (the snap band), never
  // both claim their face, never neither
  std::mt19937_64 rng(2001);
  std::uniform_real_distribution<double> u(-1.0, 1.0), t(0.05, 0.95), height(0.01, 0.09);
  const double r = 0.1;
  int edge_contacts = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Vec3 n{u(rng), u(rng), u(rng)};
    n = n * (1.0 / norm(n));
    Vec3 e1 = cross(n, Vec3{u(rng), u(rng), u(rng)});
    e1 = e1 * (1.0 / norm(e1));
    const Vec3 e2 = cross(n, e1);
    const Vec3 o{u(rng), u(rng), u(rng)};
    auto in_plane = [&](double a, double b) { return o + a * e1 + b * e2; };
    // a convex quad p0 p1 p2 p3 split along p0-p2
    const Vec3 p0 = in_plane(0, 0), p1 = in_plane(1 + 0.3 * u(rng), 0.3 * u(rng)),
               p2 = in_plane(1 + 0.3 * u(rng), 1 + 0.3 * u(rng)),
               p3 = in_plane(0.3 * u(rng), 1 + 0.3 * u(rng));
    const TriangleMesh mesh = mesh_of({{p0, p1, p2}, {p0, p2, p3}}).mesh;
    const Vec3 side = mesh.normals[0];
    for (int i = 0; i < 25; ++i) {
      const double h = height(rng);
      const Vec3 x = p0 + t(rng) * (p2 - p0) + h * side;
      const auto cs = contacts(mesh, x, r);
      ASSERT_EQ(cs.size(), 1u) << "trial " << trial << ", point " << i;
      EXPECT_NEAR(cs[0].gap, h - r, 1e-12);
      edge_contacts += cs[0].kind == MeshFeatureKind::Edge;
    }
  }
  EXPECT_EQ(edge_contacts, 400 * 25);
}

TEST(MeshContacts, RotatedFlatFansGiveOneContactOverTheirVertexAndSpokes) {
  std::mt19937_64 rng(2013);
  std::uniform_real_distribution<double> u(-1.0, 1.0), t(0.05, 0.95), height(0.01, 0.09),
      jitter(-0.4, 0.4);
  const double r = 0.1;
  for (int trial = 0; trial < 300; ++trial) {
    Vec3 n{u(rng), u(rng), u(rng)};
    n = n * (1.0 / norm(n));
    Vec3 e1 = cross(n, Vec3{u(rng), u(rng), u(rng)});
    e1 = e1 * (1.0 / norm(e1));
    const Vec3 e2 = cross(n, e1);
    const Vec3 o{u(rng), u(rng), u(rng)};
    // five spokes at jittered angles about o
    std::vector<Vec3> rim;
    for (int k = 0; k < 5; ++k) {
      const double angle = 2 * std::numbers::pi * (k + jitter(rng)) / 5;
      rim.push_back(o + (0.8 + 0.4 * t(rng)) * (std::cos(angle) * e1 + std::sin(angle) * e2));
    }
    std::vector<Corners> tris;
    for (int k = 0; k < 5; ++k) tris.push_back({o, rim[k], rim[(k + 1) % 5]});
    const TriangleMesh mesh = mesh_of(tris).mesh;
    const Vec3 side = mesh.normals[0];
    for (int i = 0; i < 20; ++i) {
      const double h = height(rng);
      // over the vertex, or over a point of a spoke
      const Vec3 x = (i % 2 == 0 ? o : o + 0.3 * t(rng) * (rim[i % 5] - o)) + h * side;
      const auto cs = contacts(mesh, x, r);
      ASSERT_EQ(cs.size(), 1u) << "trial " << trial << ", point " << i;
      EXPECT_NEAR(cs[0].gap, h - r, 1e-12);
      EXPECT_EQ(cs[0].kind, i % 2 == 0 ? MeshFeatureKind::Vertex : MeshFeatureKind::Edge);
    }
  }
}
