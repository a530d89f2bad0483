// Walls whose geometry moves (walls/wall_motion.hpp: a prescribed translation):
//  * the motion's displacement and velocity by hand: at rest before its start, v tau + A sin(2 pi f
//    tau) while it moves, at rest where it got to after its end;
//  * a piston moving at constant speed v onto a bead that rests on a floor (no gravity): once
//    the start has died away the bead sits midway, each contact overlapped by v t / 2 and closing
//    at v / 2, so the piston feels the two springs in series and the dashpot,
//    F = k v t / 2 + gamma v / 2 (k, gamma of particle_wall);
//  * a wet bed on a shaken floor continues bitwise from a checkpoint and on two threads (the
//    motion is a pure function of the time; the list is built at fixed steps);
//  * a motion too fast for the skin, a moving mesh and an end before the start are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/messages.hpp"
#include "same_state.hpp"
#include "scene.hpp"
#include "wetdem/engine/wall_loads.hpp"
#include "wetdem/io/checkpoint.hpp"

using namespace wetdem;
using namespace wetdem::test;

TEST(WallMotion, DisplacementAndVelocityByHand) {
  WallMotion m;
  m.velocity = {0.0, -0.1, 0.0};
  m.start = 0.5;
  m.end = 1.5;
  EXPECT_TRUE(m.moves());
  EXPECT_EQ(norm(m.displacement(0.2)), 0.0);
  EXPECT_EQ(norm(m.velocity_at(0.2)), 0.0);
  EXPECT_NEAR(m.displacement(1.0).y, -0.05, 1e-15);
  EXPECT_EQ(m.velocity_at(1.0).y, -0.1);
  EXPECT_NEAR(m.displacement(2.0).y, -0.1, 1e-15);  // stopped where it got to
  EXPECT_EQ(norm(m.velocity_at(2.0)), 0.0);
  // an oscillation of 1 mm at 10 Hz: a quarter period after the start at +A, at rest there
  WallMotion s;
  s.amplitude = {1e-3, 0.0, 0.0};
  s.frequency = 10.0;
  s.start = 0.1;
  EXPECT_NEAR(s.displacement(0.125).x, 1e-3, 1e-15);
  EXPECT_NEAR(s.velocity_at(0.125).x, 0.0, 1e-15);
  EXPECT_NEAR(s.velocity_at(0.15).x, -2.0 * pi * 10.0 * 1e-3, 1e-12);  // half a period: -2 pi f A
  EXPECT_NEAR(s.top_speed(), 2.0 * pi * 10.0 * 1e-3, 1e-15);
  EXPECT_FALSE(WallMotion{}.moves());
}

TEST(MovingWalls, APistonPressingABeadOnAFloorFeelsTheSpringsInSeries) {
  const double v = 1e-3;  // the piston's speed [m/s]
  // the floor at y = 0, the piston touching the bead's top at t = 0 and moving down
  const std::string walls =
      plane_wall("floor", {0, 0, 0}, {0, 1, 0}, false) +
      fmt::format(
          "[[wall]]\nname = \"piston\"\ntype = \"plane\"\npoint = [0.0, {:.17g}, 0.0]\n"
          "normal = [0.0, -1.0, 0.0]\nmotion_velocity = [0.0, {:.17g}, 0.0]\n",
          2.0 * r_p, -v);
  const Config c = scene_config(walls, {"liquid.enabled=false"});
  System s = make_scene(c, {{0, {0.0, r_p, 0.0}, {}, {}, r_p, 0.0}});
  s.initialize();
  ASSERT_GT(s.model.wall_rebuild_every, 0u);
  const double k = s.model.particle_wall.stiffness, gamma = s.model.particle_wall.damping;
  s.advance_many(4000);  // t = 0.01 s: some 2000 contact times after the start
  const double t = s.time;
  const std::vector<WallLoad> loads = wall_loads(s);
  const double expected = k * v * t / 2.0 + gamma * v / 2.0;
  ASSERT_EQ(loads.size(), 2u);
  // the piston is pushed up (+y), the floor down, by the same force
  EXPECT_NEAR(loads[1].force().y, expected, 0.01 * expected);
  EXPECT_NEAR(-loads[0].force().y, expected, 0.01 * expected);
  // the bead midway between them, the piston where its motion took it
  EXPECT_NEAR(s.particles.position[0].y, r_p - v * t / 2.0, 0.01 * v * t / 2.0);
  EXPECT_DOUBLE_EQ(s.model.walls[1].point.y, 2.0 * r_p - v * t);
}

