// The box wall (a solid cuboid obstacle, walls/wall.hpp): a sphere outside it meets the box's
// nearest point. At rest and pressed by delta it gets k delta (k of particle_wall, no damping at
// rest) along the line from that point to its centre:
//  * on a face, along the face's outward normal;
//  * over an edge, along the line from the edge, perpendicular to it;
//  * over a corner, along the line from the corner;
// a bead let go above the box comes to rest on its top face at r above it (to the overlap m g / k),
// and a bead beside the box falls past it freely (v = g t).
#include <gtest/gtest.h>

#include "../support/messages.hpp"
#include "scene.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {
constexpr double delta = 1e-6;
// centre (1, 2, 3) mm, edges 4, 6, 8 mm: x in [-1, 3], y in [-1, 5], z in [-1, 7] mm
const Vec3 centre{1e-3, 2e-3, 3e-3};
const Vec3 half{2e-3, 3e-3, 4e-3};

std::string box() {
  return "[[wall]]\nname = \"block\"\ntype = \"box\"\npoint = [0.001, 0.002, 0.003]\n"
         "size = [0.004, 0.006, 0.008]\n";
}

struct Push {
  Vec3 force;
  double k;
};

Push static_force(const Vec3& x) {
  const Config c = scene_config(box(), {"liquid.enabled=false"});
  System s = make_scene(c, {{0, x, {}, {}, r_p, 0.0}});
  s.compute_forces();
  return {s.particles.force[0], s.model.particle_wall.stiffness};
}

void expect_push(const Vec3& contact_point, const Vec3& direction, const char* where) {
  const Vec3 n = (1.0 / norm(direction)) * direction;
  const auto [f, k] = static_force(contact_point + (r_p - delta) * n);
  EXPECT_NEAR(norm(f), k * delta, 1e-6 * k * delta) << where;
  EXPECT_NEAR(dot(f, n) / norm(f), 1.0, 1e-12) << where;
}
}  // namespace

TEST(BoxWall, EveryFacePushesAlongItsOutwardNormal) {
  for (int axis = 0; axis < 3; ++axis)
    for (const double side : {-1.0, 1.0}) {
      Vec3 n{0, 0, 0};
      (&n.x)[axis] = side;
      // a point on the face, off its centre but inside it
      Vec3 p = centre + Vec3{0.3e-3, -0.4e-3, 0.5e-3};
      (&p.x)[axis] = (&centre.x)[axis] + side * (&half.x)[axis];
      expect_push(p, n, "face");
    }
}

TEST(BoxWall, AnEdgeAndACornerPushAlongTheLineFromTheirNearestPoint) {
  // the edge x = 3 mm, y = 5 mm (along z), its point at z = 4 mm; the sphere off it at 30 deg
  const double a = 30.0 * pi / 180.0;
  expect_push({3e-3, 5e-3, 4e-3}, {std::cos(a), std::sin(a), 0.0}, "edge x+ y+");
  // the edge y = -1 mm, z = 7 mm (along x)
  expect_push({0.0, -1e-3, 7e-3}, {0.0, -std::sin(a), std::cos(a)}, "edge y- z+");
  // the corner (-1, 5, -1) mm, the sphere along (-1, 2, -3)
  expect_push({-1e-3, 5e-3, -1e-3}, {-1.0, 2.0, -3.0}, "corner");
}

TEST(BoxWall, ABeadRestsOnTheTopAndOneBesideItFallsPast) {
  const Config c =
      scene_config(box(), {"liquid.enabled=false", "simulation.gravity=[0.0, -9.81, 0.0]"});
  {  // let go 0.1 mm above the top face (y = 5 mm), over its middle
    System s = make_scene(c, {{0, {1e-3, 5e-3 + r_p + 1e-4, 3e-3}, {}, {}, r_p, 0.0}});
    for (int k = 0; k < 200000; ++k) s.advance();  // 0.5 s: settled
    const double m = 1.0 / s.particles.inv_mass[0], kw = s.model.particle_wall.stiffness;
    EXPECT_NEAR(s.particles.position[0].y, 5e-3 + r_p - m * 9.81 / kw, 1e-2 * m * 9.81 / kw);
    EXPECT_NEAR(s.particles.position[0].x, 1e-3, 1e-12);
    EXPECT_NEAR(s.particles.position[0].z, 3e-3, 1e-12);
  }
  {  // beside the face x = 3 mm, 0.1 mm clear of it: falls past it untouched
    System s = make_scene(c, {{0, {3e-3 + r_p + 1e-4, 8e-3, 3e-3}, {}, {}, r_p, 0.0}});
    for (int k = 0; k < 20000; ++k) s.advance();  // 50 ms: 12 mm down, past the box
    const double t = 20000 * s.model.dt;
    EXPECT_NEAR(s.particles.velocity[0].y, -9.81 * t, 1e-9);
    EXPECT_DOUBLE_EQ(s.particles.velocity[0].x, 0.0);
    EXPECT_LT(s.particles.position[0].y, -2e-3);
  }
}

TEST(BoxWall, BadSizesAndPeriodsAreRefusedWithTheNumbers) {
  expect_has(input_error([] {
               scene_config("[[wall]]\nname = \"b\"\ntype = \"box\"\nsize = [0.01, 0.0, 0.01]\n");
             }),
             {"box wall 'b' needs size", "[0.01, 0, 0.01]"});
  // along a periodic x, a box that touches the face
  const Config c = scene_config(
      "[[wall]]\nname = \"b\"\ntype = \"box\"\npoint = [0.0005, 0.0, 0.0]\n"
      "size = [0.001, 0.001, 0.001]\n",
      {"liquid.enabled=false", "domain.periodic=\"x\"", "domain.lower=[0.0, -0.02, -0.02]",
       "domain.upper=[0.03, 0.02, 0.02]"});
  expect_has(input_error([&] {
               make_scene(c, {{0, {0.015, 0.01, 0.0}, {}, {}, r_p, 0.0}});
             }),
             {"box wall 'b'", "along the periodic axis x", "0 to 0.001 m"});
}
