// The mesh checks and repairs (mesh/triangle_mesh.hpp): welding, degenerate, duplicate,
// non-manifold and flipped triangles reported with their index (and ASCII line), the flipped one
// repaired, a one-sided surface and an open box refused where a closed mesh is required.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "support/messages.hpp"
#include "unit/mesh_shapes.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/mesh/stl.hpp"
#include "wetdem/mesh/triangle_mesh.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

std::vector<Corners> cube() {
  return cube_triangles({0, 0, 0}, {1, 1, 1});
}

MeshBuild from_ascii(const std::vector<Corners>& triangles, const MeshOptions& options = {}) {
  return build_triangle_mesh(parse_stl(ascii_stl("m", triangles), "m.stl"), options);
}

// Every manifold edge is run in opposite directions by its two triangles.
void expect_consistent(const TriangleMesh& mesh) {
  for (std::size_t e = 0; e < mesh.edge_count(); ++e) {
    const auto tris = mesh.edge_triangles(e);
    if (tris.size() != 2) continue;
    int forward = 0;
    for (const std::uint32_t t : tris)
      for (int k = 0; k < 3; ++k)
        if (mesh.triangle_edges[t][k] == e)
          forward += mesh.triangles[t][k] == mesh.edge_vertices[e][0] ? 1 : 0;
    EXPECT_EQ(forward, 1) << "edge " << e;
  }
}

double signed_volume(const TriangleMesh& mesh) {
  double v = 0;
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
    v += dot(mesh.corner(t, 0), cross(mesh.corner(t, 1), mesh.corner(t, 2))) / 6.0;
  return v;
}

}  // namespace

TEST(MeshChecks, CubeIsClosedConsistentAndOutward) {
  const MeshBuild m = from_ascii(cube(), {.require_closed = true});
  const TriangleMesh& mesh = m.mesh;
  EXPECT_EQ(mesh.vertex_count(), 8u);
  EXPECT_EQ(mesh.triangle_count(), 12u);
  EXPECT_EQ(mesh.edge_count(), 18u);
  EXPECT_EQ(m.report.open_edges, 0u);
  EXPECT_EQ(m.report.pieces, 1u);
  EXPECT_TRUE(m.report.issues.empty());
  EXPECT_FALSE(m.report.repaired());
  expect_consistent(mesh);
  EXPECT_NEAR(signed_volume(mesh), 1.0, 1e-15);
  for (std::size_t t = 0; t < 12; ++t) {
    const Vec3 centroid = (mesh.corner(t, 0) + mesh.corner(t, 1) + mesh.corner(t, 2)) * (1.0 / 3);
    EXPECT_GT(dot(mesh.normals[t], centroid - Vec3{0.5, 0.5, 0.5}), 0.0) << t;
    EXPECT_NEAR(norm(mesh.normals[t]), 1.0, 1e-15);
  }
  // every vertex of a cube split into two triangles a face lies on 4 or 5 or 6 triangles, each
  // listed once and ascending; every edge on two
  std::size_t incidences = 0;
  for (std::size_t v = 0; v < 8; ++v) {
    const auto tris = mesh.vertex_triangles(v);
    EXPECT_TRUE(std::is_sorted(tris.begin(), tris.end()));
    incidences += tris.size();
  }
  EXPECT_EQ(incidences, 36u);
  for (std::size_t e = 0; e < 18; ++e) EXPECT_EQ(mesh.edge_triangles(e).size(), 2u);
  EXPECT_NE(m.report.text().find("m.stl: 12 triangles (12 read), 8 vertices"), std::string::npos)
      << m.report.text();
}

TEST(MeshChecks, WeldsWithinTheToleranceOnly) {
  auto tris = cube();
  // one corner of triangle 5 moved by 1e-9 (the diagonal is sqrt(3)): welded by the default
  // tolerance (1e-6 of the diagonal), not when only exact coordinates weld
  tris[5][1] = tris[5][1] + Vec3{1e-9, 0, 0};
  const MeshBuild welded = mesh_of(tris, {.require_closed = true});
  EXPECT_EQ(welded.mesh.vertex_count(), 8u);
  EXPECT_NEAR(welded.report.weld_distance, 1e-6 * std::sqrt(3.0), 1e-14);
  const MeshBuild exact = mesh_of(tris, {.weld_tolerance = 0.0});
  EXPECT_EQ(exact.mesh.vertex_count(), 9u);
  EXPECT_EQ(exact.report.open_edges, 4u);
  expect_has(input_error([&] { mesh_of(tris, {.weld_tolerance = 0.0, .require_closed = true}); }),
             {"must be closed", "4 open edges"});
}

