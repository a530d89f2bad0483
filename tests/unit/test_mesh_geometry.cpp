// The nearest point of a triangle (mesh/triangle_geometry.hpp): hand-worked points in each of the
// seven regions of the triangle (0,0,0), (1,0,0), (0,1,0); the snap band; a zero-area triangle;
// and, on random triangles, that the point is no farther than any point of the triangle and lies
// on the feature it names.
#include <gtest/gtest.h>

#include <random>

#include "wetdem/mesh/triangle_geometry.hpp"

using namespace wetdem;

namespace {

const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};

void expect_nearest(const Vec3& p, const Vec3& q, TriangleFeature feature, double u, double v,
                    double w) {
  const TriangleNearest n = nearest_on_triangle(p, a, b, c);
  EXPECT_EQ(n.feature, feature) << feature_name(n.feature) << " for (" << p.x << ", " << p.y << ", "
                                << p.z << ")";
  EXPECT_NEAR(n.point.x, q.x, 1e-15);
  EXPECT_NEAR(n.point.y, q.y, 1e-15);
  EXPECT_NEAR(n.point.z, q.z, 1e-15);
  EXPECT_NEAR(n.u, u, 1e-15);
  EXPECT_NEAR(n.v, v, 1e-15);
  EXPECT_NEAR(n.w, w, 1e-15);
}

}  // namespace

TEST(MeshGeometry, NearestPointInEachOfTheSevenRegions) {
  // face: straight above (0.25, 0.25); barycentric (1 - 0.25 - 0.25, 0.25, 0.25)
  expect_nearest({0.25, 0.25, 2}, {0.25, 0.25, 0}, TriangleFeature::Face, 0.5, 0.25, 0.25);
  expect_nearest({0.1, 0.7, -3}, {0.1, 0.7, 0}, TriangleFeature::Face, 0.2, 0.1, 0.7);
  // vertex 0: behind a along both edges
  expect_nearest({-1, -1, 1}, a, TriangleFeature::Vertex0, 1, 0, 0);
  // vertex 1: (a - b).(p - b) = -1 <= 0, (c - b).(p - b) = -1.5 <= 0
  expect_nearest({2, -0.5, 1}, b, TriangleFeature::Vertex1, 0, 1, 0);
  // vertex 2: (a - c).(p - c) = -1, (b - c).(p - c) = -1.5
  expect_nearest({-0.5, 2, -1}, c, TriangleFeature::Vertex2, 0, 0, 1);
  // edge 0 (a-b, y = 0): the foot of the perpendicular, (0.3, 0, 0) = 0.7 a + 0.3 b
  expect_nearest({0.3, -1, 0.5}, {0.3, 0, 0}, TriangleFeature::Edge0, 0.7, 0.3, 0);
  // edge 1 (b-c, x + y = 1): from (1.2, 0.6) the foot is b + 0.2 (c - b) = (0.8, 0.2)
  expect_nearest({1.2, 0.6, 0}, {0.8, 0.2, 0}, TriangleFeature::Edge1, 0, 0.8, 0.2);
  expect_nearest({1, 1, 3}, {0.5, 0.5, 0}, TriangleFeature::Edge1, 0, 0.5, 0.5);
  // edge 2 (c-a, x = 0): (0, 0.6, 0) = 0.4 a + 0.6 c
  expect_nearest({-2, 0.6, -0.5}, {0, 0.6, 0}, TriangleFeature::Edge2, 0.4, 0, 0.6);
  // on the borders between regions: exactly over a vertex, exactly over an edge's end
  expect_nearest({0, 0, 1}, a, TriangleFeature::Vertex0, 1, 0, 0);
  expect_nearest({1, -1, 0}, b, TriangleFeature::Vertex1, 0, 1, 0);
}

TEST(MeshGeometry, FeatureNamesAndNumbers) {
  EXPECT_TRUE(is_edge(TriangleFeature::Edge2));
  EXPECT_FALSE(is_edge(TriangleFeature::Vertex0));
  EXPECT_TRUE(is_vertex(TriangleFeature::Vertex2));
  EXPECT_EQ(edge_number(TriangleFeature::Edge1), 1);
  EXPECT_EQ(vertex_number(TriangleFeature::Vertex2), 2);
  EXPECT_EQ(edge_feature(2), TriangleFeature::Edge2);
  EXPECT_EQ(vertex_feature(1), TriangleFeature::Vertex1);
  EXPECT_STREQ(feature_name(TriangleFeature::Face), "face");
}

