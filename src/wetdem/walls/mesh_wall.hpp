// A triangle mesh as a wall (issue 39; a [[wall]] of type "mesh"): the mesh read from STL and
// checked (mesh/stl.hpp, mesh/triangle_mesh.hpp), the cell grid over its triangles
// (mesh/triangle_grid.hpp) and the two queries the engine asks of it:
//  * mesh_wall_contacts: the contacts of a sphere (mesh/mesh_contacts.hpp: one per smooth region,
//    two in a concave edge), among exactly the triangles within r + reach of its centre. The
//    candidates are filtered by their distance, so the contacts, and the triangle each is
//    computed from, depend on the mesh, the sphere and the reach only, never on the grid's cell
//    size or reach (the bits of a run do not depend on how the grid was built).
//  * mesh_wall_nearest: Wall::gap of a mesh, the gap and normal of the nearest point of the
//    surface (the deepest contact), for setup and placement checks; +infinity beyond the grid's
//    reach.
// A mesh acts on both of its sides, as LIGGGHTS' and MercuryDPM's triangle walls do: a contact's
// normal runs from the nearest point of the surface to the sphere's centre, whichever side the
// centre is on (a triangle's own normal only where the centre lies on the surface itself).
// The geometry is immutable once built and shared by the copies of a Model (Wall::mesh).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "wetdem/core/vec3.hpp"
#include "wetdem/mesh/mesh_contacts.hpp"
#include "wetdem/mesh/stl.hpp"
#include "wetdem/mesh/triangle_grid.hpp"
#include "wetdem/mesh/triangle_mesh.hpp"

namespace wetdem {

struct MeshWallGeometry {
  std::string file;  // the STL file as read (absolute or relative to the working directory)
  MeshPlacement placement;
  TriangleMesh mesh;
  MeshReport report;
  TriangleGrid grid;  // reach: the farthest a query usually asks (MeshWallGeometry::build)
  // how far beyond a particle's radius its contacts are sought at most, usually (the skin, or a
  // wall bridge's rupture distance): a particle's candidate triangles are cached out to its
  // radius, this margin and the skin (WallTable::mesh_candidates) [m]
  double query_margin = 0.0;
  // faces joined across an edge whose normals agree to this cosine are one smooth surface
  // (find_mesh_contacts; the wall's smooth_angle); 1: every face its own
  double smooth_cos = 1.0;
};

// Reads and checks the STL file, places it and bins it into a grid of the given reach [m] (a
// query farther than the reach merges cells: slower, the same result). Throws InputError with the
// library's messages (the file, the triangle and its line, or the byte counts).
MeshWallGeometry build_mesh_wall(const std::string& file, const MeshPlacement& placement,
                                 double grid_reach, const MeshOptions& options = {});

// Scratch of a thread's mesh queries (no allocation per call once grown).
struct MeshQueryScratch {
  std::vector<std::uint32_t> candidates;
  MeshContactScratch contacts;
};

// The contacts of the sphere (x, r) with gap <= reach (0: touching only), into `out` (cleared),
// in the order of mesh/mesh_contacts.hpp (ascending triangle). Sought among the triangles within
// r + reach of x, widened by the grid's query_pad: the contacts are then a function of the mesh,
// the sphere and the reach alone (mesh/mesh_contacts.hpp), whatever superset of those triangles
// a query reads.
void mesh_wall_contacts(const MeshWallGeometry& g, const Vec3& x, double r, double reach,
                        MeshQueryScratch& scratch, std::vector<MeshContact>& out);

// The same contacts, sought among `candidates` (ascending), which must hold every triangle within
// r + reach + grid.query_pad(r + reach) of x (a particle's cached candidates,
// WallTable::mesh_candidates): the same result as mesh_wall_contacts.
void mesh_wall_contacts_among(const MeshWallGeometry& g, const Vec3& x, double r, double reach,
                              std::span<const std::uint32_t> candidates, MeshQueryScratch& scratch,
                              std::vector<MeshContact>& out);

// The gap and unit normal of the nearest point of the surface (as Wall::gap); s = +infinity and
// n = 0 where no triangle lies within the grid's reach of x.
void mesh_wall_nearest(const MeshWallGeometry& g, const Vec3& x, double r, double& s, Vec3& n);

// A contact's feature as one number: kind (face 0, edge 1, vertex 2) in the top two bits, the
// mesh's index of the face, edge or vertex below (meshes hold fewer than 2^30 of each:
// build_mesh_wall checks). The key of a mesh contact's record (WallTable::mesh_feature) and the
// third key of its bridge events.
inline constexpr std::uint32_t no_mesh_feature = 0xFFFFFFFFu;
inline std::uint32_t mesh_feature_key(const MeshContact& c) {
  return (static_cast<std::uint32_t>(c.kind) << 30) | c.feature_index;
}

}  // namespace wetdem
