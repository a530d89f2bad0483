// Walls whose geometry moves (walls/wall_motion.hpp: a prescribed translation):
//  * the motion's displacement and velocity by hand: at rest before its start, v tau + A sin(2 pi f
//    tau) while it moves, at rest where it got to after its end;
//  * a piston moving at constant speed v onto a bead that rests on a floor (no gravity): once
//    the start has died away the bead sits midway, each contact overlapped by v t / 2 and closing
//    at v / 2, so the piston feels the two springs in series and the dashpot,
//    F = k v t / 2 + gamma v / 2 (k, gamma of particle_wall);
//  * a wet bed on a shaken floor continues bitwise from a checkpoint and on two threads (the
//    motion is a pure function of the time; the list is built at fixed steps);
//  * a motion too fast for the skin, an analytic wall that would turn and an end before the
//    start are refused.
// Meshes that move (the queries made in the mesh's own frame, Wall::posed):
//  * Rodrigues' rotation by hand;
//  * a meshed piston feels the analytic piston's springs in series, F = k v t / 2 + gamma v / 2;
//  * a paddle (a meshed plate through the z axis) turning about z: its gap to a bead is the
//    plane's through the axis at the angle phi(t), its contact normal that plane's normal, and
//    the bead it strikes leaves with the surface's velocity at the contact, Omega z x q;
//  * a turntable (a meshed floor turning about the vertical through its centre) starts a bead at
//    rest rolling at 2/7 of the floor's speed under it (the sphere on a moving belt: friction
//    mu m g until v = (2/7) u), as the analytic floor whose surface turns;
//  * a turning paddle in a wet bed continues bitwise from a checkpoint and on two threads, and
//    ParaView gets it where it is at each snapshot.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "../support/messages.hpp"
#include "../unit/mesh_shapes.hpp"
#include "same_state.hpp"
#include "scene.hpp"
#include "wetdem/engine/wall_loads.hpp"
#include "wetdem/io/checkpoint.hpp"
#include "wetdem/io/snapshot.hpp"
#include "wetdem/walls/motion_table.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {
// the four side walls of a 20 mm box about the y axis
std::string box_sides() {
  return plane_wall("left", {-0.01, 0, 0}, {1, 0, 0}, false) +
         plane_wall("right", {0.01, 0, 0}, {-1, 0, 0}, false) +
         plane_wall("back", {0, 0, -0.01}, {0, 0, 1}, false) +
         plane_wall("front", {0, 0, 0.01}, {0, 0, -1}, false);
}
// wet beads (400 nl films) on a 6 x 6 grid 3 mm apart in the box, `layers` layers 2.6 mm apart
// from 1.5 mm up, each bead a little off the grid (so the bed does not stand in columns)
std::vector<Ball> wet_grid(int layers) {
  std::vector<Ball> balls;
  std::uint32_t id = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < layers; ++j)
      for (int l = 0; l < 6; ++l)
        balls.push_back(
            {id++,
             {-0.0075 + 0.003 * i + 1e-5 * j, 0.0015 + 0.0026 * j, -0.0075 + 0.003 * l + 1e-5 * i},
             {},
             {},
             r_p,
             4e-10});
  return balls;
}
}  // namespace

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
  walls += box_sides();
  return scene_config(walls, {"simulation.gravity=[0.0, -9.81, 0.0]", "liquid.enabled=true"});
}
System shaken_start() {
  const std::vector<Ball> balls = wet_grid(5);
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
  const std::string turning_plane =
      plane_wall("gate", {0, 0, 0}, {0, 1, 0}, false) + "motion_angular_velocity = 1.0\n";
  expect_has(input_error([&] { Config::from_string(turning_plane, "<gate>"); }),
             {"wall 'gate' is a plane", "only a mesh's geometry turns", "angular_velocity"});
  const std::string backwards = plane_wall("gate", {0, 0, 0}, {0, 1, 0}, false) +
                                "motion_velocity = [0.1, 0.0, 0.0]\nmotion_start = 2.0\n"
                                "motion_end = 1.0\n";
  expect_has(input_error([&] { Config::from_string(backwards, "<gate>"); }),
             {"wall 'gate'", "motion_end = 1", "not after motion_start = 2"});
}

