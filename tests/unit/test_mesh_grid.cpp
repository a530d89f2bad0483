// The triangle grid (mesh/triangle_grid.hpp): its queries return exactly the brute-force set of
// triangles within a distance, ascending, on a random soup of 10^4 triangles and on a random
// terrain of 10^4, for distances within the reach (one cell) and beyond it (merged cells); a
// slanted triangle fills a layer of cells, not its bounding box.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "support/messages.hpp"
#include "unit/mesh_shapes.hpp"
#include "wetdem/mesh/triangle_geometry.hpp"
#include "wetdem/mesh/triangle_grid.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

std::vector<std::uint32_t> brute_force(const TriangleMesh& mesh, const Vec3& x, double d) {
  std::vector<std::uint32_t> out;
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const Vec3 q =
        nearest_on_triangle(x, mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2)).point;
    if (norm(x - q) <= d) out.push_back(static_cast<std::uint32_t>(t));
  }
  return out;
}

// Compares the grid's answers with the brute force at `points` random points of the box
// [lo, hi], for distances up to the reach and (every tenth point) up to 3 reach.
void expect_brute_force(const TriangleMesh& mesh, const TriangleGrid& grid, const Vec3& lo,
                        const Vec3& hi, int points, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> fx(lo.x, hi.x), fy(lo.y, hi.y), fz(lo.z, hi.z),
      frac(0.0, 1.0);
  std::vector<std::uint32_t> got;
  std::size_t found = 0, max_candidates = 0, rejected = 0;
  for (int i = 0; i < points; ++i) {
    const Vec3 x{fx(rng), fy(rng), fz(rng)};
    const double d = (i % 10 == 9 ? 3.0 : 1.0) * grid.reach() * frac(rng);
    double nearest = -1.0;
    grid.triangles_within(mesh, x, d, got, &nearest);
    const auto expected = brute_force(mesh, x, d);
    ASSERT_EQ(got, expected) << "at (" << x.x << ", " << x.y << ", " << x.z << "), d = " << d;
    // the least distance of those within d (d where none is), by hand
    double least = d;
    for (const std::uint32_t t : expected)
      least = std::min(least, norm(x - nearest_on_triangle(x, mesh.corner(t, 0), mesh.corner(t, 1),
                                                           mesh.corner(t, 2))
                                           .point));
    EXPECT_EQ(nearest, least);
    // the quick rejection (plane, edge lines, bounding sphere) never drops one within d
    for (std::uint32_t t = 0; t < mesh.triangle_count(); t += 7) {
      if (!grid.beyond(t, x, d)) continue;
      ++rejected;
      const Vec3 q =
          nearest_on_triangle(x, mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2)).point;
      EXPECT_GT(norm(x - q), d) << "triangle " << t << " dropped within reach";
    }
    found += expected.size();
    // every triangle within reach is among the cell's candidates, which are ascending
    const auto cand = grid.candidates(x);
    EXPECT_TRUE(std::is_sorted(cand.begin(), cand.end()));
    max_candidates = std::max(max_candidates, cand.size());
    for (const std::uint32_t t : brute_force(mesh, x, grid.reach()))
      EXPECT_TRUE(std::binary_search(cand.begin(), cand.end(), t)) << t;
  }
  EXPECT_GT(found, static_cast<std::size_t>(points) / 10);  // the test finds triangles
  EXPECT_GT(rejected, static_cast<std::size_t>(points));    // and rejects some quickly
  EXPECT_LT(max_candidates, 300u);  // a cell holds triangles nearby, not the mesh
}

}  // namespace

