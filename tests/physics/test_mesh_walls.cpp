// Triangle-mesh walls in the engine (issue 39; walls/mesh_wall.hpp, the slots of
// contact/contact_table.hpp). Every expected value comes from a closed form or from the same
// scene with the analytic wall the mesh describes, never from the mesh code:
//  * a sphere dropped on a meshed plane (two triangles, and 512 of them, over a face, a shared
//    edge and a shared vertex) rebounds as from the plane wall: the restitution within 1 % of the
//    plane's (and of e = 0.9), the largest normal force within 1 %, one contact;
//  * sliding with friction decelerates as on the plane (mu g, then rolls at 5/7 v0), within 1 %;
//    a tangential spring keeps its history as the contact point crosses edges and a vertex (the
//    friction force as on the plane, within 1 % of its largest value);
//  * a sphere rolling over a shared edge and a shared vertex of a flat mesh has one contact, its
//    normal force within 1 % of its weight at every step;
//  * pressed into a 90-degree inner edge, two contacts and the force of two planes; over a flat
//    shared edge one; over a convex edge one, along the line from the edge;
//  * inside a meshed cylinder (360 facets) a bead rebounds from a facet as from the analytic
//    cylinder, and slides and rolls along its bottom as in it, within 1 %;
//  * a wet bead against a meshed plane forms the plane wall's bridge (V_b, F_max, S_c), feels its
//    force at every separation and ruptures at the same distance, the liquid kept;
//  * a malformed STL is refused naming the triangle (and its line), a truncated binary one with
//    its byte count; repairs and dropped triangles are setup warnings;
//  * a wet bed poured into a meshed box gives the same bits on every vector target as on the
//    portable kernels, on one thread and on two, and continues bitwise from a checkpoint; the
//    mesh's loads are in walls.csv (wall_loads) and its triangles in meshes.pvd.
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <tuple>

#include "../support/messages.hpp"
#include "../unit/mesh_shapes.hpp"
#include "same_state.hpp"
#include "scene.hpp"
#include "wetdem/core/simd.hpp"
#include "wetdem/engine/wall_loads.hpp"
#include "wetdem/io/checkpoint.hpp"
#include "wetdem/io/snapshot.hpp"
#include "wetdem/walls/mesh_wall.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

namespace fs = std::filesystem;

// The plane y = 0 over x, z in [-half, half], facing +y, as an n x n mesh: its cells' corners
// lie at x, z = -half + k 2 half / n (with n even, one at the origin).
std::vector<Corners> floor_mesh(double half, int n) {
  return rectangle({-half, 0.0, half}, {2.0 * half, 0.0, 0.0}, {0.0, 0.0, -2.0 * half}, n);
}

std::string mesh_wall(const std::string& name, const std::string& file, bool bridges = false,
                      const std::string& more = "") {
  return fmt::format(
      "[[wall]]\nname = \"{}\"\ntype = \"mesh\"\nfile = \"{}\"\nbridges = {}\n"
      "bridge_force_factor = 0.25\n{}",
      name, file, bridges ? "true" : "false", more);
}

std::string floor_stl(const std::string& name, double half, int n) {
  return write_test_file(name + ".stl", ascii_stl(name, floor_mesh(half, n)));
}

const std::string plane_floor = plane_wall("floor", {0, 0, 0}, {0, 1, 0}, false);

struct Touch {
  int contacts = 0;
  double normal_force = 0.0;  // summed over the touching entries [N]
  Vec3 tangential_force;
};
Touch touching(const System& s) {
  Touch t;
  for (std::size_t k = 0; k < s.wall_table.size(); ++k) {
    if (!(s.wall_table.gap[k] < 0.0)) continue;
    ++t.contacts;
    t.normal_force += s.wall_table.normal_force[k];
    t.tangential_force += s.wall_table.tangential_force[k];
  }
  return t;
}

// the particle-wall stiffness k of the scene's walls (the linear law at the reference pair)
double wall_stiffness() {
  static const double k = [] {
    System s = make_scene(scene_config(plane_floor, {"liquid.enabled=false"}),
                          {{0, {0.0, 0.01, 0.0}, {}, {}, r_p, 0.0}});
    return s.model.particle_wall.stiffness;
  }();
  return k;
}

double mass() {
  return rho_p * 4.0 / 3.0 * pi * r_p * r_p * r_p;
}

// A bead falling onto the wall at 0.5 m/s (no gravity), from 0.05 mm above it, at (x, z), with
// a time step a tenth of the default (60 steps in contact): its restitution, the steps in
// contact, the largest normal force and the most contacts at once.
struct Drop {
  double restitution = 0.0;
  int steps = 0;
  double max_force = 0.0;
  int max_contacts = 0;
};
Drop drop(const std::string& walls, double x, double z) {
  System s =
      make_scene(scene_config(walls, {"liquid.enabled=false", "simulation.time_step=2.5e-7"}),
                 {{0, {x, r_p + 5e-5, z}, {0.0, -0.5, 0.0}, {}, r_p, 0.0}});
  Drop d;
  bool started = false;
  for (int step = 0; step < 20000; ++step) {
    s.advance();
    const Touch t = touching(s);
    if (t.contacts > 0) {
      started = true;
      ++d.steps;
      d.max_force = std::max(d.max_force, t.normal_force);
      d.max_contacts = std::max(d.max_contacts, t.contacts);
    } else if (started) {
      break;
    }
  }
  d.restitution = s.particles.velocity[0].y / 0.5;
  EXPECT_NEAR(s.particles.velocity[0].x, 0.0, 1e-12);
  return d;
}

}  // namespace

