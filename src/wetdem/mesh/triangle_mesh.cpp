// Building a triangle mesh from an STL soup (mesh/triangle_mesh.hpp): welding, the degenerate and
// duplicate triangles, the edges, the orientation's flood fill, the closed-mesh check.
#include "wetdem/mesh/triangle_mesh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <utility>

#include "wetdem/core/error.hpp"

namespace wetdem {

namespace {

constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
constexpr std::size_t listed_in_errors = 5;  // offending items an error message names

struct Key3 {
  std::uint64_t a, b, c;
  bool operator==(const Key3&) const = default;
};
struct Key3Hash {
  std::size_t operator()(const Key3& k) const {
    // splitmix-style mixing of the three words
    std::uint64_t h = k.a * 0x9e3779b97f4a7c15ULL;
    h ^= k.b + 0x7f4a7c159e3779b9ULL + (h << 6) + (h >> 2);
    h ^= k.c + 0x94d049bb133111ebULL + (h << 6) + (h >> 2);
    h ^= h >> 31;
    return static_cast<std::size_t>(h * 0xbf58476d1ce4e5b9ULL);
  }
};

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x == 0.0 ? 0.0 : x);  // -0 welds with +0
}

std::string point_text(const Vec3& p) {
  return fmt::format("({:.9g}, {:.9g}, {:.9g})", p.x, p.y, p.z);
}

// Welds the soup's corners: `corner_vertex[3 t + k]` is the welded vertex of triangle t's corner
// k; the welded vertices keep the coordinates of their first corner in file order.
void weld(const StlFile& stl, double tolerance, std::vector<Vec3>& welded,
          std::vector<std::uint32_t>& corner_vertex, const Vec3& lower) {
  const std::size_t corners = 3 * stl.triangles.size();
  corner_vertex.assign(corners, none);
  welded.clear();
  if (!(tolerance > 0.0)) {
    std::unordered_map<Key3, std::uint32_t, Key3Hash> exact;
    exact.reserve(corners);
    for (std::size_t c = 0; c < corners; ++c) {
      const Vec3& p = stl.triangles[c / 3].vertices[c % 3];
      const auto [it, inserted] = exact.try_emplace(Key3{bits(p.x), bits(p.y), bits(p.z)},
                                                    static_cast<std::uint32_t>(welded.size()));
      if (inserted) welded.push_back(p);
      corner_vertex[c] = it->second;
    }
    return;
  }
  // cells of the tolerance's size: a vertex within the tolerance lies in one of the 27 cells
  // around a corner's cell; the nearest such vertex (the lowest index of equally near ones)
  std::unordered_map<Key3, std::uint32_t, Key3Hash> cell_head;
  std::vector<std::uint32_t> next_in_cell;
  cell_head.reserve(corners);
  const double tol2 = tolerance * tolerance;
  auto cell_of = [&](const Vec3& p) {
    return std::array<std::int64_t, 3>{
        static_cast<std::int64_t>(std::floor((p.x - lower.x) / tolerance)),
        static_cast<std::int64_t>(std::floor((p.y - lower.y) / tolerance)),
        static_cast<std::int64_t>(std::floor((p.z - lower.z) / tolerance))};
  };
  auto key_of = [](std::int64_t i, std::int64_t j, std::int64_t k) {
    return Key3{static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(j),
                static_cast<std::uint64_t>(k)};
  };
  for (std::size_t c = 0; c < corners; ++c) {
    const Vec3& p = stl.triangles[c / 3].vertices[c % 3];
    const auto cell = cell_of(p);
    std::uint32_t best = none;
    double best_d2 = 0.0;
    for (std::int64_t di = -1; di <= 1; ++di)
      for (std::int64_t dj = -1; dj <= 1; ++dj)
        for (std::int64_t dk = -1; dk <= 1; ++dk) {
          const auto it = cell_head.find(key_of(cell[0] + di, cell[1] + dj, cell[2] + dk));
          if (it == cell_head.end()) continue;
          for (std::uint32_t v = it->second; v != none; v = next_in_cell[v]) {
            const double d2 = norm2(welded[v] - p);
            if (d2 <= tol2 && (best == none || d2 < best_d2 || (d2 == best_d2 && v < best))) {
              best = v;
              best_d2 = d2;
            }
          }
        }
    if (best == none) {
      best = static_cast<std::uint32_t>(welded.size());
      welded.push_back(p);
      const auto [it, inserted] = cell_head.try_emplace(key_of(cell[0], cell[1], cell[2]), best);
      next_in_cell.push_back(inserted ? none : it->second);
      if (!inserted) it->second = best;
    }
    corner_vertex[c] = best;
  }
}

