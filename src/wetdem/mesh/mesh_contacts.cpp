// The sphere-mesh contacts (mesh/mesh_contacts.hpp): the nearest point of every candidate, then
// the local-minimum rule over the triangles around each edge and vertex.
#include "wetdem/mesh/mesh_contacts.hpp"

#include <algorithm>

namespace wetdem {

namespace {

TriangleNearest nearest_of_triangle(const TriangleMesh& mesh, std::uint32_t t, const Vec3& x) {
  return nearest_on_triangle(x, mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2),
                             mesh_feature_snap);
}

}  // namespace

namespace {

bool share_a_corner(const TriangleMesh& mesh, std::uint32_t a, std::uint32_t b) {
  for (const std::uint32_t u : mesh.triangles[a])
    for (const std::uint32_t v : mesh.triangles[b])
      if (u == v) return true;
  return false;
}

// Keeps, of each group of contacts [first, end) joined through the shared corners of their
// triangles and whose normals agree to smooth_cos, the deepest (the first of the lowest gap: they
// come in ascending triangle order).
void merge_smooth_faces(const TriangleMesh& mesh, double smooth_cos, std::size_t first,
                        std::vector<MeshContact>& contacts) {
  const std::size_t n = contacts.size() - first;
  if (n < 2) return;
  std::vector<std::size_t> group(n);
  for (std::size_t i = 0; i < n; ++i) group[i] = i;
  auto root = [&](std::size_t i) {
    while (group[i] != i) i = group[i];
    return i;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const MeshContact& a = contacts[first + i];
    for (std::size_t j = i + 1; j < n; ++j) {
      const MeshContact& b = contacts[first + j];
      if (!(dot(a.normal, b.normal) >= smooth_cos)) continue;
      if (!share_a_corner(mesh, a.triangle, b.triangle)) continue;
      const std::size_t ra = root(i), rb = root(j);
      if (ra != rb) group[std::max(ra, rb)] = std::min(ra, rb);
    }
  }
  // each group's deepest
  std::vector<std::size_t> best(n, n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = root(i);
    if (best[r] == n || contacts[first + i].gap < contacts[first + best[r]].gap) best[r] = i;
  }
  std::size_t kept = first;
  for (std::size_t i = 0; i < n; ++i)
    if (best[root(i)] == i) contacts[kept++] = contacts[first + i];
  contacts.resize(kept);
}

}  // namespace