TEST(MeshWall, ADroppedBeadReboundsAsFromThePlaneWall) {
  const std::string coarse = floor_stl("two_triangles", 8e-3, 1);
  const std::string fine = floor_stl("fine_floor", 8e-3, 16);  // 512 triangles, 1 mm cells
  const Drop plane = drop(plane_floor, 0.3e-3, -0.2e-3);
  EXPECT_NEAR(plane.restitution, 0.9, 0.009);  // (thesis Eq. 10's e, the analytic wall)
  EXPECT_EQ(plane.max_contacts, 1);
  struct Place {
    const std::string* file;
    double x, z;
    const char* what;
  };
  // the two triangles' shared edge is their diagonal from (-8, 8) to (8, -8) mm (x = -z)
  for (const Place& at : {Place{&coarse, 0.3e-3, -1.7e-3, "two triangles, over a face"},
                          Place{&coarse, 0.4e-3, -0.4e-3, "two triangles, over the shared edge"},
                          Place{&fine, 0.3e-3, -0.2e-3, "fine mesh, over a face"},
                          Place{&fine, 0.5e-3, 0.0, "fine mesh, over a shared edge"},
                          Place{&fine, 0.0, 0.0, "fine mesh, over a vertex of six triangles"}}) {
    const Drop mesh = drop(mesh_wall("floor", *at.file), at.x, at.z);
    EXPECT_NEAR(mesh.restitution, plane.restitution, 0.01 * plane.restitution) << at.what;
    EXPECT_NEAR(mesh.max_force, plane.max_force, 0.01 * plane.max_force) << at.what;
    EXPECT_EQ(mesh.steps, plane.steps) << at.what;
    EXPECT_EQ(mesh.max_contacts, 1) << at.what << ": a double force";
  }
}

TEST(MeshWall, SlidingWithFrictionDeceleratesAsOnThePlaneWall) {
  // a bead resting (overlap m g / k) with v0 = 0.2 m/s and no spin: it slides, decelerated by
  // mu g, until it rolls at 5/7 v0, at t* = 2 v0 / (7 mu g); on the fine mesh it crosses some 40
  // edges and vertices
  const double v0 = 0.2, mu = 0.3, g = 9.81;
  const double overlap = mass() * g / wall_stiffness();
  const std::string fine = floor_stl("slide_floor", 8e-3, 16);
  auto run = [&](const std::string& walls) {
    System s = make_scene(
        scene_config(walls, {"liquid.enabled=false", "simulation.gravity=[0.0, -9.81, 0.0]"}),
        {{0, {-5e-3, r_p - overlap, 0.37e-3}, {v0, 0.0, 0.0}, {}, r_p, 0.0}});
    EXPECT_DOUBLE_EQ(s.model.particle_wall.friction_dynamic, mu);
    std::vector<Vec3> v, w;
    for (int step = 0; step < 12000; ++step) {  // 30 ms, t* = 19.4 ms
      s.advance();
      if (step % 100 == 99) {
        v.push_back(s.particles.velocity[0]);
        w.push_back(s.particles.angular_velocity[0]);
      }
    }
    return std::make_pair(v, w);
  };
  const auto [vp, wp] = run(plane_floor);
  const auto [vm, wm] = run(mesh_wall("floor", fine));
  const double t_star = 2.0 * v0 / (7.0 * mu * g);
  // the plane against the closed forms: at 10 ms (sliding), and rolling at the end
  EXPECT_NEAR(vp[39].x, v0 - mu * g * 0.01, 0.01 * v0);
  EXPECT_NEAR(vp.back().x, 5.0 / 7.0 * v0, 0.01 * v0);
  EXPECT_GT(0.03, t_star);
  ASSERT_EQ(vm.size(), vp.size());
  for (std::size_t k = 0; k < vp.size(); ++k) {
    EXPECT_NEAR(vm[k].x, vp[k].x, 0.01 * v0) << "at " << (k + 1) * 100 << " steps";
    EXPECT_NEAR(wm[k].z, wp[k].z, 0.01 * v0 / r_p) << "at " << (k + 1) * 100 << " steps";
  }
}

TEST(MeshWall, AFrictionSpringKeepsItsHistoryOnTheNextTriangle) {
  // held down by a thousand times gravity (resting at the overlap m g / k), sliding at 5 cm/s
  // with mu = 10 (it never slips): the tangential spring grows, swings the bead's slip back and
  // forth (a few hundred steps, damped) while it starts to roll, and carries it across a shared
  // edge and a vertex of the fine mesh, 4 um ahead. Were the history lost on the next triangle,
  // the friction force would drop to its damping term there.
  const std::string fine = floor_stl("spring_floor", 8e-3, 16);
  const double overlap = mass() * 9810.0 / wall_stiffness();
  auto run = [&](const std::string& walls, double x, double z) {
    System s = make_scene(
        scene_config(walls, {"liquid.enabled=false", "particle_wall.friction_static=10.0",
                             "particle_wall.friction_dynamic=10.0",
                             "simulation.gravity=[0.0, -9810.0, 0.0]"}),
        {{0, {x, r_p - overlap, z}, {0.05, 0.0, 0.0}, {}, r_p, 0.0}});
    std::vector<double> f;
    for (int step = 0; step < 2000; ++step) {
      s.advance();
      const Touch t = touching(s);
      EXPECT_EQ(t.contacts, 1);
      f.push_back(t.tangential_force.x);
    }
    return f;
  };
  for (const auto& [x, z, what] :
       {std::tuple{-4e-6, 0.3e-3, "across an edge"}, std::tuple{-4e-6, 0.0, "over a vertex"}}) {
    const std::vector<double> plane = run(plane_floor, x, z),
                              mesh = run(mesh_wall("f", fine), x, z);
    double largest = 0.0;
    for (const double f : plane) largest = std::max(largest, std::fabs(f));
    EXPECT_GT(largest, 1e-3) << what;
    for (std::size_t k = 0; k < plane.size(); ++k)
      ASSERT_NEAR(mesh[k], plane[k], 0.01 * largest) << what << ", step " << k;
  }
}

