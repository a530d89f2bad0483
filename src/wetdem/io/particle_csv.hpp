// Particle list files (CSV): a header naming the columns, then one particle per line.
//   id,x,y,z,vx,vy,vz,wx,wy,wz,radius[,film_volume][,fixed][,species]
// SI units (m, m/s, rad/s, m^3). id, x, y, z and radius are required; the rest default to 0.
// fixed = 1: the particle never moves (a rough base, a fixed obstacle); it has contacts and
// bridges like any other (its velocities must be 0). species: the particle's species, its index
// (0, 1, ...) in the case's [[species]] (checked against them at setup).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

struct ParticleRow {
  std::uint32_t id = 0;
  Vec3 position, velocity, angular_velocity;
  double radius = 0.0;
  double film_volume = 0.0;
  bool fixed = false;
  std::uint32_t species = 0;
};

struct ParticleList {
  std::vector<ParticleRow> rows;
  bool has_film = false;
  bool has_species = false;
};

// Throws InputError naming the file, line and column of anything it cannot use.
ParticleList read_particle_csv(const std::string& path);
ParticleList parse_particle_csv(const std::string& text, const std::string& origin);

}  // namespace wetdem