// Whether (a, b, c) and (d, e, f), the same three vertices, run the same way round.
bool same_orientation(const std::array<std::uint32_t, 3>& s,
                      const std::array<std::uint32_t, 3>& t) {
  for (int r = 0; r < 3; ++r)
    if (s[0] == t[r] && s[1] == t[(r + 1) % 3] && s[2] == t[(r + 2) % 3]) return true;
  return false;
}

std::string and_more(std::size_t listed, std::size_t total) {
  return total > listed ? fmt::format("; and {} more", total - listed) : std::string();
}

}  // namespace

const char* mesh_issue_name(MeshIssueKind kind) {
  switch (kind) {
    case MeshIssueKind::Degenerate:
      return "degenerate";
    case MeshIssueKind::Duplicate:
      return "duplicate";
    case MeshIssueKind::Flipped:
      return "flipped";
    case MeshIssueKind::NonManifoldEdge:
      return "non-manifold edge";
    case MeshIssueKind::InwardNormals:
      return "inward normals";
  }
  return "?";
}

std::size_t MeshReport::count(MeshIssueKind kind) const {
  return static_cast<std::size_t>(std::count_if(
      issues.begin(), issues.end(), [&](const MeshIssue& i) { return i.kind == kind; }));
}

bool MeshReport::repaired() const {
  return count(MeshIssueKind::Degenerate) + count(MeshIssueKind::Duplicate) +
             count(MeshIssueKind::Flipped) >
         0;
}

std::string MeshReport::text(std::size_t max_lines) const {
  std::string out = fmt::format(
      "{}: {} triangles ({} read), {} vertices (welded within {:.3g} m), {} edges ({} open, {} "
      "non-manifold), {} connected piece{}",
      origin, triangles, triangles_read, vertices, weld_distance, edges, open_edges,
      non_manifold_edges, pieces, pieces == 1 ? "" : "s");
  if (repaired())
    out += fmt::format("; repaired: {} degenerate and {} duplicate triangles dropped, {} flipped",
                       count(MeshIssueKind::Degenerate), count(MeshIssueKind::Duplicate),
                       count(MeshIssueKind::Flipped));
  out += '\n';
  const std::size_t shown = std::min(max_lines, issues.size());
  for (std::size_t i = 0; i < shown; ++i) out += "  " + issues[i].what + '\n';
  if (issues.size() > shown) out += fmt::format("  ... and {} more\n", issues.size() - shown);
  return out;
}

std::string TriangleMesh::describe_triangle(std::size_t t) const {
  if (source_line[t] > 0)
    return fmt::format("triangle {} (line {})", source_triangle[t], source_line[t]);
  return fmt::format("triangle {}", source_triangle[t]);
}

StlFile indexed_triangles(const std::string& origin, std::span<const Vec3> points,
                          std::span<const std::array<std::uint32_t, 3>> triangles) {
  StlFile stl;
  stl.origin = origin;
  stl.name = origin;
  stl.encoding = StlEncoding::Binary;  // no lines
  stl.triangles.reserve(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    StlTriangle tri;
    for (int k = 0; k < 3; ++k) {
      if (triangles[t][k] >= points.size())
        throw InputError(fmt::format("{}: triangle {} names vertex {}, but there are {} points",
                                     origin, t, triangles[t][k], points.size()));
      tri.vertices[k] = points[triangles[t][k]];
    }
    stl.triangles.push_back(tri);
  }
  return stl;
}