TEST(MeshGeometry, SnapBandMovesNearBorderPointsOntoTheFeature) {
  // 1e-12 inside edge 0: the face without snapping, the edge with a band of 1e-9
  const Vec3 p{0.3, 1e-12, 1};
  EXPECT_EQ(nearest_on_triangle(p, a, b, c).feature, TriangleFeature::Face);
  const TriangleNearest e = nearest_on_triangle(p, a, b, c, 1e-9);
  EXPECT_EQ(e.feature, TriangleFeature::Edge0);
  EXPECT_EQ(e.point, Vec3(0.3, 0, 0));
  // near a vertex: two small coordinates
  const TriangleNearest v = nearest_on_triangle({1e-12, 1e-12, 1}, a, b, c, 1e-9);
  EXPECT_EQ(v.feature, TriangleFeature::Vertex0);
  EXPECT_EQ(v.point, a);
  // an edge point within the band of its end
  const TriangleNearest end = nearest_on_triangle({1 - 1e-12, -1, 0}, a, b, c, 1e-9);
  EXPECT_EQ(end.feature, TriangleFeature::Vertex1);
  // outside the band nothing moves
  EXPECT_EQ(nearest_on_triangle({0.3, 1e-6, 1}, a, b, c, 1e-9).feature, TriangleFeature::Face);
}

TEST(MeshGeometry, ZeroAreaTriangleGivesTheNearestPointOfItsSegment) {
  const TriangleNearest n =
      nearest_on_triangle({0.5, 1, 0}, Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{2, 0, 0});
  EXPECT_TRUE(is_finite(n.point));
  EXPECT_NEAR(n.point.x, 0.5, 1e-15);
  EXPECT_NEAR(norm(n.point - Vec3{0.5, 0, 0}), 0.0, 1e-15);
}

TEST(MeshGeometry, RandomTrianglesNoPointIsNearer) {
  std::mt19937_64 rng(39);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), frac(0.0, 1.0);
  int regions[7] = {0, 0, 0, 0, 0, 0, 0};
  for (int trial = 0; trial < 4000; ++trial) {
    const Vec3 p0{unit(rng), unit(rng), unit(rng)}, p1{unit(rng), unit(rng), unit(rng)},
        p2{unit(rng), unit(rng), unit(rng)};
    const Vec3 x{2 * unit(rng), 2 * unit(rng), 2 * unit(rng)};
    const TriangleNearest n = nearest_on_triangle(x, p0, p1, p2);
    ++regions[static_cast<int>(n.feature)];
    const double d = norm(x - n.point);
    // the point is where its barycentric coordinates say, and on the feature they name
    const Vec3 from_bary = n.u * p0 + n.v * p1 + n.w * p2;
    EXPECT_NEAR(norm(from_bary - n.point), 0.0, 1e-12);
    EXPECT_NEAR(n.u + n.v + n.w, 1.0, 1e-12);
    const double bary[3] = {n.u, n.v, n.w};
    int zeros = 0;
    for (const double coord : bary) {
      EXPECT_GE(coord, -1e-12);
      zeros += coord == 0.0;
    }
    if (n.feature == TriangleFeature::Face) {
      EXPECT_EQ(zeros, 0);
    }
    if (is_edge(n.feature)) {
      EXPECT_EQ(zeros, 1);
      EXPECT_EQ(bary[(edge_number(n.feature) + 2) % 3], 0.0);  // the vertex off the edge
    }
    if (is_vertex(n.feature)) {
      EXPECT_EQ(bary[vertex_number(n.feature)], 1.0);
    }
    // no sampled point of the triangle is nearer
    for (int s = 0; s < 50; ++s) {
      double r1 = frac(rng), r2 = frac(rng);
      if (r1 + r2 > 1) {
        r1 = 1 - r1;
        r2 = 1 - r2;
      }
      const Vec3 q = p0 + r1 * (p1 - p0) + r2 * (p2 - p0);
      EXPECT_LE(d, norm(x - q) + 1e-12);
    }
  }
  for (int f = 0; f < 7; ++f)
    EXPECT_GT(regions[f], 50) << feature_name(static_cast<TriangleFeature>(f));
}