TEST(WallMotion, RodriguesRotationByHand) {
  // a quarter turn about z takes x to y; a third of a turn about (1, 1, 1) takes x to y to z
  const Rotation q = Rotation::about({0, 0, 1}, pi / 2);
  const Vec3 y = q.apply({1, 0, 0});
  EXPECT_NEAR(y.x, 0.0, 1e-15);
  EXPECT_NEAR(y.y, 1.0, 1e-15);
  const Rotation t = Rotation::about((1.0 / std::sqrt(3.0)) * Vec3{1, 1, 1}, 2.0 * pi / 3.0);
  const Vec3 a = t.apply({1, 0, 0}), b = t.apply({0, 1, 0});
  EXPECT_NEAR(a.y, 1.0, 1e-15);
  EXPECT_NEAR(b.z, 1.0, 1e-15);
  // the inverse turn undoes it
  const Vec3 v{0.3, -0.2, 0.7}, back = t.apply_inverse(t.apply(v));
  EXPECT_NEAR(norm(back - v), 0.0, 1e-15);
  // a turning motion: phi = Omega tau + Phi sin(2 pi f tau), its rate the derivative
  WallMotion m;
  m.angular_velocity = 2.0;
  m.angle_amplitude = 0.1;
  m.frequency = 5.0;
  m.start = 0.5;
  EXPECT_TRUE(m.turns());
  EXPECT_FALSE(m.translates());
  EXPECT_EQ(m.angle(0.4), 0.0);
  EXPECT_NEAR(m.angle(0.55), 2.0 * 0.05 + 0.1, 1e-15);  // a quarter period: sin = 1
  EXPECT_NEAR(m.angular_velocity_at(0.6), 2.0 + 2.0 * pi * 5.0 * 0.1 * -1.0, 1e-12);
  EXPECT_NEAR(m.top_speed(0.01), (2.0 + 2.0 * pi * 5.0 * 0.1) * 0.01, 1e-15);
}

namespace {
// a square plate of 2 half x 2 half in the plane through `centre` spanned by u and v, as an
// n x n mesh in an ASCII STL file
std::string plate_stl(const std::string& name, const Vec3& centre, const Vec3& u, const Vec3& v,
                      double half, int n) {
  return write_test_file(name + ".stl",
                         ascii_stl(name, rectangle(centre - half * u - half * v, (2.0 * half) * u,
                                                   (2.0 * half) * v, n)));
}
std::string mesh_wall(const std::string& name, const std::string& file, const std::string& more) {
  return fmt::format("[[wall]]\nname = \"{}\"\ntype = \"mesh\"\nfile = \"{}\"\n{}", name, file,
                     more);
}
}  // namespace

TEST(MovingMeshes, AMeshedPistonFeelsTheSpringsInSeries) {
  const double v = 1e-3;
  const std::string piston = plate_stl("piston", {0, 2.0 * r_p, 0}, {1, 0, 0}, {0, 0, 1}, 4e-3, 2);
  const std::string walls =
      plane_wall("floor", {0, 0, 0}, {0, 1, 0}, false) +
      mesh_wall("piston", piston, fmt::format("motion_velocity = [0.0, {:.17g}, 0.0]\n", -v));
  const Config c = scene_config(walls, {"liquid.enabled=false"});
  System s = make_scene(c, {{0, {0.3e-3, r_p, -0.2e-3}, {}, {}, r_p, 0.0}});
  s.initialize();
  ASSERT_TRUE(s.model.walls[1].posed);
  ASSERT_GT(s.model.wall_rebuild_every, 0u);
  const double k = s.model.particle_wall.stiffness, gamma = s.model.particle_wall.damping;
  s.advance_many(4000);
  const double t = s.time;
  const std::vector<WallLoad> loads = wall_loads(s);
  const double expected = k * v * t / 2.0 + gamma * v / 2.0;
  ASSERT_EQ(loads.size(), 2u);
  EXPECT_NEAR(loads[1].force().y, expected, 0.01 * expected);
  EXPECT_NEAR(-loads[0].force().y, expected, 0.01 * expected);
  EXPECT_NEAR(s.particles.position[0].y, r_p - v * t / 2.0, 0.01 * v * t / 2.0);
  EXPECT_DOUBLE_EQ(s.model.walls[1].point.y, -v * t);  // (its pivot: translate, the origin)
}