TEST(MeshWall, RollingOverSharedEdgesAndVerticesKeepsTheNormalForceAtTheWeight) {
  // rolling without slip (w = v / r) at 0.1 m/s on the fine mesh, resting at the overlap m g / k:
  // along a line of edges through vertices (z = 0), and across cells (z = 0.3 mm)
  const double g = 9.81, weight = mass() * g;
  const double overlap = weight / wall_stiffness();
  const std::string fine = floor_stl("rolling_floor", 8e-3, 16);
  for (const double z : {0.0, 0.3e-3}) {
    System s = make_scene(
        scene_config(mesh_wall("floor", fine),
                     {"liquid.enabled=false", "simulation.gravity=[0.0, -9.81, 0.0]"}),
        {{0, {-3.2e-3, r_p - overlap, z}, {0.1, 0.0, 0.0}, {0.0, 0.0, -0.1 / r_p}, r_p, 0.0}});
    for (int step = 0; step < 24000; ++step) {  // 60 ms: 6 mm, 6 vertices on z = 0
      s.advance();
      const Touch t = touching(s);
      ASSERT_EQ(t.contacts, 1) << "z = " << z << ", step " << step;
      ASSERT_NEAR(t.normal_force, weight, 0.01 * weight) << "z = " << z << ", step " << step;
    }
    EXPECT_NEAR(s.particles.position[0].x, -3.2e-3 + 0.1 * 0.06, 1e-5);
  }
}

TEST(MeshWall, AnInnerEdgeGivesTwoContactsWithTheForceOfTwoPlanes) {
  // the floor y = 0 (x in [0, 10] mm) and the wall x = 0 (y in [0, 10] mm) as one mesh with
  // their shared edge along z; the bead pressed by delta into both
  const double delta = 1e-6, k = wall_stiffness();
  std::vector<Corners> l = rectangle({0.0, 0.0, 5e-3}, {10e-3, 0.0, 0.0}, {0.0, 0.0, -10e-3}, 2);
  for (const Corners& t : rectangle({0.0, 0.0, -5e-3}, {0.0, 10e-3, 0.0}, {0.0, 0.0, 10e-3}, 2))
    l.push_back(t);
  const std::string file = write_test_file("inner_edge.stl", ascii_stl("l", l));
  const std::vector<Ball> ball = {{0, {r_p - delta, r_p - delta, 0.3e-3}, {}, {}, r_p, 0.0}};
  System mesh = make_scene(scene_config(mesh_wall("corner", file), {"liquid.enabled=false"}), ball);
  System planes = make_scene(scene_config(plane_wall("floor", {0, 0, 0}, {0, 1, 0}, false) +
                                              plane_wall("side", {0, 0, 0}, {1, 0, 0}, false),
                                          {"liquid.enabled=false"}),
                             ball);
  EXPECT_EQ(touching(mesh).contacts, 2);
  const Vec3 f = mesh.particles.force[0], fp = planes.particles.force[0];
  EXPECT_NEAR(f.x, k * delta, 1e-6 * k * delta);
  EXPECT_NEAR(f.y, k * delta, 1e-6 * k * delta);
  EXPECT_NEAR(f.z, 0.0, 1e-12 * k * delta);
  EXPECT_NEAR(norm(f - fp), 0.0, 1e-9 * norm(fp));
  // walls.csv: the mesh bears what the two planes bear
  const std::vector<WallLoad> lm = wall_loads(mesh), lp = wall_loads(planes);
  ASSERT_EQ(lm.size(), 1u);
  EXPECT_NEAR(norm(lm[0].force() + f), 0.0, 1e-9 * norm(f));
  EXPECT_NEAR(norm(lm[0].force() - (lp[0].force() + lp[1].force())), 0.0, 1e-9 * norm(f));
  EXPECT_EQ(lm[0].contacts, 2u);
  const std::string rows = wall_loads_rows(mesh, lm);
  EXPECT_NE(rows.find(",corner,"), std::string::npos) << rows;

  // over the flat floor's shared edge (x = 5 mm, between its cells) and its diagonal: one contact
  for (const Vec3& x : {Vec3{5e-3, r_p - delta, 1e-3}, Vec3{2.5e-3, r_p - delta, -2.5e-3}}) {
    System flat = make_scene(scene_config(mesh_wall("corner", file), {"liquid.enabled=false"}),
                             {{0, x, {}, {}, r_p, 0.0}});
    EXPECT_EQ(touching(flat).contacts, 1);
    EXPECT_NEAR(norm(flat.particles.force[0] - Vec3{0.0, k * delta, 0.0}), 0.0, 1e-6 * k * delta);
  }
  // over the convex top edge of a box mesh (y = 5 mm, z = 5 mm, along x), 30 degrees up from
  // its side: one contact, along the line from the edge
  const std::string cube = write_test_file(
      "cube.stl", ascii_stl("cube", cube_triangles({-5e-3, -5e-3, -5e-3}, {5e-3, 5e-3, 5e-3})));
  const double a = 30.0 * pi / 180.0;
  const Vec3 n{0.0, std::sin(a), std::cos(a)};
  System convex = make_scene(scene_config(mesh_wall("cube", cube), {"liquid.enabled=false"}),
                             {{0, Vec3{1e-3, 5e-3, 5e-3} + (r_p - delta) * n, {}, {}, r_p, 0.0}});
  EXPECT_EQ(touching(convex).contacts, 1);
  EXPECT_NEAR(norm(convex.particles.force[0] - k * delta * n), 0.0, 1e-6 * k * delta);
}

