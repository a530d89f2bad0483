// Fixed particles (`fixed` column of a particle list): infinite mass, never moving, contacts and
// bridges like any other particle.
//  * a fixed bead under gravity and hit by a free one stays where it is, bit for bit, at rest;
//  * a free bead hitting a fixed one head-on rebounds with the spring-dashpot's closed form for
//    a partner of infinite mass: reduced mass m* = m, so e = exp(-gamma pi / (2 m w)) with
//    w = sqrt(k/m - (gamma/2m)^2) (not the e of two free beads, whose m* = m/2);
//  * a bridge between a free and a fixed bead forms from both films and ruptures sharing them,
//    volumes as worked by hand in the rupture tests, the audit to 1e-12;
//  * a fixed particle with a velocity in the list is refused, naming it.
#include <gtest/gtest.h>

#include "../support/messages.hpp"
#include "scene.hpp"
#include "wetdem/io/particle_csv.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {
constexpr double tol = 1e-12 * 1e-9;

// make_scene with a `fixed` column: writes the list itself
System scene_with_fixed(Config c, const std::vector<Ball>& balls, const std::vector<bool>& fixed) {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      fmt::format("wetdem_fixed_{}.csv", static_cast<long>(::getpid()));
  {
    std::ofstream out(file);
    out << "id,x,y,z,vx,vy,vz,wx,wy,wz,radius,film_volume,fixed\n";
    for (std::size_t k = 0; k < balls.size(); ++k) {
      const Ball& b = balls[k];
      out << fmt::format(
          "{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
          "{:.17g},{:.17g},{}\n",
          b.id, b.x.x, b.x.y, b.x.z, b.v.x, b.v.y, b.v.z, b.w.x, b.w.y, b.w.z, b.radius, b.film,
          fixed[k] ? 1 : 0);
    }
  }
  c.set("particles.file=\"" + file.string() + "\"");
  System s = build_system(c);
  std::filesystem::remove(file);
  s.initialize();
  return s;
}
}  // namespace

TEST(FixedParticles, AFixedBeadStaysPutUnderGravityAndImpact) {
  const Config c = scene_config("", {"simulation.gravity=[0.0, -9.81, 0.0]"});
  const Vec3 x0{1e-3, 2e-3, 3e-3};
  // a free bead 0.2 mm above it, falling onto it with 0.3 m/s, a little off-centre
  System s = scene_with_fixed(
      c,
      {{0, x0, {}, {}, r_p, 50 * nl},
       {1, x0 + Vec3{0.3e-3, 2 * r_p + 0.2e-3, 0}, {0, -0.3, 0}, {}, r_p, 50 * nl}},
      {true, false});
  bool touched = false;
  for (int k = 0; k < 4000; ++k) {  // 10 ms: the fall, the impact, off it sideways
    s.advance();
    for (std::size_t q = 0; q < s.pairs.size(); ++q) touched = touched || s.pairs.gap[q] < 0.0;
  }
  const std::size_t f = index_of(s, 0);
  EXPECT_TRUE(s.particles.fixed(f));
  EXPECT_EQ(s.particles.position[f], x0);
  EXPECT_EQ(s.particles.velocity[f], Vec3{});
  EXPECT_EQ(s.particles.angular_velocity[f], Vec3{});
  // the free one did hit it, off-centre: it left sideways (+x)
  EXPECT_TRUE(touched);
  EXPECT_GT(s.particles.velocity[index_of(s, 1)].x, 0.01);
  const Diagnostics d = s.diagnostics();
  EXPECT_TRUE(std::isfinite(d.kinetic_energy));
  EXPECT_LE(rel(d.liquid_total, 100 * nl), 1e-12);
}

TEST(FixedParticles, HeadOnReboundHasTheRestitutionOfAnInfiniteMassPartner) {
  const Config c = scene_config("", {"liquid.enabled=false", "simulation.time_step=2e-7"});
  const double v0 = 0.5;
  System s = scene_with_fixed(c,
                              {{0, {0, 0, 0}, {}, {}, r_p, 0.0},
                               {1, {2 * r_p + 0.10003e-3, 0, 0}, {-v0, 0, 0}, {}, r_p, 0.0}},
                              {true, false});
  for (int k = 0; k < 1500; ++k) s.advance();  // 0.3 ms: 0.2 ms to contact, t_c ~ 12 us, apart
  const std::size_t b = index_of(s, 1);
  const double m = 1.0 / s.particles.inv_mass[b];
  const double k = s.model.particle_particle.stiffness, gamma = s.model.particle_particle.damping;
  const double beta = gamma / (2.0 * m), w = std::sqrt(k / m - beta * beta);
  const double e = std::exp(-beta * pi / w);
  EXPECT_NEAR(s.particles.velocity[b].x, e * v0, 2e-3 * v0);
  // two free beads of this law rebound with 0.9; against a fixed one m* doubles: e is higher
  EXPECT_GT(e, 0.9);
  EXPECT_EQ(s.particles.position[index_of(s, 0)], Vec3{});
}

TEST(FixedParticles, BridgeWithAFixedBeadFormsAndRupturesSharingItsLiquid) {
  // the rupture tests' pair: X fixed (film 0), Y free (film 400 nl) touching; then Y pulled
  // 2 mm away: h = 200 nl to each (neither has another bridge: all to the films)
  const Config c = scene_config("", {"liquid.distribution_coefficient=0.5"});
  const double t = 2 * r_p - 1e-8;
  System s = scene_with_fixed(
      c, {{0, {0, 0, 0}, {}, {}, r_p, 0.0}, {1, {t, 0, 0}, {}, {}, r_p, 400 * nl}}, {true, false});
  s.bridge_stage();
  EXPECT_NEAR(bridge_volume(s, 0, 1), 400 * nl, tol);
  position(s, 1) = {t + 2e-3, 0, 0};
  forces_and_bridges(s);
  EXPECT_EQ(bridge_volume(s, 0, 1), 0.0);
  EXPECT_NEAR(film(s, 0), 200 * nl, tol);
  EXPECT_NEAR(film(s, 1), 200 * nl, tol);
  EXPECT_LE(rel(s.liquid_total(), 400 * nl), 1e-12);
}

TEST(FixedParticles, AMovingFixedParticleIsRefused) {
  const std::string text =
      "id,x,y,z,vx,vy,vz,wx,wy,wz,radius,fixed\n"
      "0,0,0,0,0,0,0,0,0,0,0.001,1\n"
      "7,0.01,0,0,0,0.5,0,0,0,0,0.001,1\n";
  expect_has(input_error([&] { parse_particle_csv(text, "base.csv"); }),
             {"base.csv:3", "particle 7", "fixed", "vx, vy, vz"});
  expect_has(input_error([&] {
               parse_particle_csv("id,x,y,z,radius,fixed\n0,0,0,0,0.001,2\n", "base.csv");
             }),
             {"base.csv:2", "fixed = 2", "0 or 1"});
}