TEST(MeshChecks, DegenerateTrianglesAreDroppedAndReported) {
  auto tris = cube();
  tris.push_back({Vec3{0, 0, 0}, Vec3{0.5, 0, 0}, Vec3{1, 0, 0}});      // 12: collinear
  tris.push_back({Vec3{0, 0, 0}, Vec3{1e-12, 0, 0}, Vec3{0, 1, 1}});    // 13: two corners welded
  tris.push_back({Vec3{1, 1, 1}, Vec3{0, 0, 0}, Vec3{0.5, 0.5, 0.5}});  // 14: collinear too
  const MeshBuild m = from_ascii(tris, {.require_closed = true});
  EXPECT_EQ(m.mesh.triangle_count(), 12u);
  EXPECT_EQ(m.mesh.vertex_count(), 8u);  // the midpoints are used by no triangle left
  ASSERT_EQ(m.report.count(MeshIssueKind::Degenerate), 3u);
  EXPECT_TRUE(m.report.repaired());
  expect_has(m.report.issues[0].what,
             {fmt::format("triangle 12 (line {})", facet_line(12)), "zero area", "dropped"});
  EXPECT_EQ(m.report.issues[0].triangle, 12u);
  expect_has(m.report.issues[1].what,
             {fmt::format("triangle 13 (line {})", facet_line(13)), "two of its corners"});
  expect_has(m.report.issues[2].what, {"triangle 14", "zero area"});
  expect_has(m.report.text(), {"3 degenerate and 0 duplicate triangles dropped", "triangle 13"});
  // the kept triangles know where they came from
  for (std::size_t t = 0; t < 12; ++t) {
    EXPECT_EQ(m.mesh.source_triangle[t], t);
    EXPECT_EQ(m.mesh.source_line[t], facet_line(t));
  }
}

TEST(MeshChecks, DuplicateTrianglesAreDroppedAndReported) {
  auto tris = cube();
  tris.push_back(tris[4]);            // 12: the same
  tris.push_back(reversed(tris[7]));  // 13: the same vertices, the other way round
  const MeshBuild m = from_ascii(tris, {.require_closed = true});
  EXPECT_EQ(m.mesh.triangle_count(), 12u);
  ASSERT_EQ(m.report.count(MeshIssueKind::Duplicate), 2u);
  expect_has(m.report.issues[0].what,
             {fmt::format("triangle 12 (line {})", facet_line(12)),
              fmt::format("a duplicate of triangle 4 (line {})", facet_line(4)), "dropped"});
  EXPECT_EQ(m.report.issues[0].what.find("opposite"), std::string::npos);
  expect_has(m.report.issues[1].what,
             {"triangle 13", "a duplicate of triangle 7", "in the opposite orientation"});
  EXPECT_EQ(m.report.count(MeshIssueKind::Flipped), 0u);
  expect_consistent(m.mesh);
}

TEST(MeshChecks, NonManifoldEdgeIsRefusedOrReported) {
  auto tris = cube();
  // a fin on the cube's edge from (0, 0, 0) to (1, 0, 0): a third triangle on that edge
  tris.push_back({Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0.5, -1, -1}});
  const std::string msg = input_error([&] { from_ascii(tris); });
  expect_has(msg, {"m.stl", "1 non-manifold edge", "the edge from (0, 0, 0) to (1, 0, 0)",
                   "shared by 3 triangles", fmt::format("triangle 12 (line {})", facet_line(12))});
  const MeshBuild m = from_ascii(tris, {.allow_non_manifold = true});
  EXPECT_EQ(m.mesh.triangle_count(), 13u);
  EXPECT_EQ(m.report.non_manifold_edges, 1u);
  ASSERT_EQ(m.report.count(MeshIssueKind::NonManifoldEdge), 1u);
  expect_has(m.report.issues[0].what, {"non-manifold", "3 triangles", "triangle 12"});
  // the fin is a piece of its own for the orientation (not carried across the edge)
  EXPECT_EQ(m.report.pieces, 2u);
  EXPECT_EQ(m.report.open_edges, 2u);
}

TEST(MeshChecks, FlippedTriangleIsReportedAndRepaired) {
  for (const std::size_t bad : {7u, 0u}) {  // 0: the first triangle, where the fill starts
    auto tris = cube();
    tris[bad] = reversed(tris[bad]);
    const MeshBuild m = from_ascii(tris, {.require_closed = true});
    ASSERT_EQ(m.report.count(MeshIssueKind::Flipped), 1u) << m.report.text();
    EXPECT_EQ(m.report.issues[0].triangle, bad);
    expect_has(m.report.issues[0].what,
               {fmt::format("triangle {} (line {})", bad, facet_line(bad)), "flipped"});
    EXPECT_TRUE(m.report.repaired());
    expect_has(m.report.text(), {"1 flipped"});
    expect_consistent(m.mesh);
    EXPECT_NEAR(signed_volume(m.mesh), 1.0, 1e-15);
    EXPECT_GT(dot(m.mesh.normals[bad], unit_normal(cube()[bad])), 0.999);
    // and the flip kept the per-triangle edge table right: edge k joins vertices k and k + 1
    for (std::size_t t = 0; t < 12; ++t)
      for (int k = 0; k < 3; ++k) {
        auto ends = m.mesh.edge_vertices[m.mesh.triangle_edges[t][k]];
        std::uint32_t a = m.mesh.triangles[t][k], b = m.mesh.triangles[t][(k + 1) % 3];
        if (a > b) std::swap(a, b);
        EXPECT_EQ(ends[0], a);
        EXPECT_EQ(ends[1], b);
      }
    // refused where the mesh may not be repaired
    expect_has(input_error([&] { from_ascii(tris, {.repair_orientation = false}); }),
               {"m.stl", fmt::format("triangle {} (line {})", bad, facet_line(bad)),
                "run the same way along", "opposite sides"});
  }
}