TEST(MovingMeshes, ATurningPaddleIsWhereItsAngleSaysAndStrikesWithItsSurfaceVelocity) {
  // the plate x in [0, 8 mm], y = 0 (facing +y), z in [-4, 4] mm, turning about z through the
  // origin at Omega from t = 0: at phi its plane is the one through the axis with normal
  // n = (-sin phi, cos phi, 0). A bead at rest at (rho cos a, rho sin a, 0), a = 0.6 rad.
  const double omega = 2.0, rho = 5e-3, a = 0.6;
  const std::string paddle = plate_stl("paddle", {4e-3, 0, 0}, {1, 0, 0}, {0, 0, -1}, 4e-3, 4);
  const std::string walls =
      mesh_wall("paddle", paddle, fmt::format("motion_angular_velocity = {:.17g}\n", omega));
  const Config c = scene_config(walls, {"liquid.enabled=false"});
  const Vec3 x0{rho * std::cos(a), rho * std::sin(a), 0.0};
  System s = make_scene(c, {{0, x0, {}, {}, r_p, 0.0}});
  s.initialize();
  const Wall& w = s.model.walls[0];
  ASSERT_TRUE(w.posed);
  // as the bead waits: a probe 0.5 mm off the plate, 6 mm out along it at phi = Omega t, has the
  // gap 0.5 mm - r and the normal n; the mesh in ParaView has its corner (8, 0, 4) mm there
  for (int k = 0; k < 4; ++k) {
    s.advance_many(5000);
    const double phi = omega * s.time, h = 0.5e-3;
    const Vec3 n{-std::sin(phi), std::cos(phi), 0.0}, along{std::cos(phi), std::sin(phi), 0.0};
    double gap;
    Vec3 normal;
    w.gap(6e-3 * along + h * n, r_p, gap, normal);
    EXPECT_NEAR(gap, h - r_p, 1e-12) << "t = " << s.time;
    EXPECT_NEAR(norm(normal - n), 0.0, 1e-12) << "t = " << s.time;
    const VtuMesh shown = wall_mesh(w);
    bool found = false;
    for (const Vec3& p : shown.points)
      found = found || norm(p - (8e-3 * along + Vec3{0.0, 0.0, 4e-3})) < 1e-12;
    EXPECT_TRUE(found) << "t = " << s.time;
    EXPECT_EQ(norm(s.particles.velocity[0]), 0.0) << "struck early";
  }
  // it strikes the bead (no gravity, no friction on a head-on push): the bead leaves along the
  // paddle's normal at (1 + e) times the surface's speed there, Omega rho_c, e = 0.9 for the
  // contact's short time against the slow paddle; its speed is bounded by that
  const double strike_angle = a - std::asin(r_p / rho);  // the paddle's angle at first touch
  while (s.time < strike_angle / omega + 0.05) s.advance_many(1000);
  const Vec3 v = s.particles.velocity[0];
  // the contact point sat at about rho cos(a - phi_strike) from the axis
  const double rho_c = std::sqrt(rho * rho - r_p * r_p);
  EXPECT_NEAR(norm(v), 1.9 * omega * rho_c, 0.02 * 1.9 * omega * rho_c);
}

