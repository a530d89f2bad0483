#include "wetdem/engine/wall_loads.hpp"

#include <fmt/format.h>

#include <span>

namespace wetdem {

namespace {
// Entry k's force on its wall, by kind, and its unit normal (from the wall to the particle).
struct EntryLoad {
  Vec3 n, normal, friction, bridge;
};
EntryLoad entry_load(const System& s, std::size_t k) {
  const WallTable& t = s.wall_table;
  const Particles& p = s.particles;
  const std::uint32_t i = t.particle[k];
  // (a mesh's slots: their own contacts' normals)
  const Vec3 n = t.contact_normal(k, s.model.walls[t.wall[k]], p.position[i], p.radius[i]);
  return {n, (-t.normal_force[k]) * n, -1.0 * t.tangential_force[k], t.capillary_force[k] * n};
}
}  // namespace

Vec3 wall_force(const System& s, std::size_t w) {
  const WallTable& t = s.wall_table;
  Vec3 f;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!t.active[k] || t.wall[k] != w) continue;
    const EntryLoad e = entry_load(s, k);
    f += e.normal + e.friction + e.bridge;
  }
  return f;
}

std::vector<WallLoad> wall_loads(const System& s) {
  std::vector<WallLoad> out(s.model.walls.size());
  const WallTable& t = s.wall_table;
  const Particles& p = s.particles;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!t.active[k]) continue;
    const std::uint32_t i = t.particle[k];
    const Wall& wall = s.model.walls[t.wall[k]];
    const EntryLoad e = entry_load(s, k);
    const Vec3 &n = e.n, &normal = e.normal, &friction = e.friction, &bridge = e.bridge;
    WallLoad& load = out[t.wall[k]];
    load.normal += normal;
    load.friction += friction;
    load.bridge += bridge;
    const Vec3 contact_point = p.position[i] - (p.radius[i] + 0.5 * t.gap[k]) * n;
    load.torque += cross(contact_point - wall.point, normal + friction + bridge);
    load.contacts += t.gap[k] < 0.0;
    load.bridges += t.record[k].bridge_volume > 0.0;
  }
  return out;
}

TriangleLoads mesh_triangle_loads(const System& s, std::size_t w) {
  TriangleLoads out;
  const Wall& wall = s.model.walls[w];
  if (wall.shape != WallShape::Mesh || !wall.mesh) return out;
  const TriangleMesh& mesh = wall.mesh->mesh;
  out.force.assign(mesh.triangle_count(), {});
  out.contacts.assign(mesh.triangle_count(), 0.0);
  const WallTable& t = s.wall_table;
  if (!t.meshes) return out;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!t.active[k] || t.wall[k] != w || t.mesh_feature[k] == no_mesh_feature) continue;
    const EntryLoad e = entry_load(s, k);
    const Vec3 f = e.normal + e.friction + e.bridge;
    const std::uint32_t key = t.mesh_feature[k], index = key & ((1u << 30) - 1u);
    const auto kind = static_cast<MeshFeatureKind>(key >> 30);
    const std::span<const std::uint32_t> around =
        kind == MeshFeatureKind::Face
            ? std::span<const std::uint32_t>(&index, 1)
            : (kind == MeshFeatureKind::Edge ? mesh.edge_triangles(index)
                                             : mesh.vertex_triangles(index));
    const double share = 1.0 / static_cast<double>(around.size());
    for (const std::uint32_t u : around) {
      out.force[u] += share * f;
      if (t.gap[k] < 0.0) out.contacts[u] += share;
    }
  }
  return out;
}

std::string wall_loads_header() {
  return "# the force and torque of the particles on each wall (engine/wall_loads.hpp): the "
         "contacts' normal force, their friction and the bridges [N]; the torque about the "
         "wall's point [N m]\n"
         "time,wall,force_x,force_y,force_z,normal_x,normal_y,normal_z,friction_x,friction_y,"
         "friction_z,bridge_x,bridge_y,bridge_z,torque_x,torque_y,torque_z,contacts,bridges\n";
}

std::string wall_loads_rows(const System& s, const std::vector<WallLoad>& loads) {
  std::string out;
  for (std::size_t w = 0; w < loads.size(); ++w) {
    const WallLoad& l = loads[w];
    const Vec3 f = l.force();
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", s.time,
                       s.model.walls[w].name, f.x, f.y, f.z, l.normal.x, l.normal.y, l.normal.z,
                       l.friction.x, l.friction.y, l.friction.z, l.bridge.x, l.bridge.y, l.bridge.z,
                       l.torque.x, l.torque.y, l.torque.z, l.contacts, l.bridges);
  }
  return out;
}

}  // namespace wetdem
