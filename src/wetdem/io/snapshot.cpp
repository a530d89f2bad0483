#include "wetdem/io/snapshot.hpp"

#include <cmath>

#include "wetdem/walls/mesh_wall.hpp"

namespace wetdem {

ParticleLiquid particle_liquid(const System& s) {
  const std::size_t n = s.particles.size();
  ParticleLiquid out;
  out.liquid.assign(s.particles.film_volume.begin(), s.particles.film_volume.end());
  out.bridges.assign(n, 0.0);
  out.empty_contacts.assign(n, 0.0);
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const double vb = s.pairs.bridge_volume[k];
    for (const std::uint32_t p : {s.pairs.first[k], s.pairs.second[k]}) {
      out.liquid[p] += 0.5 * vb;
      if (vb > 0.0)
        out.bridges[p] += 1.0;
      else if (s.pairs.was_in_contact[k])
        out.empty_contacts[p] += 1.0;
    }
  }
  for (std::size_t slot = 0; slot < s.wall_table.size(); ++slot) {
    const auto& r = s.wall_table.record[slot];
    const std::size_t p = s.wall_table.particle[slot];
    out.liquid[p] += r.bridge_volume;
    if (r.bridge_volume > 0.0)
      out.bridges[p] += 1.0;
    else if (r.was_in_contact)
      out.empty_contacts[p] += 1.0;
  }
  return out;
}

namespace {
VtuField scalar(const std::string& name, std::vector<double> v) {
  return {name, 1, std::move(v)};
}
VtuField vector(const std::string& name, const std::vector<Vec3>& v) {
  VtuField f{name, 3, {}};
  f.data.reserve(3 * v.size());
  for (const auto& a : v) {
    f.data.push_back(a.x);
    f.data.push_back(a.y);
    f.data.push_back(a.z);
  }
  return f;
}
}  // namespace

VtuMesh particle_mesh(const System& s) {
  const auto& p = s.particles;
  const std::size_t n = p.size();
  VtuMesh m;
  m.points = p.position;
  m.connectivity.resize(n);
  m.offsets.resize(n);
  m.types.assign(n, 1);
  std::vector<double> id(n), species(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    m.connectivity[i] = static_cast<std::int64_t>(i);
    m.offsets[i] = static_cast<std::int64_t>(i + 1);
    id[i] = p.id[i];
    species[i] = p.species.empty() ? 0.0 : p.species[i];  // (its index in [[species]])
  }
  ParticleLiquid liq = particle_liquid(s);
  m.point_fields.push_back(scalar("id", std::move(id)));
  m.point_fields.push_back(scalar("species", std::move(species)));
  m.point_fields.push_back(vector("velocity", p.velocity));
  m.point_fields.push_back(vector("angular_velocity", p.angular_velocity));
  m.point_fields.push_back(scalar("radius", p.radius));
  m.point_fields.push_back(vector("force", p.force));
  m.point_fields.push_back(scalar("film_volume", p.film_volume));
  m.point_fields.push_back(scalar("liquid", std::move(liq.liquid)));
  m.point_fields.push_back(scalar("bridges", std::move(liq.bridges)));
  m.point_fields.push_back(scalar("empty_contacts", std::move(liq.empty_contacts)));
  // the liquid bridges to other particles that ruptured since the run began
  m.point_fields.push_back(
      scalar("ruptures", std::vector<double>(p.ruptures.begin(), p.ruptures.end())));
  m.point_fields.push_back(scalar("released_liquid", p.released_liquid));
  bool any_fixed = false;
  for (std::size_t i = 0; i < n && !any_fixed; ++i) any_fixed = p.fixed(i);
  if (any_fixed) {  // 1: a fixed particle (a rough base, an obstacle)
    std::vector<double> fixed(n);
    for (std::size_t i = 0; i < n; ++i) fixed[i] = p.fixed(i) ? 1.0 : 0.0;
    m.point_fields.push_back(scalar("fixed", std::move(fixed)));
  }
  if (s.model.periodic.any()) {  // the periods crossed: unwrapped = position + image L
    std::vector<double> image(3 * n);
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) image[3 * i + a] = p.image[i].n[a];
    m.point_fields.push_back(VtuField{"image", 3, std::move(image)});
  }
  return m;
}