TEST(MovingMeshes, ATurntableStartsABeadRollingAtTwoSeventhsOfItsSpeed) {
  // a meshed floor (y = 0, 16 mm square, 128 triangles) turning about the vertical through the
  // origin at Omega; a bead resting at rho from the axis, at rest. Under it the floor moves at
  // u = Omega y x (rho x) = -Omega rho z; friction mu_d m g acts until the bead rolls, at
  // v = (2/7) u (m dv = F dt, (2/5) m r^2 dw = F r dt), after t* = 2 u / (7 mu g) = 0.5 ms
  const double omega = 1.0, rho = 5e-3, g = 9.81;
  const std::string floor = plate_stl("turntable", {0, 0, 0}, {1, 0, 0}, {0, 0, -1}, 8e-3, 8);
  auto run = [&](const std::string& walls) {
    System s = make_scene(
        scene_config(walls, {"liquid.enabled=false", "simulation.gravity=[0.0, -9.81, 0.0]"}),
        {{0, {rho, r_p, 0.0}, {}, {}, r_p, 0.0}});
    s.advance_many(2000);  // 5 ms: settled on the floor at rest (the floor still)
    return s;
  };
  const std::string turning = fmt::format(
      "motion_axis = [0.0, 1.0, 0.0]\nmotion_angular_velocity = {:.17g}\nmotion_start = 0.005\n",
      omega);
  System mesh = run(mesh_wall("floor", floor, turning));
  System plane = run(plane_wall("floor", {0, 0, 0}, {0, 1, 0}, false));
  ASSERT_TRUE(mesh.model.walls[0].posed);
  // the analytic floor's surface turns from the same time (the plane itself is unchanged)
  plane.model.walls[0].angular_velocity = {0.0, omega, 0.0};
  EXPECT_NEAR(norm(mesh.particles.velocity[0]), 0.0, 1e-6);
  const double mu = mesh.model.particle_wall.friction_dynamic;
  const double t_star = 2.0 * omega * rho / (7.0 * mu * g);
  ASSERT_LT(t_star, 1e-3);
  mesh.advance_many(1200);  // 3 ms
  plane.advance_many(1200);
  const Vec3 vm = mesh.particles.velocity[0], vp = plane.particles.velocity[0];
  const double rolling = 2.0 / 7.0 * omega * rho;
  EXPECT_NEAR(-vm.z, rolling, 0.01 * rolling);
  EXPECT_NEAR(-vp.z, rolling, 0.01 * rolling);
  EXPECT_NEAR(norm(vm - vp), 0.0, 1e-3 * rolling) << "the turning mesh against the turning plane";
}

namespace {
// a wet bed in a box of planes, stirred by a vertical paddle (the plane z = 0 over
// |x| < 5.75 mm, 0.5 < y < 12 mm) turning about the vertical axis at 20 rad/s from 80 ms on
Config stirred_bed() {
  const std::string paddle =
      plate_stl("stirrer", {0, 6.25e-3, 0}, {1, 0, 0}, {0, 1, 0}, 5.75e-3, 4);
  std::string walls = plane_wall("floor", {0, 0, 0}, {0, 1, 0}, true);
  walls += box_sides();
  walls += mesh_wall("paddle", paddle,
                     "scale = 1.0\npoint = [0.0, 0.0, 0.0]\nmotion_axis = [0.0, 1.0, 0.0]\n"
                     "motion_angular_velocity = 20.0\nmotion_start = 0.08\nbridges = true\n");
  return scene_config(walls, {"simulation.gravity=[0.0, -9.81, 0.0]", "liquid.enabled=true"});
}
System stirred_start() {
  const std::vector<Ball> balls = wet_grid(4);
  System s = make_scene(stirred_bed(), balls);
  s.initialize();
  s.advance_many(40000);  // landed and bridged by 80 ms, stirred for 20 ms
  return s;
}
}  // namespace