TEST(MeshGrid, RandomSoupMatchesBruteForce) {
  std::mt19937_64 rng(39);
  std::uniform_real_distribution<double> where(0.0, 1.0), edge(-0.03, 0.03);
  std::vector<Corners> tris;
  for (int t = 0; t < 10000; ++t) {
    const Vec3 c{where(rng), where(rng), where(rng)};
    tris.push_back({c + Vec3{edge(rng), edge(rng), edge(rng)},
                    c + Vec3{edge(rng), edge(rng), edge(rng)},
                    c + Vec3{edge(rng), edge(rng), edge(rng)}});
  }
  const MeshBuild m = mesh_of(tris, {.allow_non_manifold = true});
  ASSERT_GE(m.mesh.triangle_count(), 9990u);
  const TriangleGrid grid(m.mesh, 0.02);
  EXPECT_GT(grid.occupied_cells(), 100u);
  EXPECT_LT(grid.entries(), 64 * m.mesh.triangle_count());
  expect_brute_force(m.mesh, grid, {-0.1, -0.1, -0.1}, {1.1, 1.1, 1.1}, 2000, 1);
}

TEST(MeshGrid, RandomTerrainMatchesBruteForce) {
  // a height field of 100 x 50 squares, two triangles each, heights random in [0, 0.05]
  const int nx = 100, ny = 50;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> height(0.0, 0.05);
  std::vector<Vec3> points;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) points.push_back({0.01 * i, 0.01 * j, height(rng)});
  std::vector<std::array<std::uint32_t, 3>> triangles;
  auto at = [&](int i, int j) { return static_cast<std::uint32_t>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  const MeshBuild m = build_triangle_mesh(indexed_triangles("terrain", points, triangles));
  ASSERT_EQ(m.mesh.triangle_count(), 10000u);
  EXPECT_EQ(m.report.pieces, 1u);
  const TriangleGrid grid(m.mesh, 0.01);
  expect_brute_force(m.mesh, grid, {-0.01, -0.01, -0.01}, {1.01, 0.51, 0.07}, 3000, 2);
  // a chosen cell size gives the same answers
  const TriangleGrid coarse(m.mesh, 0.01, 0.05);
  EXPECT_DOUBLE_EQ(coarse.cell_size(), 0.05);
  expect_brute_force(m.mesh, coarse, {-0.01, -0.01, -0.01}, {1.01, 0.51, 0.07}, 500, 3);
}

TEST(MeshGrid, SlantedTriangleFillsALayerOfCells) {
  const MeshBuild m = mesh_of({{Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}});
  const TriangleGrid grid(m.mesh, 0.005, 0.01);
  // its box holds 10^6 cells; the layer within reach about the triangle's 0.87 m^2 some 10^4
  EXPECT_LT(grid.entries(), 100000u);
  EXPECT_GT(grid.entries(), 8000u);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0), off(-0.006, 0.006);
  std::vector<std::uint32_t> got;
  int near = 0;
  for (int i = 0; i < 2000; ++i) {
    double a = u(rng), b = u(rng);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    const Vec3 on = Vec3{1, 0, 0} + a * Vec3{-1, 1, 0} + b * Vec3{-1, 0, 1};
    const Vec3 x = on + Vec3{off(rng), off(rng), off(rng)};
    grid.triangles_within(m.mesh, x, 0.005, got);
    EXPECT_EQ(got, brute_force(m.mesh, x, 0.005));
    near += !got.empty();
  }
  EXPECT_GT(near, 500);
}

TEST(MeshGrid, OutsideTheGridIsEmptyAndBadArgumentsAreRefused) {
  const MeshBuild m = mesh_of(cube_triangles({0, 0, 0}, {1, 1, 1}));
  const TriangleGrid grid(m.mesh, 0.1);
  EXPECT_TRUE(grid.candidates({5, 5, 5}).empty());
  std::vector<std::uint32_t> got{7};
  grid.triangles_within(m.mesh, {5, 5, 5}, 0.05, got);
  EXPECT_TRUE(got.empty());
  grid.triangles_within(m.mesh, {1.5, 0.5, 0.5}, 0.6, got);  // beyond the reach: merged cells
  EXPECT_EQ(got, brute_force(m.mesh, {1.5, 0.5, 0.5}, 0.6));
  EXPECT_EQ(got.size(), 2u);  // the +x face's two triangles
  expect_has(input_error([&] { TriangleGrid(m.mesh, -1.0); }), {"reach", ">= 0", "-1"});
  expect_has(input_error([&] { TriangleGrid(m.mesh, 0.1, -2.0); }), {"cell size", "-2"});
}