TEST(MeshWall, AWetBeadFormsThePlaneWallsBridgeAndRupturesAtItsDistance) {
  const double film0 = 500.0 * nl;  // below V_max = 0.6 r^3 = 1172 nl: the whole film
  const std::string fine = floor_stl("wet_floor", 8e-3, 16);
  struct Scan {
    ContactRecord record;
    double force_at_contact = 0.0;
    std::vector<double> force;  // at each separation before the rupture
    int rupture_step = -1;
    double film_after = 0.0, liquid_before = 0.0, liquid_after = 0.0;
  };
  auto scan = [&](const std::string& walls, const Vec3& x0) {
    System s = make_scene(scene_config(walls), {{0, x0, {}, {}, r_p, film0}});
    Scan out;
    out.liquid_before = s.liquid_total();
    forces_and_bridges(s);  // touching: the bridge forms in the bridge stage
    std::size_t slot = 0;
    for (std::size_t k = 0; k < s.wall_table.size(); ++k)
      if (s.wall_table.record[k].bridge_volume > 0.0) slot = k;
    out.record = s.wall_table.record[slot];
    s.compute_forces();
    out.force_at_contact = s.wall_table.capillary_force[slot];
    const double sc = out.record.rupture_distance;
    for (int step = 1; step <= 120; ++step) {  // up to 1.2 S_c, in steps of S_c / 100
      position(s, 0) = x0 + Vec3{0.0, 1e-7 + 0.01 * step * sc, 0.0};
      forces_and_bridges(s, true);
      double bridged = 0.0, force = 0.0;
      for (std::size_t k = 0; k < s.wall_table.size(); ++k) {
        bridged += s.wall_table.record[k].bridge_volume;
        force += s.wall_table.capillary_force[k];
      }
      if (bridged == 0.0) {
        out.rupture_step = step;
        break;
      }
      out.force.push_back(force);
    }
    out.film_after = film(s, 0);
    out.liquid_after = s.liquid_total();
    return out;
  };
  const Vec3 x0{0.3e-3, r_p - 1e-7, -0.2e-3};
  const Scan plane = scan(plane_wall("floor", {0, 0, 0}, {0, 1, 0}, true), x0);
  EXPECT_DOUBLE_EQ(plane.record.bridge_volume, film0);
  EXPECT_GT(plane.rupture_step, 90);  // (S_c at 1e-7 + 1.00 S_c above contact)
  for (const auto& [mesh_file, at, what] :
       {std::tuple{fine, x0, "over a face"},
        std::tuple{fine, Vec3{1e-3, r_p - 1e-7, 0.0}, "over a vertex"}}) {
    const Scan mesh = scan(mesh_wall("floor", mesh_file, true), at);
    EXPECT_DOUBLE_EQ(mesh.record.bridge_volume, plane.record.bridge_volume) << what;
    EXPECT_DOUBLE_EQ(mesh.record.capillary_max, plane.record.capillary_max) << what;
    EXPECT_DOUBLE_EQ(mesh.record.rupture_distance, plane.record.rupture_distance) << what;
    EXPECT_NEAR(mesh.force_at_contact, plane.force_at_contact, 1e-12 * plane.force_at_contact)
        << what;
    EXPECT_EQ(mesh.rupture_step, plane.rupture_step) << what;
    ASSERT_EQ(mesh.force.size(), plane.force.size()) << what;
    for (std::size_t k = 0; k < plane.force.size(); ++k)
      EXPECT_NEAR(mesh.force[k], plane.force[k], 1e-9 * plane.force_at_contact) << what;
    EXPECT_DOUBLE_EQ(mesh.film_after, film0) << what << ": the liquid back in the film";
    EXPECT_NEAR(mesh.liquid_after, mesh.liquid_before, 1e-12 * mesh.liquid_before) << what;
  }
}