VtuMesh contact_mesh(const System& s) {
  const auto& p = s.particles;
  const auto& t = s.pairs;
  VtuMesh m;
  std::vector<double> a, b, overlap, fn, fcap, vb, radius;
  std::vector<Vec3> ft;
  auto line = [&](const Vec3& x0, const Vec3& x1) {
    m.points.push_back(x0);
    m.points.push_back(x1);
    const auto k = static_cast<std::int64_t>(m.points.size());
    m.connectivity.push_back(k - 2);
    m.connectivity.push_back(k - 1);
    m.offsets.push_back(k);
    m.types.push_back(3);
  };
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double gap = t.gap[k];
    if (!(gap < 0.0) && !t.was_in_contact[k]) continue;
    const std::uint32_t i = t.first[k], j = t.second[k];
    // (across a periodic boundary: to the partner's image beside i)
    const Vec3 d = t.image_shift.empty() ? p.position[i] - p.position[j]
                                         : (p.position[i] - p.position[j]) + t.image_shift[k];
    line(p.position[i], t.image_shift.empty() ? p.position[j] : p.position[i] - d);
    a.push_back(p.id[i]);
    b.push_back(p.id[j]);
    overlap.push_back(-gap);
    fn.push_back(t.normal_force[k]);
    fcap.push_back(t.capillary_force[k]);
    vb.push_back(t.bridge_volume[k]);
    const double r_star = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
    radius.push_back(gap < 0.0 ? std::sqrt(-gap * r_star) : 0.0);
    const Vec3 n = (1.0 / norm(d)) * d;
    ft.push_back(t.force[k] - dot(t.force[k], n) * n);
  }
  for (std::size_t slot = 0; slot < s.wall_table.size(); ++slot) {
    const auto& r = s.wall_table.record[slot];
    const double gap = s.wall_table.gap[slot];
    if (!(gap < 0.0) && !r.was_in_contact) continue;
    const std::size_t i = s.wall_table.particle[slot];
    const std::uint32_t w = s.wall_table.wall[slot];
    const Vec3 n = s.wall_table.contact_normal(slot, s.model.walls[w], p.position[i], p.radius[i]);
    line(p.position[i], p.position[i] - (p.radius[i] + gap) * n);
    a.push_back(p.id[i]);
    b.push_back(-1.0 - static_cast<double>(w));
    overlap.push_back(-gap);
    fn.push_back(s.wall_table.normal_force[slot]);
    fcap.push_back(s.wall_table.capillary_force[slot]);
    vb.push_back(r.bridge_volume);
    radius.push_back(gap < 0.0 ? std::sqrt(-gap * p.radius[i]) : 0.0);
    ft.push_back(s.wall_table.tangential_force[slot]);
  }
  m.cell_fields.push_back(scalar("particle_a", std::move(a)));
  m.cell_fields.push_back(scalar("particle_b", std::move(b)));
  m.cell_fields.push_back(scalar("overlap", std::move(overlap)));
  m.cell_fields.push_back(scalar("normal_force", std::move(fn)));
  m.cell_fields.push_back(vector("tangential_force", ft));
  m.cell_fields.push_back(scalar("capillary_force", std::move(fcap)));
  m.cell_fields.push_back(scalar("bridge_volume", std::move(vb)));
  m.cell_fields.push_back(scalar("contact_radius", std::move(radius)));
  return m;
}

VtuMesh wall_mesh(const Wall& w, const TriangleLoads* loads) {
  VtuMesh m;
  if (w.shape != WallShape::Mesh || !w.mesh) return m;
  const TriangleMesh& mesh = w.mesh->mesh;
  m.points = mesh.vertices;
  std::vector<Vec3> normals = mesh.normals;
  if (w.posed) {
    for (Vec3& v : m.points) v = w.from_mesh_frame(v);
    for (Vec3& n : normals) n = w.turn.apply(n);
  }
  std::vector<double> triangle(mesh.triangle_count());
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) m.connectivity.push_back(mesh.triangles[t][k]);
    m.offsets.push_back(static_cast<std::int64_t>(3 * (t + 1)));
    m.types.push_back(5);  // VTK_TRIANGLE
    triangle[t] = static_cast<double>(mesh.source_triangle[t]);
  }
  m.cell_fields.push_back(scalar("triangle", std::move(triangle)));
  m.cell_fields.push_back(vector("normal", normals));
  if (loads != nullptr && loads->force.size() == mesh.triangle_count()) {
    std::vector<Vec3> traction(mesh.triangle_count());
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
      const double area = 0.5 * norm(cross(mesh.corner(t, 1) - mesh.corner(t, 0),
                                           mesh.corner(t, 2) - mesh.corner(t, 0)));
      traction[t] = area > 0.0 ? (1.0 / area) * loads->force[t] : Vec3{};
    }
    m.cell_fields.push_back(vector("force", loads->force));
    m.cell_fields.push_back(vector("traction", traction));
    m.cell_fields.push_back(scalar("contacts", loads->contacts));
  }
  return m;
}

}  // namespace wetdem
