// Random placement at setup: random sequential addition (RSA). Candidates are drawn uniformly in a
// region and kept when they overlap nothing placed before them (nor a given obstacle, nor a wall;
// across periodic boundaries by the minimum image), up to a number of tries per particle. One
// seeded engine, one thread: the same positions on any thread count and for the same seed. RSA
// jams: spheres near a packing fraction of 0.38, discs on a plane near a coverage of 0.547; the
// callers refuse targets beyond what it reaches.
//   Widom 1966; Feder 1980 (the jamming limits); LIGGGHTS' insertion by random tries (`fix
//   insert/pack`) and MercuryDPM's InsertionBoundary work the same way.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "wetdem/boundary/periodic.hpp"
#include "wetdem/core/constants.hpp"
#include "wetdem/core/vec3.hpp"
#include "wetdem/walls/wall.hpp"

namespace wetdem {

// Uniform and normal deviates from the 64-bit Mersenne Twister by explicit formulas (not the
// library's distributions, whose algorithms differ between standard libraries): the same numbers
// on every platform.
struct Random {
  std::mt19937_64 engine;
  explicit Random(std::uint64_t seed) : engine(seed) {}
  double uniform() {  // (0, 1)
    return (static_cast<double>(engine() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  }
  double normal() {  // Box-Muller
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * pi * u2);
  }
};

// Where candidates are drawn: a box, or the cylinder inscribed in it along `axis` (its radius the
// smaller half-width across). A candidate lies wholly inside (its centre at least r from the
// sides; along a periodic axis it may reach through the face), or with `centre_plane` its centre
// on the plane y = lower.y (a layer on a floor).
struct PlacementRegion {
  enum class Shape { Box, Cylinder } shape = Shape::Box;
  Vec3 lower, upper;
  int axis = 1;  // the cylinder's axis: 0 x, 1 y, 2 z
  bool centre_plane = false;
  double volume() const;  // [m^3]; (the plane's area [m^2] with centre_plane)
};

// The obstacles a placement must not overlap, and the walls and the periodic box of the scene.
struct PlacementScene {
  std::vector<Vec3> position;  // spheres already there (placed ones are added)
  std::vector<double> radius;
  const std::vector<Wall>* walls = nullptr;
  PeriodicBox box;
};

// Places spheres of the radii (in order) in the region; appends them to `scene` and returns their
// positions. Throws InputError naming `what` (the key of the region) when a particle finds no
// place in `tries` candidates: the region is too full for random placement.
std::vector<Vec3> place_randomly(const std::vector<double>& radii, const PlacementRegion& region,
                                 PlacementScene& scene, Random& rng, const std::string& what,
                                 int tries = 20000);

}  // namespace wetdem