TEST(MovingMeshes, AStirredWetBedContinuesBitwiseFromACheckpointAndOnTwoThreads) {
  const System bed = stirred_start();
  ASSERT_GT(std::fabs(bed.model.walls[5].turn.r[0].z), 0.1) << "the paddle did not turn";
  const std::string bytes = encode_checkpoint(bed, {});
  System resumed;
  resumed.model = bed.model;  // (restore puts the paddle where it is at the checkpoint's time)
  resumed.model.walls[5].turn = {};
  CheckpointMeta meta;
  decode_checkpoint(bytes, "<stirred bed>", resumed, meta);
  resumed.restore();
  System straight = bed;
  std::size_t touching = 0, mesh_bridges = 0;  // (summed over the blocks of 100 steps)
  {
    ThreadCount one(1);
    for (int block = 0; block < 40; ++block) {
      straight.advance_many(100);
      for (std::size_t k = 0; k < straight.wall_table.size(); ++k) {
        if (straight.wall_table.wall[k] != 5) continue;
        touching += straight.wall_table.gap[k] < 0.0;
        mesh_bridges += straight.wall_table.record[k].bridge_volume > 0.0;
      }
    }
  }
  EXPECT_GT(touching, 5u) << "the paddle touches few beads: a weak test";
  EXPECT_GT(mesh_bridges, 5u) << "few bridges with the paddle: a weak test";
  {
    ThreadCount two(2);
    resumed.advance_many(4000);
  }
  EXPECT_EQ(straight.mesh_slot_overflows, 0u);
  expect_identical(resumed, straight, "resumed on 2 threads vs straight on 1");
}

TEST(MovingMeshes, TurnsThatCannotBeAreRefused) {
  const std::string blade =
      "[[wall]]\nname = \"blade\"\ntype = \"mesh\"\nfile = \"blade.stl\"\n"
      "motion_angular_velocity = 1.0\nangular_velocity = [0.0, 0.0, 1.0]\n";
  expect_has(input_error([&] { Config::from_string(blade, "<blade>"); }),
             {"wall 'blade' turns", "has an angular_velocity"});
  const std::string drum =
      "[[wall]]\nname = \"shell\"\ntype = \"mesh\"\nfile = \"d.stl\"\n"
      "turns_with_drum = true\nmotion_angular_velocity = 1.0\n";
  expect_has(input_error([&] { Config::from_string(drum, "<drum>"); }),
             {"wall 'shell' turns with the drum", "allowed: one of them"});
  const std::string paddle = plate_stl("fast_paddle", {4e-3, 0, 0}, {1, 0, 0}, {0, 0, -1}, 4e-3, 1);
  const std::string fast = mesh_wall("paddle", paddle, "motion_angular_velocity = 20000.0\n");
  expect_has(input_error([&] {
               make_scene(scene_config(fast, {"liquid.enabled=false"}),
                          {{0, {0.0, 0.005, 0.0}, {}, {}, r_p, 0.0}});
             }),
             {"wall 'paddle' moves up to 160 m/s", "neighbor.skin"});
  const std::string no_drum = mesh_wall("shell", paddle, "turns_with_drum = true\n");
  expect_has(input_error([&] {
               make_scene(scene_config(no_drum, {"liquid.enabled=false"}),
                          {{0, {0.0, 0.005, 0.0}, {}, {}, r_p, 0.0}});
             }),
             {"wall 'shell' has turns_with_drum = true", "no drum"});
}

namespace {
// a plane facing down at height y whose servo presses down (-y) to f_set at most u_max
std::string servo_lid(const std::string& name, double y, double f_set, double u_max) {
  return fmt::format(
      "[[wall]]\nname = \"{}\"\ntype = \"plane\"\npoint = [0.0, {:.17g}, 0.0]\n"
      "normal = [0.0, -1.0, 0.0]\nservo_force = {:.17g}\n"
      "servo_axis = [0.0, -1.0, 0.0]\nservo_max_speed = {:.17g}\n",
      name, y, f_set, u_max);
}
}  // namespace