void find_mesh_contacts(const TriangleMesh& mesh, const Vec3& centre, double radius, double reach,
                        std::span<const std::uint32_t> candidates, MeshContactScratch& scratch,
                        std::vector<MeshContact>& contacts, double smooth_cos) {
  const std::size_t first_contact = contacts.size();
  auto& evaluated = scratch.evaluated;
  auto& decided = scratch.decided;
  evaluated.clear();
  decided.clear();
  for (const std::uint32_t t : candidates) evaluated.push_back({t, {}});
  // (candidates usually come ascending, without repeats: then nothing to sort)
  auto before = [](const auto& a, const auto& b) { return a.triangle < b.triangle; };
  if (std::adjacent_find(evaluated.begin(), evaluated.end(), [&](const auto& a, const auto& b) {
        return !before(a, b);
      }) != evaluated.end()) {
    std::sort(evaluated.begin(), evaluated.end(), before);
    evaluated.erase(
        std::unique(evaluated.begin(), evaluated.end(),
                    [](const auto& a, const auto& b) { return a.triangle == b.triangle; }),
        evaluated.end());
  }
  const std::size_t n_candidates = evaluated.size();
  for (auto& e : evaluated) e.nearest = nearest_of_triangle(mesh, e.triangle, centre);

  // the nearest point of any triangle: a candidate's (binary search), one looked up before, or
  // evaluated now (a neighbour the candidate list lacks)
  auto nearest_of = [&](std::uint32_t t) -> TriangleNearest {
    const auto end = evaluated.begin() + static_cast<std::ptrdiff_t>(n_candidates);
    const auto it = std::lower_bound(evaluated.begin(), end, t,
                                     [](const auto& e, std::uint32_t v) { return e.triangle < v; });
    if (it != end && it->triangle == t) return it->nearest;
    for (std::size_t i = n_candidates; i < evaluated.size(); ++i)
      if (evaluated[i].triangle == t) return evaluated[i].nearest;
    evaluated.push_back({t, nearest_of_triangle(mesh, t, centre)});
    return evaluated.back().nearest;
  };
  auto first_time = [&](MeshFeatureKind kind, std::uint32_t index) {
    const std::pair<MeshFeatureKind, std::uint32_t> key{kind, index};
    if (std::find(decided.begin(), decided.end(), key) != decided.end()) return false;
    decided.push_back(key);
    return true;
  };

  for (std::size_t i = 0; i < n_candidates; ++i) {
    const std::uint32_t t = evaluated[i].triangle;
    const TriangleNearest near = evaluated[i].nearest;
    const Vec3 d = centre - near.point;
    const double distance = norm(d);
    const double gap = distance - radius;
    if (!(gap <= reach)) continue;

    MeshContact c = contact_at(mesh, t, near, centre, radius);
    if (is_edge(near.feature)) {
      const std::uint32_t e = mesh.triangle_edges[t][edge_number(near.feature)];
      if (!first_time(MeshFeatureKind::Edge, e)) continue;
      const auto& ends = mesh.edge_vertices[e];
      bool local_minimum = true;
      for (const std::uint32_t u : mesh.edge_triangles(e)) {
        if (u == t) continue;
        const TriangleNearest other = nearest_of(u);
        const bool same_edge =
            is_edge(other.feature) && mesh.triangle_edges[u][edge_number(other.feature)] == e;
        const bool end_vertex = is_vertex(other.feature) &&
                                (mesh.triangles[u][vertex_number(other.feature)] == ends[0] ||
                                 mesh.triangles[u][vertex_number(other.feature)] == ends[1]);
        if (!same_edge && !end_vertex) {
          local_minimum = false;
          break;
        }
      }
      if (!local_minimum) continue;
      c.kind = MeshFeatureKind::Edge;
      c.feature_index = e;
    } else if (is_vertex(near.feature)) {
      const std::uint32_t v = mesh.triangles[t][vertex_number(near.feature)];
      if (!first_time(MeshFeatureKind::Vertex, v)) continue;
      bool local_minimum = true;
      for (const std::uint32_t u : mesh.vertex_triangles(v)) {
        if (u == t) continue;
        const TriangleNearest other = nearest_of(u);
        if (!is_vertex(other.feature) || mesh.triangles[u][vertex_number(other.feature)] != v) {
          local_minimum = false;
          break;
        }
      }
      if (!local_minimum) continue;
      c.kind = MeshFeatureKind::Vertex;
      c.feature_index = v;
    }
    contacts.push_back(c);
  }
  if (smooth_cos < 1.0) merge_smooth_faces(mesh, smooth_cos, first_contact, contacts);
}

MeshContact contact_at(const TriangleMesh& mesh, std::uint32_t t, const TriangleNearest& near,
                       const Vec3& centre, double radius) {
  const Vec3 d = centre - near.point;
  const double distance = norm(d);
  MeshContact c;
  c.gap = distance - radius;
  c.normal =
      distance > 0.0 ? Vec3{d.x / distance, d.y / distance, d.z / distance} : mesh.normals[t];
  c.point = near.point;
  c.triangle = t;
  c.feature = near.feature;
  c.kind = MeshFeatureKind::Face;
  c.feature_index = t;
  return c;
}

std::vector<MeshContact> find_mesh_contacts(const TriangleMesh& mesh, const Vec3& centre,
                                            double radius, double reach,
                                            std::span<const std::uint32_t> candidates) {
  MeshContactScratch scratch;
  std::vector<MeshContact> contacts;
  find_mesh_contacts(mesh, centre, radius, reach, candidates, scratch, contacts);
  return contacts;
}

}  // namespace wetdem