TEST(MeshWall, MalformedStlFilesAreRefusedNamingTheTriangle) {
  const std::vector<Corners> cube = cube_triangles({-5e-3, -5e-3, -5e-3}, {5e-3, 5e-3, 5e-3});
  auto build = [](const std::string& file) {
    return make_scene(scene_config(mesh_wall("part", file), {"liquid.enabled=false"}),
                      {{0, {0.0, 0.02, 0.0}, {}, {}, r_p, 0.0}});
  };
  const std::string good = ascii_stl("cube", cube);
  auto with_line = [&](std::size_t line, const std::string& text) {
    std::string out;
    std::size_t at = 0, n = 1;
    while (at < good.size()) {
      const std::size_t end = good.find('\n', at);
      out += (n == line ? text : good.substr(at, end - at)) + "\n";
      at = end + 1;
      ++n;
    }
    return out;
  };
  // ASCII: a broken keyword, a word for a number, a non-finite coordinate
  const std::string broken =
      write_test_file("broken.stl", with_line(vertex_line(3, 2) + 1, "endlop"));
  expect_has(input_error([&] { build(broken); }),
             {"broken.stl:", fmt::format(":{}:", vertex_line(3, 2) + 1), "triangle 3"});
  const std::string word =
      write_test_file("word.stl", with_line(vertex_line(6, 2), "      vertex 1 two 0.5"));
  expect_has(input_error([&] { build(word); }),
             {fmt::format("word.stl:{}:", vertex_line(6, 2)), "'two'", "triangle 6"});
  const std::string nan =
      write_test_file("nan.stl", with_line(vertex_line(5, 1), "vertex 0 nan 0"));
  expect_has(input_error([&] { build(nan); }), {"nan.stl", "triangle 5 (line 37)", "not finite"});
  // binary: truncated, with its byte count and the one its count asks for
  const std::string bytes = binary_stl("cube", cube);
  const std::string cut = write_test_file("cut.stl", bytes.substr(0, bytes.size() - 17));
  expect_has(input_error([&] { build(cut); }),
             {"cut.stl", "12 triangles", "684 bytes", "has 667 bytes"});
  // a non-manifold edge: a fin on the cube's edge (three triangles share it)
  std::vector<Corners> fin = cube;
  fin.push_back({Vec3{-5e-3, -5e-3, -5e-3}, Vec3{5e-3, -5e-3, -5e-3}, Vec3{0.0, -9e-3, -9e-3}});
  const std::string fin_file = write_test_file("fin.stl", ascii_stl("fin", fin));
  expect_has(input_error([&] { build(fin_file); }),
             {"fin.stl", "non-manifold", fmt::format("triangle 12 (line {})", facet_line(12))});
  // open edges where the mesh must be closed (the cube less a face)
  const std::vector<Corners> open(cube.begin(), cube.end() - 2);
  const std::string open_file = write_test_file("open.stl", ascii_stl("open", open));
  expect_has(input_error([&] {
               make_scene(scene_config(mesh_wall("part", open_file, false, "closed = true\n"),
                                       {"liquid.enabled=false"}),
                          {{0, {0.0, 0.02, 0.0}, {}, {}, r_p, 0.0}});
             }),
             {"open.stl", "must be closed", "4 open edges", "triangle"});
  EXPECT_EQ(build(open_file).model.walls[0].mesh->report.open_edges, 4u);  // (allowed by default)
  // a missing file
  expect_has(input_error([&] { build((test_temp_dir() / "none.stl").string()); }), {"none.stl"});
  // repairs and dropped triangles: warnings of the setup, by triangle and line
  std::vector<Corners> repaired = cube;
  repaired[7] = reversed(repaired[7]);  // one triangle against its neighbours
  repaired.push_back(cube[4]);          // a duplicate
  repaired.push_back({Vec3{0, 0, 0}, Vec3{1e-3, 0, 0}, Vec3{2e-3, 0, 0}});  // zero area
  const System fixed = build(write_test_file("repaired.stl", ascii_stl("r", repaired)));
  std::string warnings;
  for (const std::string& w : fixed.model.warnings) warnings += w + "\n";
  expect_has(warnings, {"mesh wall 'part'", "repaired.stl",
                        fmt::format("triangle 7 (line {})", facet_line(7)), "flipped",
                        fmt::format("triangle 12 (line {})", facet_line(12)), "duplicate",
                        fmt::format("triangle 13 (line {})", facet_line(13)), "dropped"});
  // the keys
  expect_has(input_error([] { scene_config("[[wall]]\nname = \"m\"\ntype = \"mesh\"\n"); }),
             {"mesh wall 'm' needs file"});
  expect_has(input_error([] {
               scene_config("[[wall]]\nname = \"m\"\ntype = \"plane\"\nfile = \"a.stl\"\n");
             }),
             {"wall 'm' has file = \"a.stl\" but type = \"plane\""});
  expect_has(input_error([] {
               scene_config(
                   "[[wall]]\nname = \"m\"\ntype = \"mesh\"\nfile = \"a.stl\"\n"
                   "scale = 0.0\n");
             }),
             {"wall.scale = 0 is not allowed", "(0, 1e6]"});
  expect_has(input_error([] {
               scene_config(
                   "[[wall]]\nname = \"m\"\ntype = \"mesh\"\nfile = \"a.stl\"\n"
                   "rotation_axis = [0.0, 0.0, 0.0]\n");
             }),
             {"rotation_axis = [0, 0, 0]"});
}

TEST(MeshWall, TheCaseFileReadsTheMeshBesideItAndWritesItsKeysBack) {
  // a file in millimetres beside the case, scaled, turned 90 degrees about x (the file's
  // z = 0 plane becomes y = 0) and moved up 2 mm
  const fs::path dir = test_temp_dir() / "case";
  fs::create_directories(dir);
  {
    std::ofstream stl(dir / "part.stl");
    stl << ascii_stl("mm", rectangle({-8.0, -8.0, 0.0}, {16.0, 0.0, 0.0}, {0.0, 16.0, 0.0}, 4));
  }
  {
    std::ofstream toml(dir / "case.toml");
    toml << "[[wall]]\nname = \"part\"\ntype = \"mesh\"\nfile = \"part.stl\"\nscale = 0.001\n"
            "rotation_axis = [1.0, 0.0, 0.0]\nrotation_angle = -90.0\n"
            "translate = [0.0, 0.002, 0.0]\nangular_velocity = [0.0, 1.0, 0.0]\n";
  }
  Config c = Config::from_file((dir / "case.toml").string());
  c.set("drum.enabled=false");
  c.set("liquid.enabled=false");
  c.set("particles.source=\"file\"");
  c.set("simulation.gravity=[0.0, 0.0, 0.0]");
  const double delta = 1e-6;
  const std::vector<Ball> ball = {{0, {1e-3, 2e-3 + r_p - delta, 0.5e-3}, {}, {}, r_p, 0.0}};
  const System s = make_scene(c, ball);
  ASSERT_EQ(s.model.walls.size(), 1u);
  const Wall& w = s.model.walls[0];
  ASSERT_EQ(w.shape, WallShape::Mesh);
  EXPECT_EQ(w.mesh->mesh.triangle_count(), 32u);
  EXPECT_NEAR(w.mesh->mesh.lower.y, 2e-3, 1e-15);
  EXPECT_NEAR(w.mesh->mesh.upper.y, 2e-3, 1e-15);
  EXPECT_NEAR(w.mesh->mesh.upper.z, 8e-3, 1e-15);
  EXPECT_EQ(w.point, (Vec3{0.0, 2e-3, 0.0}));  // (point: the translation, as not given)
  // pressed by delta onto the face: k delta along y, and the friction of the surface turning at
  // 1 rad/s about y through `point`, along its velocity there (the spring and the dashpot of the
  // first step both along the slip)
  const double k = s.model.particle_wall.stiffness;
  const Vec3 f = s.particles.force[0];
  EXPECT_NEAR(f.y, k * delta, 1e-6 * k * delta);
  const Vec3 ft{f.x, 0.0, f.z};
  const Vec3 surface = cross(Vec3{0.0, 1.0, 0.0}, Vec3{1e-3, r_p, 0.5e-3});  // (x_c - point)
  EXPECT_GT(norm(ft), 0.0);
  EXPECT_NEAR(dot(ft, surface) / (norm(ft) * norm(surface)), 1.0, 1e-9);
  // written back and read again: the same keys (a resumed run's case)
  const std::string text = c.to_string(false);
  expect_has(text, {"type = 'mesh'", "file = 'part.stl'", "scale = 0.001",
                    "rotation_axis = [1.0, 0.0, 0.0]", "rotation_angle = -90.0",
                    "translate = [0.0, 0.002, 0.0]", "closed = false"});
  EXPECT_EQ(text.find("\npoint ="), std::string::npos) << text;  // (defaults to translate)
  const Config back = Config::from_string(text);
  ASSERT_EQ(back.walls().size(), 1u);
  const WallSpec& b = back.walls()[0];
  EXPECT_EQ(b.file, "part.stl");
  EXPECT_EQ(b.scale, 0.001);
  EXPECT_EQ(b.rotation_angle, -90.0);
  EXPECT_EQ(b.translate, (Vec3{0.0, 0.002, 0.0}));
  EXPECT_FALSE(b.point_given);
  // the triangles for ParaView, at their place
  const VtuMesh vtu = wall_mesh(w);
  EXPECT_EQ(vtu.types.size(), 32u);
  EXPECT_EQ(vtu.types[0], 5);
  EXPECT_EQ(vtu.points.size(), w.mesh->mesh.vertex_count());
}

