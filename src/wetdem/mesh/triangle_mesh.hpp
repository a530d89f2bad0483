// The triangle mesh of a wall (issue 39): welded vertices, triangles as vertex indices, edges with
// their triangles, and the checks and repairs that a mesh read from STL needs before particles
// may touch it.
//
// Building a mesh from an STL triangle soup (build_triangle_mesh), in this order:
//  1. Weld: vertices closer than weld_tolerance x the diagonal of the mesh's bounding box are one
//     vertex (the first in file order keeps its coordinates; 0: only equal coordinates weld).
//     STL stores every triangle's three corners, so without welding no two triangles share an
//     edge. Most writers print a shared corner from one float, equal in every triangle; the
//     default 1e-6 also joins corners that an exporter computed facet by facet (which differ in
//     a float's last digits, 1e-7 of the coordinate) and collapses features below a micrometre
//     on a metre-sized mesh, far below a particle.
//  2. Degenerate triangles are dropped, and reported: two corners welded into one, or a height on
//     the longest edge L below degenerate_height_ratio x L (|e1 x e2| <= ratio L^2: zero area,
//     collinear corners). They have no normal, and their edges would make a flat mesh look torn.
//  3. Duplicate triangles (the same three vertices, in either orientation) are dropped but the
//     first, and reported with the triangle they repeat.
//  4. Edges: each pair of vertices that a triangle's side joins, with the triangles that share it
//     (in ascending order). An edge of one triangle is open (the mesh's border); of more than
//     two, non-manifold (refused unless allow_non_manifold; a T of three plates, for one).
//  5. Orientation: two triangles across a manifold edge agree when they run along it in opposite
//     directions (their normals then point to the same side). A flood fill over the manifold
//     edges, from the lowest triangle of each connected piece, finds the triangles that disagree
//     with the piece's first; the smaller of the two sets is flipped (ties: the set without the
//     first triangle), and each flip is reported. A piece that cannot be oriented (a Moebius
//     strip) is refused; with repair_orientation = false any disagreement is refused.
//  6. Open edges: refused where require_closed, counted in the report otherwise. A closed piece
//     whose normals point inwards (negative signed volume, V = sum over triangles of
//     v0 . (v1 x v2) / 6) is reported, not changed: which side is the inside is the caller's.
// Triangles are reported by their index in the STL file (counted from 0) and, for ASCII, the
// line of their "facet"; a mesh triangle keeps that index in source_triangle. Errors are
// InputErrors that name the file, the check, and the first few offending triangles.
//
// The mesh is a plain value; all indices are 32-bit (check_32bit_count).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "wetdem/core/vec3.hpp"
#include "wetdem/mesh/stl.hpp"

namespace wetdem {

struct MeshOptions {
  double weld_tolerance = 1e-6;  // [-] relative to the bounding-box diagonal; 0: exact only
  double degenerate_height_ratio = 1e-10;  // [-] a triangle's height / its longest edge
  bool require_closed = false;             // refuse open edges (a solid body, a closed vessel)
  bool allow_non_manifold = false;         // accept edges of three or more triangles (reported)
  bool repair_orientation = true;          // flip disagreeing triangles (reported); false: refuse
};

enum class MeshIssueKind {
  Degenerate,       // dropped
  Duplicate,        // dropped
  Flipped,          // its vertex order reversed to agree with its neighbours
  NonManifoldEdge,  // reported (where allowed)
  InwardNormals,    // a closed piece's normals point inwards; reported only
};

const char* mesh_issue_name(MeshIssueKind kind);

struct MeshIssue {
  MeshIssueKind kind = MeshIssueKind::Degenerate;
  std::size_t triangle = 0;  // STL index of the triangle concerned
  std::string what;          // the whole sentence, with the triangle's index and line
};

// What the build found and what it repaired, for the caller to print.
struct MeshReport {
  std::string origin;
  std::size_t triangles_read = 0;
  std::size_t vertices_read = 0;  // 3 per triangle read
  std::size_t triangles = 0, vertices = 0, edges = 0;
  std::size_t open_edges = 0, non_manifold_edges = 0;
  std::size_t pieces = 0;         // connected pieces (across manifold edges)
  double weld_distance = 0.0;     // [m] the absolute weld tolerance used
  std::vector<MeshIssue> issues;  // in the order of the steps above, each by triangle

  std::size_t count(MeshIssueKind kind) const;
  // whether anything was dropped or flipped
  bool repaired() const;
  // a summary line, then at most `max_lines` issues one per line ("... and N more")
  std::string text(std::size_t max_lines = 20) const;
};

struct TriangleMesh {
  std::string origin;
  std::vector<Vec3> vertices;                                // [m]
  std::vector<std::array<std::uint32_t, 3>> triangles;       // vertex indices, oriented
  std::vector<Vec3> normals;                                 // unit, right-hand rule of the order
  std::vector<std::array<std::uint32_t, 3>> triangle_edges;  // edge k: vertex k to vertex k + 1
  std::vector<std::array<std::uint32_t, 2>> edge_vertices;   // the lower vertex index first
  std::vector<std::uint32_t> edge_triangle_start;            // CSR: triangles of edge e, ascending
  std::vector<std::uint32_t> edge_triangle_list;
  std::vector<std::uint32_t> vertex_triangle_start;  // CSR: triangles of vertex v, ascending
  std::vector<std::uint32_t> vertex_triangle_list;
  std::vector<std::size_t> source_triangle;  // the STL index of each triangle
  std::vector<std::size_t> source_line;      // its ASCII line (0 for binary)
  Vec3 lower, upper;                         // bounding box [m]

  std::size_t triangle_count() const { return triangles.size(); }
  std::size_t edge_count() const { return edge_vertices.size(); }
  std::size_t vertex_count() const { return vertices.size(); }
  const Vec3& corner(std::size_t t, int k) const { return vertices[triangles[t][k]]; }
  std::span<const std::uint32_t> edge_triangles(std::size_t e) const {
    return {edge_triangle_list.data() + edge_triangle_start[e],
            edge_triangle_list.data() + edge_triangle_start[e + 1]};
  }
  std::span<const std::uint32_t> vertex_triangles(std::size_t v) const {
    return {vertex_triangle_list.data() + vertex_triangle_start[v],
            vertex_triangle_list.data() + vertex_triangle_start[v + 1]};
  }
  bool is_open(std::size_t e) const { return edge_triangles(e).size() == 1; }
  // the triangle as the file names it: "triangle 14 (line 99)" (its STL index and ASCII line),
  // "triangle 14" for binary
  std::string describe_triangle(std::size_t t) const;
};

struct MeshBuild {
  TriangleMesh mesh;
  MeshReport report;
};

// Builds the mesh of an STL file's triangles (the steps at the top). Throws InputError.
MeshBuild build_triangle_mesh(const StlFile& stl, const MeshOptions& options = {});

// An StlFile of indexed triangles (a mesh made in code, or for tests): each triangle's three
// corners looked up in `points`; lines 0.
StlFile indexed_triangles(const std::string& origin, std::span<const Vec3> points,
                          std::span<const std::array<std::uint32_t, 3>> triangles);

}  // namespace wetdem
