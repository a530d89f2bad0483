#include "wetdem/walls/mesh_wall.hpp"

#include <fmt/format.h>

#include <cmath>

#include "wetdem/core/error.hpp"

namespace wetdem {

MeshWallGeometry build_mesh_wall(const std::string& file, const MeshPlacement& placement,
                                 double grid_reach, const MeshOptions& options) {
  placement.validate(file);
  MeshWallGeometry g;
  g.file = file;
  g.placement = placement;
  const StlFile stl = read_stl(file, placement);
  MeshBuild built = build_triangle_mesh(stl, options);
  g.mesh = std::move(built.mesh);
  g.report = std::move(built.report);
  if (g.mesh.triangle_count() == 0)
    throw InputError(
        fmt::format("{}: the mesh has no triangles left to touch ({})", file, g.report.text(5)));
  constexpr std::size_t feature_limit = std::size_t{1} << 30;
  if (g.mesh.triangle_count() >= feature_limit || g.mesh.edge_count() >= feature_limit ||
      g.mesh.vertex_count() >= feature_limit)
    throw InputError(fmt::format(
        "{}: {} triangles, {} edges, {} vertices: a mesh wall holds fewer than 2^30 of each", file,
        g.mesh.triangle_count(), g.mesh.edge_count(), g.mesh.vertex_count()));
  g.grid = TriangleGrid(g.mesh, grid_reach);
  return g;
}

void mesh_wall_contacts(const MeshWallGeometry& g, const Vec3& x, double r, double reach,
                        MeshQueryScratch& scratch, std::vector<MeshContact>& out) {
  out.clear();
  g.grid.triangles_within(g.mesh, x, r + reach + g.grid.query_pad(r + reach), scratch.candidates);
  if (scratch.candidates.empty()) return;
  find_mesh_contacts(g.mesh, x, r, reach, scratch.candidates, scratch.contacts, out, g.smooth_cos);
}

void mesh_wall_contacts_among(const MeshWallGeometry& g, const Vec3& x, double r, double reach,
                              std::span<const std::uint32_t> candidates, MeshQueryScratch& scratch,
                              std::vector<MeshContact>& out) {
  out.clear();
  // (a triangle certainly out of reach has no contact: left out, as if the list never held it)
  const double d = r + reach + g.grid.query_pad(r + reach);
  scratch.candidates.clear();
  for (const std::uint32_t t : candidates)
    if (!g.grid.beyond(t, x, d)) scratch.candidates.push_back(t);
  if (scratch.candidates.empty()) return;
  if (scratch.candidates.size() == 1) {
    // one triangle within reach and its face point: the one contact (find_mesh_contacts's)
    const std::uint32_t t = scratch.candidates[0];
    const TriangleNearest near = nearest_on_triangle(x, g.mesh.corner(t, 0), g.mesh.corner(t, 1),
                                                     g.mesh.corner(t, 2), mesh_feature_snap);
    if (near.feature == TriangleFeature::Face) {
      if (norm(x - near.point) - r <= reach) out.push_back(contact_at(g.mesh, t, near, x, r));
      return;
    }
  }
  find_mesh_contacts(g.mesh, x, r, reach, scratch.candidates, scratch.contacts, out, g.smooth_cos);
}

void mesh_wall_nearest(const MeshWallGeometry& g, const Vec3& x, double r, double& s, Vec3& n) {
  s = INFINITY;
  n = {};
  double best = INFINITY;
  for (const std::uint32_t t : g.grid.candidates(x)) {
    const TriangleNearest q = nearest_on_triangle(x, g.mesh.corner(t, 0), g.mesh.corner(t, 1),
                                                  g.mesh.corner(t, 2), mesh_feature_snap);
    const Vec3 d = x - q.point;
    const double d2 = norm2(d);
    if (!(d2 < best)) continue;
    best = d2;
    const double dist = std::sqrt(d2);
    s = dist - r;
    n = dist > 0.0 ? (1.0 / dist) * d : g.mesh.normals[t];
  }
}

}  // namespace wetdem