namespace {

// A wet bed (1100 beads, C_D 0.5, bridges with the mesh, alpha 0.25) filled into an open box of
// 30 x 30 mm (a floor and four walls of 8 x 8 cells each, 640 triangles), thrown down at 0.5 m/s
// and fallen for 70 ms: the beads meet the floor, the side walls and the box's inner edges (two
// contacts: 18 beads) and corners; 213 mesh contacts, 85 bridges with the mesh.
Config box_case() {
  const double h = 15e-3, top = 45e-3;
  std::vector<Corners> box = rectangle({-h, 0.0, h}, {2 * h, 0.0, 0.0}, {0.0, 0.0, -2 * h}, 8);
  auto add = [&](const std::vector<Corners>& more) {
    box.insert(box.end(), more.begin(), more.end());
  };
  add(rectangle({-h, 0.0, -h}, {0.0, top, 0.0}, {0.0, 0.0, 2 * h}, 8));  // x = -h, facing +x
  add(rectangle({h, 0.0, h}, {0.0, top, 0.0}, {0.0, 0.0, -2 * h}, 8));   // x = +h, facing -x
  add(rectangle({h, 0.0, -h}, {0.0, top, 0.0}, {-2 * h, 0.0, 0.0}, 8));  // z = -h, facing +z
  add(rectangle({-h, 0.0, h}, {0.0, top, 0.0}, {2 * h, 0.0, 0.0}, 8));   // z = +h, facing -z
  const std::string file = write_test_file("box.stl", binary_stl("box", box));
  Config c = Config::from_string(mesh_wall("box", file, true), "<meshed box>");
  for (const std::string& s :
       {std::string("drum.enabled=false"), std::string("particles.source=\"fill\""),
        std::string("particles.count=1100"), std::string("fill.lower=[-0.015, 0.0, -0.015]"),
        std::string("fill.upper=[0.015, 0.04, 0.015]"),
        std::string("fill.velocity=[0.0, -0.5, 0.0]"),
        std::string("simulation.gravity=[0.0, -9.81, 0.0]"),
        fmt::format("liquid.total_volume={:.17g}", 4e-6 * 1100 / 6112.0)})
    c.set(s);
  return c;
}

const System& box_bed() {
  static const System bed = [] {
    System s = build_system(box_case());
    s.initialize();
    for (int step = 0; step < 28000; ++step) s.advance();  // 70 ms: the top has landed
    return s;
  }();
  return bed;
}

System continued(const System& start, int threads, bool simd, std::uint64_t steps, bool many) {
  ThreadCount team(threads);
  System s = start;
  s.use_simd = simd;
  s.bridge_parallel_from = 0;
  if (many) {
    EXPECT_EQ(s.advance_many(steps), steps);
  } else {
    for (std::uint64_t step = 0; step < steps; ++step) s.advance();
  }
  return s;
}

}  // namespace

