// Snapshots of a System for ParaView: particles as vertices, contacts and bridges as lines.
#pragma once

#include <string>

#include "wetdem/engine/system.hpp"
#include "wetdem/engine/wall_loads.hpp"
#include "wetdem/io/vtu.hpp"

namespace wetdem {

// Per-particle liquid content V_f + 1/2 sum V_b (particle bridges) + sum V_b (wall bridges), so
// each drop is counted once (thesis 2.7.4); and the counts of bridges and empty contacts.
struct ParticleLiquid {
  std::vector<double> liquid;
  std::vector<double> bridges;
  std::vector<double> empty_contacts;
};
ParticleLiquid particle_liquid(const System& s);

// Particle fields: id, species, velocity, angular_velocity, radius, force, film_volume, liquid,
// bridges, empty_contacts, ruptures, released_liquid.
VtuMesh particle_mesh(const System& s);
// Contact fields (one line per touching pair, bridge or empty contact; walls included):
// particle_a, particle_b (wall: -1 - wall index), overlap, normal_force, tangential_force,
// capillary_force, bridge_volume, contact_radius (0 when not touching, never NaN).
VtuMesh contact_mesh(const System& s);
// A mesh wall's triangles where they are now (walls/mesh_wall.hpp), for ParaView: cell fields
// `triangle` (its index in the STL file, counted from 0) and `normal` (its unit normal, by its
// vertex order after the orientation repair); with `loads` (engine/wall_loads.hpp) also `force`
// (the particles' force on the triangle [N]), `traction` (that force over its area [Pa]) and
// `contacts` (its touching contacts, shares of those on its edges and corners). Every mesh is
// written at each snapshot (meshes.pvd), with its loads then.
VtuMesh wall_mesh(const Wall& w, const TriangleLoads* loads = nullptr);

}  // namespace wetdem