TEST(ServoWalls, AServoPistonHoldsItsForceOnABeadAndTheOverlapsAreItsSprings) {
  // the floor at y = 0, a piston touching the bead's top, its servo pressing down to F_set
  // (no gravity): at rest each contact carries F_set, overlapped by F_set / k, so the piston
  // stands at 2 r - 2 F_set / k
  const double f_set = 0.01;
  const std::string walls = plane_wall("floor", {0, 0, 0}, {0, 1, 0}, false) +
                            servo_lid("piston", 2.0 * r_p, f_set, 0.001);
  System s = make_scene(scene_config(walls, {"liquid.enabled=false"}),
                        {{0, {0.0, r_p, 0.0}, {}, {}, r_p, 0.0}});
  ASSERT_EQ(s.servo_states.size(), 1u);
  ASSERT_GT(s.model.wall_rebuild_every, 0u);
  const double k = s.model.particle_wall.stiffness;
  s.advance_many(20000);  // 50 ms: some 100 time constants of the servo
  const std::vector<WallLoad> loads = wall_loads(s);
  EXPECT_NEAR(loads[1].force().y, f_set, 0.01 * f_set) << "the piston's load";
  EXPECT_NEAR(-loads[0].force().y, f_set, 0.01 * f_set) << "the floor's load";
  EXPECT_NEAR(s.servo_states[0].load, f_set, 0.01 * f_set);
  const double overlap = f_set / k;
  EXPECT_NEAR(2.0 * r_p - s.model.walls[1].point.y, 2.0 * overlap, 0.01 * 2.0 * overlap);
  EXPECT_NEAR(s.servo_states[0].speed, 0.0, 1e-9);
}

TEST(ServoWalls, AServoLidOnAWetColumnHoldsItsForceAndTheFloorCarriesItAndTheWeight) {
  // five wet beads stacked on the floor under a servo lid pressing with F_set = 0.01 N (about
  // 50 bead weights), gravity along -y: at rest the lid carries F_set and the floor
  // F_set + 5 m g (the bridges are internal forces of the column)
  const double f_set = 0.01;
  const std::string walls = plane_wall("floor", {0, 0, 0}, {0, 1, 0}, true) +
                            servo_lid("lid", 10.0 * r_p + 2e-5, f_set, 0.01);
  std::vector<Ball> column;
  for (std::uint32_t k = 0; k < 5; ++k)
    column.push_back({k, {0.0, (2.0 * k + 1.0) * r_p, 0.0}, {}, {}, r_p, 4e-11});
  System s = make_scene(
      scene_config(walls, {"simulation.gravity=[0.0, -9.81, 0.0]", "liquid.enabled=true"}), column);
  s.advance_many(40000);  // 0.1 s
  std::size_t bridges = 0;
  for (const double vb : s.pairs.bridge_volume) bridges += vb > 0.0;
  ASSERT_GE(bridges, 3u) << "few bridges in the column: a weak test";
  const double weight = 5.0 / s.particles.inv_mass[0] * 9.81;
  double lowest = 1e9, highest = 0.0, floor_low = 1e9, floor_high = 0.0;
  for (int block = 0; block < 20; ++block) {
    s.advance_many(100);
    const std::vector<WallLoad> loads = wall_loads(s);
    lowest = std::min(lowest, loads[1].force().y);
    highest = std::max(highest, loads[1].force().y);
    floor_low = std::min(floor_low, -loads[0].force().y);
    floor_high = std::max(floor_high, -loads[0].force().y);
  }
  EXPECT_NEAR(lowest, f_set, 0.01 * f_set);
  EXPECT_NEAR(highest, f_set, 0.01 * f_set);
  EXPECT_NEAR(floor_low, f_set + weight, 0.01 * (f_set + weight));
  EXPECT_NEAR(floor_high, f_set + weight, 0.01 * (f_set + weight));
}