TEST(MeshWall, ABedInAMeshedBoxHasTheSameBitsOnEveryKernelAndThreadCount) {
  const System& bed = box_bed();
  // a weak test where the bed does not press into the mesh in several places
  std::size_t contacts = 0, doubles = 0, wall_bridges = 0;
  for (std::size_t p = 0; p < bed.particles.size(); ++p) {
    int touching_slots = 0;
    for (std::uint32_t k = bed.wall_table.start[p]; k < bed.wall_table.start[p + 1]; ++k) {
      touching_slots += bed.wall_table.gap[k] < 0.0;
      wall_bridges += bed.wall_table.record[k].bridge_volume > 0.0;
    }
    contacts += static_cast<std::size_t>(touching_slots);
    doubles += touching_slots >= 2;
  }
  EXPECT_GT(contacts, 150u) << "few mesh contacts: a weak test";
  EXPECT_GT(doubles, 5u) << "few beads in a concave edge of the box: a weak test";
  EXPECT_GT(wall_bridges, 50u) << "few bridges with the mesh: a weak test";
  const std::uint64_t steps = 1000;
  std::uint64_t events = 0;
  System portable = bed;
  portable.use_simd = false;
  {
    ThreadCount one(1);
    for (std::uint64_t step = 0; step < steps; ++step) {
      portable.advance();
      for (const std::uint8_t e : portable.wall_table.event) events += e;
    }
  }
  EXPECT_GT(events, 0u) << "no wall bridge events in the compared steps: a weak test";
  // the spare slot of each group held every contact that appeared between list builds
  EXPECT_EQ(portable.mesh_slot_overflows, 0u);
  expect_identical(continued(bed, 2, false, steps, false), portable, "portable, 1 vs 2 threads");
  expect_identical(continued(bed, 2, false, steps, true), portable,
                   "portable, 2 threads, advance_many (fused steps in one region)");
  const SimdTarget before = simd_target();
  for (const SimdTarget target : simd_targets()) {
    if (target == 0) continue;
    set_simd_target(target);
    expect_identical(continued(bed, 1, true, steps, false), portable,
                     simd_target_name(target) + " vs portable");
  }
  set_simd_target(before);
  expect_identical(continued(bed, 2, true, steps, true), portable,
                   "the best target on 2 threads, advance_many, vs portable");
}

TEST(MeshWall, ABedInAMeshedBoxContinuesBitwiseFromACheckpoint) {
  const System& bed = box_bed();
  const std::string bytes = encode_checkpoint(bed, {});
  System resumed;
  resumed.model = build_model(box_case());
  CheckpointMeta meta;
  decode_checkpoint(bytes, "<meshed box>", resumed, meta);
  resumed.restore();
  EXPECT_TRUE(resumed.wall_table.meshes);
  System straight = bed;
  for (int step = 0; step < 1000; ++step) {
    straight.advance();
    resumed.advance();
  }
  expect_identical(resumed, straight, "resumed vs straight on");
  // a run without mesh walls writes the checkpoint of before them (version 6)
  System plain = make_scene(scene_config(plane_floor, {"liquid.enabled=false"}),
                            {{0, {0.0, 0.01, 0.0}, {}, {}, r_p, 0.0}});
  const std::string old = encode_checkpoint(plain, {});
  std::uint32_t version;
  std::memcpy(&version, old.data() + 8, 4);
  EXPECT_EQ(version, 6u);
}

TEST(MeshWall, EachTriangleCarriesTheLoadOfItsContacts) {
  // a bead resting on the fine floor (1 mm cells, two triangles each) presses its weight on the
  // one triangle under it; over a shared edge, half on each of the edge's two triangles
  const std::string fine = floor_stl("loads_floor", 8e-3, 16);
  const double weight = mass() * 9.81;
  struct Place {
    double x, z;
    int triangles;
    const char* what;
  };
  for (const Place& at :
       {Place{0.3e-3, -0.2e-3, 1, "over a face"}, Place{0.5e-3, 0.0, 2, "over a shared edge"}}) {
    const Config c = scene_config(mesh_wall("floor", fine),
                                  {"simulation.gravity=[0.0, -9.81, 0.0]", "liquid.enabled=false"});
    System s = make_scene(c, {{0, {at.x, r_p, at.z}, {}, {}, r_p, 0.0}});
    s.advance_many(80000);  // 0.2 s: the bounce damped out
    const TriangleLoads loads = mesh_triangle_loads(s, 0);
    ASSERT_EQ(loads.force.size(), s.model.walls[0].mesh->mesh.triangle_count());
    int loaded = 0;
    double contacts = 0.0;
    for (std::size_t t = 0; t < loads.force.size(); ++t) {
      contacts += loads.contacts[t];
      if (norm(loads.force[t]) == 0.0) continue;
      ++loaded;
      EXPECT_NEAR(loads.force[t].y, -weight / at.triangles, 1e-3 * weight) << at.what;
      EXPECT_NEAR(loads.force[t].x, 0.0, 1e-9 * weight) << at.what;
      EXPECT_NEAR(loads.contacts[t], 1.0 / at.triangles, 1e-12) << at.what;
    }
    EXPECT_EQ(loaded, at.triangles) << at.what;
    EXPECT_NEAR(contacts, 1.0, 1e-12) << at.what;
    // ParaView's fields: the force over the triangle's area (0.5 mm^2 each)
    const VtuMesh vtu = wall_mesh(s.model.walls[0], &loads);
    bool traction = false;
    for (const auto& f : vtu.cell_fields) traction |= f.name == "traction";
    EXPECT_TRUE(traction);
  }
  // the triangles of the meshed box carry, summed, the force of each of its walls
  const System& bed = box_bed();
  const std::vector<WallLoad> walls = wall_loads(bed);
  for (std::size_t w = 0; w < bed.model.walls.size(); ++w) {
    if (bed.model.walls[w].shape != WallShape::Mesh) continue;
    const TriangleLoads loads = mesh_triangle_loads(bed, w);
    Vec3 sum;
    double contacts = 0.0;
    for (std::size_t t = 0; t < loads.force.size(); ++t) {
      sum += loads.force[t];
      contacts += loads.contacts[t];
    }
    const Vec3 f = walls[w].force();
    EXPECT_GT(norm(f), 0.0) << "an unloaded mesh: a weak test";
    EXPECT_NEAR(norm(sum - f), 0.0, 1e-12 * norm(f)) << bed.model.walls[w].name;
    EXPECT_NEAR(contacts, static_cast<double>(walls[w].contacts), 1e-9) << bed.model.walls[w].name;
  }
}

