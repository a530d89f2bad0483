// Small validation scenes for the physics tests: a handful of spheres and planar walls, built the
// way `build_system` builds a generic scene (drum off, model from the case schema), with particles
// placed by hand so that each test controls positions, velocities and film volumes exactly.
// Particles are found by their id (the engine re-sorts them internally along a Morton curve).
#pragma once

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <omp.h>
#include <unistd.h>

#include "wetdem/case/config.hpp"
#include "wetdem/core/constants.hpp"
#include "wetdem/engine/system.hpp"
#include "wetdem/scene/setup.hpp"

namespace wetdem::test {

// Table 1 glass beads.
inline constexpr double r_p = 1.25e-3;   // [m]
inline constexpr double rho_p = 2500.0;  // [kg/m^3]
inline constexpr double nl = 1e-12;      // one nanolitre [m^3]

struct Ball {
  std::uint32_t id = 0;
  Vec3 x, v, w;
  double radius = r_p;
  double film = 0.0;          // V_f [m^3]
  std::uint32_t species = 0;  // its [[species]] (0: the only one, without [[species]])
};

// A generic scene: drum off, gravity off unless set, the given [[wall]] tables and `key=value`
// settings on top of the built-in defaults.
inline Config scene_config(const std::string& walls_toml = "",
                           const std::vector<std::string>& sets = {}) {
  Config c = Config::from_string(walls_toml, "<test scene>");
  c.set("drum.enabled=false");
  c.set("particles.source=\"file\"");
  c.set("simulation.gravity=[0.0, 0.0, 0.0]");
  for (const auto& s : sets) c.set(s);
  return c;
}

// A plane wall as a [[wall]] table.
inline std::string plane_wall(const std::string& name, Vec3 point, Vec3 normal, bool bridges,
                              double alpha = 0.25) {
  auto v = [](Vec3 a) { return fmt::format("[{:.17g}, {:.17g}, {:.17g}]", a.x, a.y, a.z); };
  return "[[wall]]\nname = \"" + name + "\"\ntype = \"plane\"\npoint = " + v(point) +
         "\nnormal = " + v(normal) + "\nbridges = " + (bridges ? "true" : "false") +
         "\nbridge_force_factor = " + fmt::format("{:.17g}", alpha) + "\n";
}

// Writes the balls as a particle list (CSV with a film column, full precision) and builds the
// scene the way `wetdem run` builds a generic case: build_system + initialize.
inline System make_scene(Config c, const std::vector<Ball>& balls) {
  static int counter = 0;
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      fmt::format("wetdem_scene_{}_{}.csv", static_cast<long>(::getpid()), counter++);
  {
    std::ofstream out(file);
    out << "id,x,y,z,vx,vy,vz,wx,wy,wz,radius,film_volume,species\n";
    for (const auto& b : balls)
      out << fmt::format(
          "{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
          "{:.17g},{:.17g},{}\n",
          b.id, b.x.x, b.x.y, b.x.z, b.v.x, b.v.y, b.v.z, b.w.x, b.w.y, b.w.z, b.radius, b.film,
          b.species);
  }
  c.set("particles.file=\"" + file.string() + "\"");
  System s = build_system(c);
  std::filesystem::remove(file);
  s.initialize();
  return s;
}

inline std::size_t index_of(const System& s, std::uint32_t id) {
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (s.particles.id[i] == id) return i;
  ADD_FAILURE() << "no particle with id " << id;
  return 0;
}

// Pair-table index of the pair of particles with ids a and b, or -1.
inline std::int64_t pair_of(const System& s, std::uint32_t a, std::uint32_t b) {
  const auto i = static_cast<std::uint32_t>(index_of(s, a));
  const auto j = static_cast<std::uint32_t>(index_of(s, b));
  return s.pairs.find(std::min(i, j), std::max(i, j));
}

inline ContactRecord pair_record(const System& s, std::uint32_t a, std::uint32_t b) {
  const std::int64_t k = pair_of(s, a, b);
  if (k < 0) {
    ADD_FAILURE() << "no pair record for particles " << a << " and " << b;
    return {};
  }
  return s.pairs.contact_record(static_cast<std::size_t>(k));
}

inline double bridge_volume(const System& s, std::uint32_t a, std::uint32_t b) {
  return pair_record(s, a, b).bridge_volume;
}

// The wall-table entry of particle `id` and wall `wall`; the particle must be near the wall.
inline std::size_t wall_slot(const System& s, std::uint32_t id, std::size_t wall) {
  const std::int64_t e = s.wall_table.find(static_cast<std::uint32_t>(index_of(s, id)),
                                           static_cast<std::uint32_t>(wall));
  if (e < 0)
    throw std::runtime_error("particle " + std::to_string(id) + " has no record with wall " +
                             std::to_string(wall) + ": it is not near it");
  return static_cast<std::size_t>(e);
}

inline double film(const System& s, std::uint32_t id) {
  return s.particles.film_volume[index_of(s, id)];
}

inline Vec3& position(System& s, std::uint32_t id) {
  return s.particles.position[index_of(s, id)];
}

// Moves particles by hand and re-runs the force pass and the bridge stage (steps 3 and 5 of
// SPEC section 3) without integrating: the liquid events then follow from positions we chose.
inline void forces_and_bridges(System& s, bool rebuild = false) {
  if (rebuild) s.rebuild_neighbors(false);
  s.compute_forces();
  s.bridge_stage();
}

// A head-on collision of the two beads of `s` (ids 0 and 1, apart along x, closing at v_rel):
// steps until they separate again (at most max_steps). The time in contact, the restitution
// -(v_0 - v_1) / v_rel after it, and whether it ended; steps with a pair table of another size
// than one are counted (a test of two beads expects none).
struct HeadOnCollision {
  double duration = 0.0;     // [s]
  double restitution = 0.0;  // [-]
  bool ended = false;
  int steps_without_one_pair = 0;
};
inline HeadOnCollision run_head_on(System& s, double v_rel, int max_steps) {
  HeadOnCollision out;
  std::int64_t touching_steps = 0;
  bool started = false;
  for (int step = 0; step < max_steps && !out.ended; ++step) {
    s.advance();
    out.steps_without_one_pair += s.pairs.size() != 1;
    const bool touching = s.pairs.size() == 1 && s.pairs.gap[0] < 0.0;
    if (touching) {
      started = true;
      ++touching_steps;
    } else if (started) {
      out.ended = true;
    }
  }
  const Vec3 va = s.particles.velocity[index_of(s, 0)], vb = s.particles.velocity[index_of(s, 1)];
  out.duration = static_cast<double>(touching_steps) * s.model.dt;
  out.restitution = -(va.x - vb.x) / v_rel;
  return out;
}

// Sets the thread count for a scope (the same-bits-on-any-thread-count tests).
struct ThreadCount {
  int before = omp_get_max_threads();
  explicit ThreadCount(int n) { omp_set_num_threads(n); }
  ~ThreadCount() { omp_set_num_threads(before); }
  ThreadCount(const ThreadCount&) = delete;
  ThreadCount& operator=(const ThreadCount&) = delete;
};

// Relative difference, for "to 1e-12 relative" assertions.
inline double rel(double a, double b) {
  const double m = std::max(std::fabs(a), std::fabs(b));
  return m == 0.0 ? 0.0 : std::fabs(a - b) / m;
}

}  // namespace wetdem::test
