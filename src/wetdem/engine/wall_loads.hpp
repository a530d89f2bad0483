// Wall loads: the force and torque that the particles exert on each wall (a mesh wall: summed
// over all of its contacts, WallTable), by kind: the contacts' normal force (spring and
// dashpot), their friction (the tangential force) and the capillary bridges. Newton's third law on
// the wall table's entries of the last force pass:
//   F_wall = -(f_n n + f_t - F_cap n)       (n from the wall to the particle)
//   T_wall = sum (x_c - x_0) x F_wall       (about the wall's point x_0)
// with the contact point x_c = x - (r + s/2) n, where the force acts (s: the gap). A drum's
// torque about its axis is the sum of its turning walls' T_z, and the power its drive delivers
// to keep it turning P = -T_z Omega. Not included: lubrication forces and the rolling-resistance
// torque (both off by default).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wetdem/engine/system.hpp"

namespace wetdem {

struct WallLoad {
  Vec3 normal, friction, bridge;  // [N], on the wall
  Vec3 torque;                    // [N m], of all three about the wall's point
  std::uint64_t contacts = 0, bridges = 0;
  Vec3 force() const { return normal + friction + bridge; }
};

// One per wall of the model, summed over the wall table's entries in their order (the same for
// any thread count).
std::vector<WallLoad> wall_loads(const System& s);
// The force on wall w alone (normal, friction and bridges), as wall_loads sums it.
Vec3 wall_force(const System& s, std::size_t w);

// The load of mesh wall w on each of its triangles: each contact's force (normal, friction and
// bridge, as wall_loads sums them) given to the triangle of its feature (mesh/mesh_contacts.hpp):
// a face contact to its triangle, an edge or vertex contact in equal shares to the triangles
// around the edge or the vertex; `contacts` counts the touching contacts the same way (a share
// of an edge's contact is 1/2). The forces of the triangles sum to the wall's force.
struct TriangleLoads {
  std::vector<Vec3> force;       // [N], on the triangle
  std::vector<double> contacts;  // touching contacts, shares of them
};
TriangleLoads mesh_triangle_loads(const System& s, std::size_t w);

// walls.csv: one row per output and wall.
std::string wall_loads_header();
std::string wall_loads_rows(const System& s, const std::vector<WallLoad>& loads);

}  // namespace wetdem