namespace {
// The inner surface of a cylinder of radius R along z from -half to half, `around` flat facets
// (their corners on the circle, the first at angle 0), in rows `row` long, two triangles a cell.
std::vector<Corners> cylinder_mesh(double radius, double half, int around, double row) {
  const int rows = static_cast<int>(std::lround(2.0 * half / row));
  std::vector<Corners> out;
  auto at = [&](int k, int j) {
    const double phi = 2.0 * pi * k / around;
    return Vec3{radius * std::cos(phi), radius * std::sin(phi), -half + 2.0 * half * j / rows};
  };
  for (int k = 0; k < around; ++k)
    for (int j = 0; j < rows; ++j) {
      out.push_back({at(k, j), at(k + 1, j), at(k + 1, j + 1)});
      out.push_back({at(k, j), at(k + 1, j + 1), at(k, j + 1)});
    }
  return out;
}
}  // namespace

TEST(MeshWall, InsideAMeshedCylinderABeadReboundsSlidesAndRollsAsInTheAnalyticOne) {
  // a cylinder of radius 10 mm, 360 facets around (their middles 0.38 um inside the circle) in
  // 1 mm rows, against the analytic inner cylinder of the same radius
  const double radius = 0.01, half = 8e-3;
  const int around = 360;
  const std::string file = write_test_file(
      "cylinder.stl", ascii_stl("cylinder", cylinder_mesh(radius, half, around, 1e-3)));
  const std::string analytic =
      "[[wall]]\nname = \"cylinder\"\ntype = \"cylinder\"\npoint = [0.0, 0.0, 0.0]\n"
      "normal = [0.0, 0.0, 1.0]\nradius = 0.01\n";
  const std::string meshed = mesh_wall("cylinder", file);
  // 1. a radial drop at 0.5 m/s (no gravity) onto a facet's middle: one contact; onto the line
  //    where two facets meet (a concave edge of 179 degrees): by default the two faces' contacts,
  //    as in any concave edge (a stiffer contact: e = 0.862), with smooth_angle = 20 the deeper
  //    one alone, as the smooth cylinder's one contact
  const double facet = 2.0 * pi / around;
  const std::string smooth = mesh_wall("cylinder", file, false, "smooth_angle = 20.0\n");
  auto drop_in = [&](const std::string& walls, double phi, double surface) {
    const Vec3 out{std::cos(phi), std::sin(phi), 0.0};  // radial, outwards
    System s =
        make_scene(scene_config(walls, {"liquid.enabled=false", "simulation.time_step=2.5e-7"}),
                   {{0, (surface - r_p - 5e-5) * out, 0.5 * out, {}, r_p, 0.0}});
    bool started = false;
    int most = 0;
    for (int step = 0; step < 20000; ++step) {
      s.advance();
      const Touch t = touching(s);
      most = std::max(most, t.contacts);
      if (t.contacts > 0)
        started = true;
      else if (started)
        break;
    }
    return std::make_pair(-dot(s.particles.velocity[0], out) / 0.5, most);
  };
  const double middle = -0.5 * pi + 0.5 * facet, groove = -0.5 * pi;
  const auto [e_cyl, n_cyl] = drop_in(analytic, middle, radius);
  EXPECT_NEAR(e_cyl, 0.9, 0.009);
  EXPECT_EQ(n_cyl, 1);
  for (const std::string* walls : {&meshed, &smooth}) {
    const auto [e_face, n_face] = drop_in(*walls, middle, radius * std::cos(0.5 * facet));
    EXPECT_NEAR(e_face, e_cyl, 0.01 * e_cyl);
    EXPECT_EQ(n_face, 1) << "a double force";
  }
  const auto [e_two, n_two] = drop_in(meshed, groove, radius);
  EXPECT_EQ(n_two, 2) << "a concave edge's two faces";
  EXPECT_LT(e_two, 0.98 * e_cyl) << "two springs in parallel: a stiffer, more damped contact";
  const auto [e_one, n_one] = drop_in(smooth, groove, radius);
  EXPECT_EQ(n_one, 1) << "one smooth surface";
  EXPECT_NEAR(e_one, e_cyl, 0.01 * e_cyl);
  // 2. at the bottom (in the shallow groove where two facets meet), with gravity, pushed along
  //    the axis at 0.2 m/s: it slides, decelerated by mu g, and rolls at 5/7 v0 from
  //    t* = 2 v0 / (7 mu g), over the rows' edges, as in the analytic cylinder
  const double v0 = 0.2, g = 9.81;
  const double overlap = mass() * g / wall_stiffness();
  auto slide = [&](const std::string& walls, double centre_y) {
    System s = make_scene(
        scene_config(walls, {"liquid.enabled=false", "simulation.gravity=[0.0, -9.81, 0.0]"}),
        {{0, {0.0, centre_y, -6e-3}, {0.0, 0.0, v0}, {}, r_p, 0.0}});
    std::vector<double> v;
    for (int step = 0; step < 12000; ++step) {  // 30 ms
      s.advance();
      if (step % 100 == 99) v.push_back(s.particles.velocity[0].z);
    }
    return v;
  };
  const std::vector<double> va = slide(analytic, -radius + r_p - overlap);
  // (in the groove the centre sits r / cos(facet / 2) above its line)
  const std::vector<double> vm = slide(meshed, -radius + r_p / std::cos(0.5 * facet) - overlap);
  EXPECT_NEAR(va[39], v0 - 0.3 * g * 0.01, 0.01 * v0);  // sliding at 10 ms
  EXPECT_NEAR(va.back(), 5.0 / 7.0 * v0, 0.01 * v0);    // rolling at 30 ms
  ASSERT_EQ(vm.size(), va.size());
  for (std::size_t k = 0; k < va.size(); ++k)
    EXPECT_NEAR(vm[k], va[k], 0.01 * v0) << "at " << (k + 1) * 100 << " steps";
}