namespace {
// a wet bed in a box of planes under a servo lid that presses it down with 1 N
Config pressed_bed() {
  std::string walls = plane_wall("floor", {0, 0, 0}, {0, 1, 0}, true);
  walls += box_sides();
  walls += plane_wall("lid", {0, 0.0085, 0}, {0, -1, 0}, false) +
           "servo_force = 1.0\nservo_axis = [0.0, -1.0, 0.0]\nservo_max_speed = 0.05\n";
  return scene_config(walls, {"simulation.gravity=[0.0, -9.81, 0.0]", "liquid.enabled=true"});
}
}  // namespace

TEST(ServoWalls, APressedWetBedContinuesBitwiseFromACheckpointOnTwoThreads) {
  const std::vector<Ball> balls = wet_grid(3);
  System bed = make_scene(pressed_bed(), balls);
  bed.advance_many(30000);  // 75 ms: the lid came down onto the bed
  const std::string bytes = encode_checkpoint(bed, {});
  std::uint32_t version;
  std::memcpy(&version, bytes.data() + 8, 4);
  EXPECT_EQ(version, 9u);
  System straight = bed;
  double most = 0.0;  // the lid's largest load over the compared steps
  {
    ThreadCount one(1);
    for (int block = 0; block < 40; ++block) {
      straight.advance_many(100);
      most = std::max(most, straight.servo_states[0].load);
    }
  }
  EXPECT_GT(most, 0.01) << "the lid pressed little on the bed: a weak test";
  System resumed;
  resumed.model = bed.model;
  CheckpointMeta meta;
  decode_checkpoint(bytes, "<pressed bed>", resumed, meta);
  resumed.restore();
  {
    ThreadCount two(2);
    resumed.advance_many(4000);
  }
  expect_identical(resumed, straight, "resumed on 2 threads vs straight on 1");
  EXPECT_EQ(resumed.servo_states[0].displacement, straight.servo_states[0].displacement);
  EXPECT_EQ(resumed.model.walls[5].point.y, straight.model.walls[5].point.y);
}

TEST(ServoWalls, AServoWithoutATopSpeedOrWithAMotionIsRefused) {
  const std::string slow =
      plane_wall("lid", {0, 0.01, 0}, {0, -1, 0}, false) + "servo_force = 1.0\n";
  expect_has(input_error([&] { Config::from_string(slow, "<lid>"); }),
             {"wall 'lid' has servo_force = 1 N", "servo_max_speed", "allowed"});
  const std::string both = plane_wall("lid", {0, 0.01, 0}, {0, -1, 0}, false) +
                           "servo_force = 1.0\nservo_max_speed = 0.1\n"
                           "motion_velocity = [0.0, -0.1, 0.0]\n";
  expect_has(input_error([&] { Config::from_string(both, "<lid>"); }),
             {"wall 'lid' is a servo wall", "allowed: one of them"});
}

TEST(MotionTables, InterpolateBetweenTheirRowsAndHoldOutside) {
  const std::string file = write_test_file(
      "stroke.csv",
      "# a stroke: 1 mm along x in 1 s, then 2 mm along y and a quarter turn in the next\n"
      "time,x,y,z,angle\n0,0,0,0,0\n1.0,0.001,0,0,0\n2.0, 0.001, 0.002, 0, 90\n");
  const MotionTable t = read_motion_table(file);
  ASSERT_EQ(t.time.size(), 3u);
  EXPECT_NEAR(t.displacement_at(0.5).x, 0.0005, 1e-18);
  EXPECT_NEAR(t.velocity_at(0.5).x, 0.001, 1e-15);
  EXPECT_NEAR(t.displacement_at(1.5).y, 0.001, 1e-18);
  EXPECT_NEAR(t.velocity_at(1.5).y, 0.002, 1e-15);
  EXPECT_EQ(t.velocity_at(1.5).x, 0.0);
  EXPECT_NEAR(t.angle_at(1.5), pi / 4, 1e-15);
  EXPECT_NEAR(t.angular_velocity_at(1.5), pi / 2, 1e-15);
  // held at the last row after the table, at rest
  EXPECT_EQ(t.displacement_at(3.0).y, 0.002);
  EXPECT_EQ(norm(t.velocity_at(3.0)), 0.0);
  EXPECT_EQ(t.angular_velocity_at(3.0), 0.0);
  EXPECT_TRUE(t.turns());
  EXPECT_NEAR(t.top_speed(), 0.002, 1e-15);
  EXPECT_NEAR(t.top_rate(), pi / 2, 1e-15);
}