MeshBuild build_triangle_mesh(const StlFile& stl, const MeshOptions& options) {
  const std::string& origin = stl.origin;
  const std::size_t n_read = stl.triangles.size();
  if (n_read == 0) throw InputError(fmt::format("{}: the mesh holds no triangles", origin));
  if (3 * n_read > none - 1)
    throw InputError(
        fmt::format("{}: {} triangles are more than a mesh's 32-bit vertex indices "
                    "address",
                    origin, n_read));
  if (!(std::isfinite(options.weld_tolerance) && options.weld_tolerance >= 0.0))
    throw InputError(fmt::format("{}: the weld tolerance must be finite and >= 0, got {}", origin,
                                 options.weld_tolerance));
  if (!(std::isfinite(options.degenerate_height_ratio) && options.degenerate_height_ratio >= 0.0))
    throw InputError(fmt::format("{}: the degenerate height ratio must be finite and >= 0, got {}",
                                 origin, options.degenerate_height_ratio));

  MeshBuild build;
  TriangleMesh& mesh = build.mesh;
  MeshReport& report = build.report;
  mesh.origin = origin;
  report.origin = origin;
  report.triangles_read = n_read;
  report.vertices_read = 3 * n_read;

  // the bounding box of every corner, and its diagonal
  Vec3 lower = stl.triangles[0].vertices[0], upper = lower;
  for (std::size_t t = 0; t < n_read; ++t)
    for (const Vec3& p : stl.triangles[t].vertices) {
      if (!is_finite(p))
        throw InputError(fmt::format("{}: {} has a vertex that is not finite: {}", origin,
                                     stl.describe_triangle(t), point_text(p)));
      lower = {std::min(lower.x, p.x), std::min(lower.y, p.y), std::min(lower.z, p.z)};
      upper = {std::max(upper.x, p.x), std::max(upper.y, p.y), std::max(upper.z, p.z)};
    }
  const double diagonal = norm(upper - lower);
  double tolerance = options.weld_tolerance * diagonal;
  if (tolerance > 0.0 && diagonal / tolerance > 1e15) tolerance = 0.0;  // below the resolution
  report.weld_distance = tolerance;

  // 1. weld
  std::vector<Vec3> welded;
  std::vector<std::uint32_t> corner_vertex;
  weld(stl, tolerance, welded, corner_vertex, lower);

  // 2. degenerate and 3. duplicate triangles
  std::vector<std::array<std::uint32_t, 3>> kept;
  std::vector<std::size_t> kept_source;
  kept.reserve(n_read);
  kept_source.reserve(n_read);
  std::unordered_map<Key3, std::size_t, Key3Hash> first_of;  // sorted vertices -> kept index
  first_of.reserve(n_read);
  for (std::size_t t = 0; t < n_read; ++t) {
    const std::array<std::uint32_t, 3> tri = {corner_vertex[3 * t], corner_vertex[3 * t + 1],
                                              corner_vertex[3 * t + 2]};
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) {
      report.issues.push_back(
          {MeshIssueKind::Degenerate, t,
           fmt::format("{}: degenerate, two of its corners are one vertex (within the weld "
                       "distance {:.3g} m): dropped",
                       stl.describe_triangle(t), tolerance)});
      continue;
    }
    const Vec3 &p0 = welded[tri[0]], &p1 = welded[tri[1]], &p2 = welded[tri[2]];
    const double longest2 = std::max({norm2(p1 - p0), norm2(p2 - p1), norm2(p0 - p2)});
    const double twice_area = norm(cross(p1 - p0, p2 - p0));
    if (twice_area <= options.degenerate_height_ratio * longest2) {
      report.issues.push_back(
          {MeshIssueKind::Degenerate, t,
           fmt::format("{}: degenerate, zero area (its corners {}, {}, {} lie on a line): "
                       "dropped",
                       stl.describe_triangle(t), point_text(p0), point_text(p1), point_text(p2))});
      continue;
    }
    std::array<std::uint32_t, 3> sorted = tri;
    std::sort(sorted.begin(), sorted.end());
    const auto [it, inserted] =
        first_of.try_emplace(Key3{sorted[0], sorted[1], sorted[2]}, kept.size());
    if (!inserted) {
      const std::size_t first = kept_source[it->second];
      report.issues.push_back(
          {MeshIssueKind::Duplicate, t,
           fmt::format(
               "{}: a duplicate of {}{}: dropped", stl.describe_triangle(t),
               stl.describe_triangle(first),
               same_orientation(tri, kept[it->second]) ? "" : " (in the opposite orientation)")});
      continue;
    }
    kept.push_back(tri);
    kept_source.push_back(t);
  }
  if (kept.empty())
    throw InputError(
        fmt::format("{}: no triangle is left once the {} degenerate and duplicate "
                    "ones are dropped",
                    origin, n_read));

  // the vertices that kept triangles use, numbered in order of first use
  std::vector<std::uint32_t> renumber(welded.size(), none);
  for (auto& tri : kept)
    for (auto& v : tri) {
      if (renumber[v] == none) {
        renumber[v] = static_cast<std::uint32_t>(mesh.vertices.size());
        mesh.vertices.push_back(welded[v]);
      }
      v = renumber[v];
    }
  mesh.triangles = std::move(kept);
  mesh.source_triangle = std::move(kept_source);
  mesh.source_line.resize(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    mesh.source_line[t] =
        stl.encoding == StlEncoding::Ascii ? stl.triangles[mesh.source_triangle[t]].line : 0;
  const std::size_t n_tri = mesh.triangles.size();

  // 4. edges, numbered in order of first appearance, with their triangles (CSR, ascending)
  {
    std::unordered_map<std::uint64_t, std::uint32_t> edge_of;
    edge_of.reserve(2 * n_tri);
    mesh.triangle_edges.resize(n_tri);
    std::vector<std::uint32_t> count;
    for (std::size_t t = 0; t < n_tri; ++t)
      for (int k = 0; k < 3; ++k) {
        std::uint32_t a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
        if (a > b) std::swap(a, b);
        const auto [it, inserted] = edge_of.try_emplace((std::uint64_t{a} << 32) | b,
                                                        static_cast<std::uint32_t>(count.size()));
        if (inserted) {
          mesh.edge_vertices.push_back({a, b});
          count.push_back(0);
        }
        ++count[it->second];
        mesh.triangle_edges[t][k] = it->second;
      }
    mesh.edge_triangle_start.assign(count.size() + 1, 0);
    for (std::size_t e = 0; e < count.size(); ++e)
      mesh.edge_triangle_start[e + 1] = mesh.edge_triangle_start[e] + count[e];
    mesh.edge_triangle_list.resize(mesh.edge_triangle_start.back());
    std::vector<std::uint32_t> fill(mesh.edge_triangle_start.begin(),
                                    mesh.edge_triangle_start.end() - 1);
    for (std::size_t t = 0; t < n_tri; ++t)
      for (int k = 0; k < 3; ++k)
        mesh.edge_triangle_list[fill[mesh.triangle_edges[t][k]]++] = static_cast<std::uint32_t>(t);
  }
  const std::size_t n_edges = mesh.edge_vertices.size();
  auto edge_text = [&](std::size_t e) {
    return fmt::format("the edge from {} to {}",
                       point_text(mesh.vertices[mesh.edge_vertices[e][0]]),
                       point_text(mesh.vertices[mesh.edge_vertices[e][1]]));
  };
  auto triangles_text = [&](std::size_t e) {
    std::string s;
    for (const std::uint32_t t : mesh.edge_triangles(e))
      s += (s.empty() ? "" : ", ") + mesh.describe_triangle(t);
    return s;
  };

  // non-manifold edges
  std::vector<std::size_t> non_manifold;
  for (std::size_t e = 0; e < n_edges; ++e)
    if (mesh.edge_triangles(e).size() > 2) non_manifold.push_back(e);
  report.non_manifold_edges = non_manifold.size();
  if (!non_manifold.empty()) {
    if (!options.allow_non_manifold) {
      std::string list;
      for (std::size_t i = 0; i < std::min(listed_in_errors, non_manifold.size()); ++i)
        list += fmt::format("\n  {} is shared by {} triangles: {}", edge_text(non_manifold[i]),
                            mesh.edge_triangles(non_manifold[i]).size(),
                            triangles_text(non_manifold[i]));
      throw InputError(fmt::format(
          "{}: the mesh has {} non-manifold edge{} (shared by more than two triangles), which a "
          "wall's surface may not have:{}{}",
          origin, non_manifold.size(), non_manifold.size() == 1 ? "" : "s", list,
          and_more(listed_in_errors, non_manifold.size())));
    }
    for (const std::size_t e : non_manifold)
      report.issues.push_back(
          {MeshIssueKind::NonManifoldEdge, mesh.source_triangle[mesh.edge_triangles(e)[0]],
           fmt::format("{} is non-manifold, shared by {} triangles: {} (orientation is not "
                       "carried across it)",
                       edge_text(e), mesh.edge_triangles(e).size(), triangles_text(e))});
  }

  // 5. orientation: parity[t] = 1 where t disagrees with its piece's first triangle
  auto runs_forward = [&](std::size_t t, int k) {
    return mesh.triangles[t][k] == mesh.edge_vertices[mesh.triangle_edges[t][k]][0];
  };
  std::vector<std::uint32_t> piece(n_tri, none);
  std::vector<std::uint8_t> parity(n_tri, 0);
  std::vector<std::uint32_t> queue;
  std::vector<std::uint32_t> piece_first;
  queue.reserve(n_tri);
  for (std::size_t seed = 0; seed < n_tri; ++seed) {
    if (piece[seed] != none) continue;
    const auto id = static_cast<std::uint32_t>(piece_first.size());
    piece_first.push_back(static_cast<std::uint32_t>(seed));
    const std::size_t begin = queue.size();
    piece[seed] = id;
    queue.push_back(static_cast<std::uint32_t>(seed));
    std::size_t in_piece = 0, disagreeing = 0;
    for (std::size_t q = begin; q < queue.size(); ++q) {
      const std::uint32_t t = queue[q];
      ++in_piece;
      disagreeing += parity[t];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t e = mesh.triangle_edges[t][k];
        const auto across = mesh.edge_triangles(e);
        if (across.size() != 2) continue;
        const std::uint32_t u = across[0] == t ? across[1] : across[0];
        int ku = 0;
        while (mesh.triangle_edges[u][ku] != e) ++ku;
        const bool agree = runs_forward(t, k) != runs_forward(u, ku);
        if (!agree && !options.repair_orientation)
          throw InputError(fmt::format(
              "{}: {} and {} run the same way along {}, so their normals point to opposite "
              "sides; reorder one's vertices (or let the mesh be repaired)",
              origin, mesh.describe_triangle(std::min(t, u)),
              mesh.describe_triangle(std::max(t, u)), edge_text(e)));
        const auto wanted = static_cast<std::uint8_t>(parity[t] ^ (agree ? 0 : 1));
        if (piece[u] == none) {
          piece[u] = id;
          parity[u] = wanted;
          queue.push_back(u);
        } else if (parity[u] != wanted) {
          throw InputError(fmt::format(
              "{}: the mesh cannot be oriented: going round from {} the normals come back "
              "reversed at {} across {} (a one-sided surface, like a Moebius strip)",
              origin, mesh.describe_triangle(seed), mesh.describe_triangle(u), edge_text(e)));
        }
      }
    }
    // flip the smaller set (ties: the one without the piece's first triangle)
    const std::uint8_t flip = disagreeing <= in_piece - disagreeing ? 1 : 0;
    if (disagreeing == 0) continue;
    std::vector<std::uint32_t> flipped;
    for (std::size_t q = begin; q < queue.size(); ++q)
      if (parity[queue[q]] == flip) flipped.push_back(queue[q]);
    std::sort(flipped.begin(), flipped.end());
    for (const std::uint32_t t : flipped) {
      auto& tri = mesh.triangles[t];
      std::swap(tri[1], tri[2]);  // (v0, v2, v1): edges (v0 v2, v2 v1, v1 v0) = old (2, 1, 0)
      auto& te = mesh.triangle_edges[t];
      std::swap(te[0], te[2]);
      report.issues.push_back(
          {MeshIssueKind::Flipped, mesh.source_triangle[t],
           fmt::format("{}: its vertex order disagreed with its neighbours' (its normal pointed "
                       "to the other side): flipped",
                       mesh.describe_triangle(t))});
    }
  }
  report.pieces = piece_first.size();

  // 6. open edges
  std::vector<std::size_t> open;
  for (std::size_t e = 0; e < n_edges; ++e)
    if (mesh.edge_triangles(e).size() == 1) open.push_back(e);
  report.open_edges = open.size();
  if (options.require_closed && !open.empty()) {
    std::string list;
    for (std::size_t i = 0; i < std::min(listed_in_errors, open.size()); ++i)
      list += fmt::format("\n  {} of {}", edge_text(open[i]), triangles_text(open[i]));
    throw InputError(fmt::format(
        "{}: the mesh must be closed, but it has {} open edge{} (edges of only one triangle, "
        "where the surface has a hole or a border):{}{}",
        origin, open.size(), open.size() == 1 ? "" : "s", list,
        and_more(listed_in_errors, open.size())));
  }

  // normals, and the closed pieces whose normals point inwards
  mesh.normals.resize(n_tri);
  for (std::size_t t = 0; t < n_tri; ++t) {
    const Vec3 c =
        cross(mesh.corner(t, 1) - mesh.corner(t, 0), mesh.corner(t, 2) - mesh.corner(t, 0));
    mesh.normals[t] = c * (1.0 / norm(c));
  }
  {
    std::vector<std::uint8_t> piece_closed(piece_first.size(), 1);
    std::vector<double> piece_volume(piece_first.size(), 0.0);
    std::vector<std::size_t> piece_size(piece_first.size(), 0);
    for (std::size_t t = 0; t < n_tri; ++t) {
      const std::uint32_t id = piece[t];
      ++piece_size[id];
      for (int k = 0; k < 3; ++k)
        if (mesh.edge_triangles(mesh.triangle_edges[t][k]).size() != 2) piece_closed[id] = 0;
      const Vec3& o = mesh.corner(piece_first[id], 0);
      piece_volume[id] +=
          dot(mesh.corner(t, 0) - o, cross(mesh.corner(t, 1) - o, mesh.corner(t, 2) - o)) / 6.0;
    }
    for (std::size_t id = 0; id < piece_first.size(); ++id)
      if (piece_closed[id] && piece_volume[id] < 0.0)
        report.issues.push_back(
            {MeshIssueKind::InwardNormals, mesh.source_triangle[piece_first[id]],
             fmt::format("the closed piece of {} triangles from {} has its normals pointing "
                         "inwards (signed volume {:.6g} m^3): not changed",
                         piece_size[id], mesh.describe_triangle(piece_first[id]),
                         piece_volume[id])});
  }

  // the triangles of each vertex (CSR, ascending), the bounding box
  {
    const std::size_t n_vert = mesh.vertices.size();
    mesh.vertex_triangle_start.assign(n_vert + 1, 0);
    for (const auto& tri : mesh.triangles)
      for (const std::uint32_t v : tri) ++mesh.vertex_triangle_start[v + 1];
    for (std::size_t v = 0; v < n_vert; ++v)
      mesh.vertex_triangle_start[v + 1] += mesh.vertex_triangle_start[v];
    mesh.vertex_triangle_list.resize(mesh.vertex_triangle_start.back());
    std::vector<std::uint32_t> fill(mesh.vertex_triangle_start.begin(),
                                    mesh.vertex_triangle_start.end() - 1);
    for (std::size_t t = 0; t < n_tri; ++t)
      for (const std::uint32_t v : mesh.triangles[t])
        mesh.vertex_triangle_list[fill[v]++] = static_cast<std::uint32_t>(t);
    mesh.lower = mesh.upper = mesh.vertices[0];
    for (const Vec3& p : mesh.vertices) {
      mesh.lower = {std::min(mesh.lower.x, p.x), std::min(mesh.lower.y, p.y),
                    std::min(mesh.lower.z, p.z)};
      mesh.upper = {std::max(mesh.upper.x, p.x), std::max(mesh.upper.y, p.y),
                    std::max(mesh.upper.z, p.z)};
    }
  }

  report.triangles = n_tri;
  report.vertices = mesh.vertices.size();
  report.edges = n_edges;
  return build;
}

}  // namespace wetdem