TEST(MeshChecks, InwardClosedMeshIsReportedNotChanged) {
  auto tris = cube();
  for (auto& t : tris) t = reversed(t);
  const MeshBuild m = from_ascii(tris, {.require_closed = true});
  EXPECT_EQ(m.report.count(MeshIssueKind::Flipped), 0u);
  ASSERT_EQ(m.report.count(MeshIssueKind::InwardNormals), 1u);
  expect_has(m.report.issues[0].what, {"12 triangles", "inwards", "-1", "not changed"});
  EXPECT_FALSE(m.report.repaired());
  EXPECT_NEAR(signed_volume(m.mesh), -1.0, 1e-15);
}

TEST(MeshChecks, OpenBoxIsRefusedWhereClosedIsRequired) {
  auto tris = cube();
  tris.erase(tris.end() - 2, tris.end());  // the lid (+z)
  const std::string msg = input_error([&] { from_ascii(tris, {.require_closed = true}); });
  expect_has(msg, {"m.stl", "must be closed", "4 open edges", "triangle"});
  const MeshBuild open = from_ascii(tris);
  EXPECT_EQ(open.report.open_edges, 4u);
  EXPECT_EQ(open.mesh.triangle_count(), 10u);
  EXPECT_EQ(open.report.count(MeshIssueKind::InwardNormals), 0u);  // not closed: no inside
  std::size_t open_edges = 0;
  for (std::size_t e = 0; e < open.mesh.edge_count(); ++e) open_edges += open.mesh.is_open(e);
  EXPECT_EQ(open_edges, 4u);
}

TEST(MeshChecks, OneSidedSurfaceIsRefused) {
  // a Moebius strip of 12 quads: the strip's top edge comes back as its bottom edge
  const int n = 12;
  std::vector<Vec3> points;
  for (int i = 0; i < n; ++i) {
    const double theta = 2 * std::numbers::pi * i / n, phi = theta / 2;
    const Vec3 centre{std::cos(theta), std::sin(theta), 0};
    const Vec3 across = Vec3{std::cos(theta), std::sin(theta), 0} * (0.3 * std::cos(phi)) +
                        Vec3{0, 0, 0.3} * std::sin(phi);
    points.push_back(centre + across);  // top i: 2 i
    points.push_back(centre - across);  // bottom i: 2 i + 1
  }
  std::vector<std::array<std::uint32_t, 3>> triangles;
  for (int i = 0; i < n; ++i) {
    const auto t0 = static_cast<std::uint32_t>(2 * i), b0 = t0 + 1;
    std::uint32_t t1 = static_cast<std::uint32_t>(2 * (i + 1)), b1 = t1 + 1;
    if (i == n - 1) {  // the half twist: top n is bottom 0
      t1 = 1;
      b1 = 0;
    }
    triangles.push_back({t0, b0, t1});
    triangles.push_back({b0, b1, t1});
  }
  const StlFile stl = indexed_triangles("moebius", points, triangles);
  expect_has(input_error([&] { build_triangle_mesh(stl); }), {"moebius", "cannot be oriented"});
  // the same strip without its twist (an annulus) orients
  const auto last_top = static_cast<std::uint32_t>(2 * n - 2), last_bottom = last_top + 1;
  triangles[2 * n - 2] = {last_top, last_bottom, 0};
  triangles[2 * n - 1] = {last_bottom, 1, 0};
  const MeshBuild annulus = build_triangle_mesh(indexed_triangles("annulus", points, triangles));
  EXPECT_EQ(annulus.report.pieces, 1u);
  EXPECT_EQ(annulus.report.open_edges, static_cast<std::size_t>(2 * n));
}

TEST(MeshChecks, EmptyAndAllDegenerateMeshesAreRefused) {
  expect_has(input_error([] { build_triangle_mesh(soup("e.stl", {})); }),
             {"e.stl", "holds no triangles"});
  expect_has(input_error([] {
               mesh_of({{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{2, 0, 0}}});
             }),
             {"no triangle is left"});
  const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}};
  const std::vector<std::array<std::uint32_t, 3>> bad = {{0, 1, 2}};
  expect_has(input_error([&] { indexed_triangles("i", pts, bad); }), {"names vertex 2"});
}