namespace {
// a wet bed on a floor that shakes sideways and up (0.2 mm at 40 Hz), in a box of planes
Config shaken_bed() {
  std::string walls = plane_wall("floor", {0, 0, 0}, {0, 1, 0}, true);
  walls +=
      "motion_amplitude = [0.0002, 0.0001, 0.0]\nmotion_frequency = 40.0\nmotion_start = 0.01\n";
  walls += plane_wall("left", {-0.01, 0, 0}, {1, 0, 0}, false);
  walls += plane_wall("right", {0.01, 0, 0}, {-1, 0, 0}, false);
  walls += plane_wall("back", {0, 0, -0.01}, {0, 0, 1}, false);
  walls += plane_wall("front", {0, 0, 0.01}, {0, 0, -1}, false);
  return scene_config(walls, {"simulation.gravity=[0.0, -9.81, 0.0]", "liquid.enabled=true"});
}
System shaken_start() {
  std::vector<Ball> balls;
  std::uint32_t id = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 5; ++j)
      for (int l = 0; l < 6; ++l)
        balls.push_back(
            {id++,
             {-0.0075 + 0.003 * i + 1e-5 * j, 0.0015 + 0.0026 * j, -0.0075 + 0.003 * l + 1e-5 * i},
             {},
             {},
             r_p,
             4e-10});
  System s = make_scene(shaken_bed(), balls);
  s.initialize();
  s.advance_many(8000);  // landed, bridged, shaken for 10 ms
  return s;
}
}  // namespace

TEST(MovingWalls, AShakenWetBedContinuesBitwiseFromACheckpointAndOnTwoThreads) {
  const System bed = shaken_start();
  std::size_t bridges = 0, wall_bridges = 0;
  for (const double vb : bed.pairs.bridge_volume) bridges += vb > 0.0;
  for (const auto& r : bed.wall_table.record) wall_bridges += r.bridge_volume > 0.0;
  ASSERT_GT(bridges, 50u) << "few bridges: a weak test";
  ASSERT_GT(wall_bridges, 5u) << "few bridges with the shaken floor: a weak test";
  ASSERT_GT(std::fabs(bed.model.walls[0].point.y), 0.0) << "the floor did not move";
  const std::string bytes = encode_checkpoint(bed, {});
  System resumed;
  resumed.model = bed.model;
  resumed.model.walls[0].point = resumed.model.walls[0].home;  // (restore puts it at t)
  CheckpointMeta meta;
  decode_checkpoint(bytes, "<shaken bed>", resumed, meta);
  resumed.restore();
  System straight = bed;
  {
    ThreadCount one(1);
    straight.advance_many(4000);
  }
  {
    ThreadCount two(2);
    resumed.advance_many(4000);
  }
  expect_identical(resumed, straight, "resumed on 2 threads vs straight on 1");
  EXPECT_EQ(resumed.model.walls[0].point.y, straight.model.walls[0].point.y);
}

TEST(MovingWalls, AMotionTooFastAMovingMeshAndAnEndBeforeTheStartAreRefused) {
  const std::string fast = plane_wall("piston", {0, 0.01, 0}, {0, -1, 0}, false) +
                           "motion_velocity = [0.0, -100.0, 0.0]\n";
  expect_has(input_error([&] {
               make_scene(scene_config(fast, {"liquid.enabled=false"}),
                          {{0, {0.0, 0.005, 0.0}, {}, {}, r_p, 0.0}});
             }),
             {"wall 'piston' moves up to 100 m/s", "neighbor.skin", "allowed: at most"});
  const std::string mesh =
      "[[wall]]\nname = \"blade\"\ntype = \"mesh\"\nfile = \"blade.stl\"\n"
      "motion_velocity = [0.1, 0.0, 0.0]\n";
  expect_has(input_error([&] { Config::from_string(mesh, "<mesh>"); }),
             {"wall 'blade' is a mesh", "does not move yet"});
  const std::string backwards = plane_wall("gate", {0, 0, 0}, {0, 1, 0}, false) +
                                "motion_velocity = [0.1, 0.0, 0.0]\nmotion_start = 2.0\n"
                                "motion_end = 1.0\n";
  expect_has(input_error([&] { Config::from_string(backwards, "<gate>"); }),
             {"wall 'gate'", "motion_end = 1", "not after motion_start = 2"});
}