TEST(MotionTables, APistonFromATableFeelsTheSpringsInSeries) {
  // the piston of MovingWalls.APistonPressingABeadOnAFloorFeelsTheSpringsInSeries, its stroke
  // a table: down at 1 mm/s from t = 0 to 20 ms
  const double v = 1e-3;
  const std::string table = write_test_file(
      "piston.csv", fmt::format("time,x,y,z\n0,0,0,0\n0.02,0,{:.17g},0\n", -v * 0.02));
  const std::string walls =
      plane_wall("floor", {0, 0, 0}, {0, 1, 0}, false) +
      fmt::format(
          "[[wall]]\nname = \"piston\"\ntype = \"plane\"\npoint = [0.0, {:.17g}, 0.0]\n"
          "normal = [0.0, -1.0, 0.0]\nmotion_table = \"{}\"\n",
          2.0 * r_p, table);
  System s = make_scene(scene_config(walls, {"liquid.enabled=false"}),
                        {{0, {0.0, r_p, 0.0}, {}, {}, r_p, 0.0}});
  ASSERT_GT(s.model.wall_rebuild_every, 0u);
  const double k = s.model.particle_wall.stiffness, gamma = s.model.particle_wall.damping;
  s.advance_many(4000);
  const double t = s.time;
  const std::vector<WallLoad> loads = wall_loads(s);
  const double expected = k * v * t / 2.0 + gamma * v / 2.0;
  EXPECT_NEAR(loads[1].force().y, expected, 0.01 * expected);
  EXPECT_NEAR(s.model.walls[1].point.y, 2.0 * r_p - v * t, 1e-15);
}

TEST(MotionTables, BadTablesAreRefusedNamingTheLineAndTheValue) {
  auto refused = [](const std::string& name, const std::string& text) {
    const std::string file = write_test_file(name, text);
    return input_error([&] { read_motion_table(file); });
  };
  expect_has(refused("header.csv", "t,x,y,z\n0,0,0,0\n1,0,0,0\n"),
             {"header.csv' line 1", "the header is \"t,x,y,z\"", "allowed: time,x,y,z"});
  expect_has(refused("width.csv", "time,x,y,z\n0,0,0,0\n1,0,0\n"),
             {"width.csv' line 3", "3 fields, the header has 4"});
  expect_has(refused("word.csv", "time,x,y,z\n0,0,0,0\n1,0,one,0\n"),
             {"word.csv' line 3", "field 3 is \"one\"", "a finite number"});
  expect_has(refused("back.csv", "time,x,y,z\n0,0,0,0\n1,0,0,0\n0.5,0,0,0\n"),
             {"back.csv' line 4", "time 0.5 s is not after", "strictly increasing"});
  expect_has(refused("short.csv", "time,x,y,z\n0,0,0,0\n"), {"has 1 rows", "at least two"});
  expect_has(input_error([&] { read_motion_table("/nonexistent/stroke.csv"); }),
             {"'/nonexistent/stroke.csv' cannot be read"});
  // an angle column that turns a plane
  const std::string turning =
      write_test_file("turning.csv", "time,x,y,z,angle\n0,0,0,0,0\n1,0,0,0,10\n");
  const std::string gate = plane_wall("gate", {0, 0.01, 0}, {0, -1, 0}, false) +
                           fmt::format("motion_table = \"{}\"\n", turning);
  expect_has(input_error([&] {
               make_scene(scene_config(gate, {"liquid.enabled=false"}),
                          {{0, {0.0, 0.005, 0.0}, {}, {}, r_p, 0.0}});
             }),
             {"wall 'gate' is a plane", "turns it", "only a mesh's geometry turns"});
}
