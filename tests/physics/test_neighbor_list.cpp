// The neighbour list (linked cells + Verlet skin, displacement-triggered rebuilds, Morton re-sort)
// and the persistent contact table:
//  * over a random polydisperse cloud falling into a box for thousands of steps with many rebuilds
//    and re-sorts, the set of touching pairs in the table equals the brute-force O(N^2) set at
//    every checked step (dry, and wet where bridges are carried beyond the list's reach; there,
//    no bridge outlives its rupture distance S_c = (1 + theta/2) V_b^(1/3));
//  * contact history survives a rebuild with re-sort that permutes the particles and swaps the
//    roles (first/second) of a sliding pair: the forces and torques afterwards are those of the
//    same state without the rebuild.
// No expected numbers: these are invariants (exact set equality; forces to round-off).
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "scene.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

using PairKey = std::pair<std::uint32_t, std::uint32_t>;

PairKey key(const System& s, std::size_t i, std::size_t j) {
  const std::uint32_t a = s.particles.id[i], b = s.particles.id[j];
  return {std::min(a, b), std::max(a, b)};
}

std::set<PairKey> touching_brute_force(const System& s) {
  std::set<PairKey> out;
  const auto& x = s.particles.position;
  const auto& r = s.particles.radius;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j)
      if (std::sqrt(norm2(x[i] - x[j])) - r[i] - r[j] < 0.0) out.insert(key(s, i, j));
  return out;
}

std::set<PairKey> touching_in_table(const System& s) {
  std::set<PairKey> out;
  for (std::size_t k = 0; k < s.pairs.size(); ++k)
    if (s.pairs.gap[k] < 0.0) {
      EXPECT_TRUE(out.insert(key(s, s.pairs.first[k], s.pairs.second[k])).second)
          << "pair listed twice";
    }
  return out;
}

System random_cloud(bool wet) {
  const double side = 22e-3;
  std::string walls;
  walls += plane_wall("x0", {0, 0, 0}, {1, 0, 0}, wet);
  walls += plane_wall("x1", {side, 0, 0}, {-1, 0, 0}, false);
  walls += plane_wall("y0", {0, 0, 0}, {0, 1, 0}, wet);
  walls += plane_wall("z0", {0, 0, 0}, {0, 0, 1}, false);
  walls += plane_wall("z1", {0, 0, side}, {0, 0, -1}, false);
  Config c = scene_config(walls, {"simulation.gravity=[0.0, -9.81, 0.0]",
                                  "simulation.time_step=1e-6", "neighbor.sort_interval=2",
                                  std::string("liquid.enabled=") + (wet ? "true" : "false")});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Ball> balls;
  std::uint32_t id = 1000;  // ids unrelated to the internal order
  for (int ix = 0; ix < 7; ++ix)
    for (int iy = 0; iy < 7; ++iy)
      for (int iz = 0; iz < 7; ++iz) {
        Ball b;
        b.id = id;
        id += 7;
        b.radius = 1.2e-3 + 0.2e-3 * u(rng);
        b.x = {1.5e-3 + 3.1e-3 * ix + 0.1e-3 * u(rng), 1.5e-3 + 3.1e-3 * iy + 0.1e-3 * u(rng),
               1.5e-3 + 3.1e-3 * iz + 0.1e-3 * u(rng)};
        b.v = {2.0 * u(rng), 2.0 * u(rng), 2.0 * u(rng)};
        b.w = {100 * u(rng), 100 * u(rng), 100 * u(rng)};
        b.film = wet ? 300 * nl : 0.0;
        balls.push_back(b);
      }
  return make_scene(c, balls);
}

void check_against_brute_force(bool wet) {
  System s = random_cloud(wet);
  std::size_t touching_seen = 0;
  for (int step = 0; step < 6000; ++step) {
    s.advance();
    if (step % 2) continue;
    const auto brute = touching_brute_force(s);
    const auto table = touching_in_table(s);
    ASSERT_EQ(table, brute) << "step " << step << ": table " << table.size() << " touching pairs, "
                            << "brute force " << brute.size();
    touching_seen += brute.size();
    if (wet) {
      for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        const ContactRecord& r = s.pairs.record[k];
        if (r.bridge_volume > 0.0) {
          ASSERT_LT(s.pairs.gap[k], r.rupture_distance) << "a bridge outlived its rupture distance";
          ASSERT_TRUE(r.was_in_contact);
        }
      }
    }
  }
  EXPECT_GE(s.rebuilds, 20u);
  EXPECT_GT(touching_seen, 2000u) << "too few contacts for a meaningful test";
  if (wet) {
    EXPECT_GT(s.diagnostics().bridges, 50);
  }
}

}  // namespace

TEST(NeighborList, FindsEveryTouchingPairDry) {
  check_against_brute_force(false);
}

TEST(NeighborList, FindsEveryTouchingPairWet) {
  check_against_brute_force(true);
}

TEST(NeighborList, ContactHistorySurvivesRebuildAndResort) {
  // bead B (id 0) leans on bead A (id 1), which sits on the floor; both slide (spins and speeds
  // given); a far bead (id 2) spreads the cell grid so that the Morton sort puts A before B and
  // the far bead first: the sort permutes all three and swaps the roles of the pair A-B
  Config c = scene_config(
      plane_wall("floor", {0, 0, 0}, {0, 1, 0}, false),
      {"simulation.gravity=[0.0, -9.81, 0.0]", "neighbor.sort_interval=0", "liquid.enabled=false"});
  // overlaps of about the weight's, velocities tangential to the contacts
  const double ya = r_p - 4e-10;
  const double dy = std::sqrt((2 * r_p - 1e-10) * (2 * r_p - 1e-10) - 1.5e-3 * 1.5e-3);
  System s = make_scene(c, {{0, {1.5e-3, ya + dy, 0}, {0, 0, 0.02}, {0, 0, 30}},
                            {1, {0, ya, 0}, {0, 0, -0.01}, {10, 0, -40}},
                            {2, {-10e-3, r_p, 0}, {}, {}}});
  ASSERT_EQ(s.particles.id, (std::vector<std::uint32_t>{0, 1, 2}));
  for (int step = 0; step < 50; ++step) s.advance();
  const std::int64_t k = pair_of(s, 0, 1);
  ASSERT_GE(k, 0);
  ASSERT_LT(s.pairs.gap[static_cast<std::size_t>(k)], 0.0);
  ASSERT_GT(norm(s.pairs.record[static_cast<std::size_t>(k)].sliding_spring), 0.0);
  ASSERT_LT(s.wall_table.gap[wall_slot(s, 1, 0)], 0.0);
  ASSERT_GT(norm(s.wall_table.record[wall_slot(s, 1, 0)].sliding_spring), 0.0);

  System same = s;
  s.rebuild_neighbors(true);
  ASSERT_EQ(s.particles.id, (std::vector<std::uint32_t>{2, 1, 0})) << "the sort did not permute";
  s.compute_forces();
  same.compute_forces();
  for (std::uint32_t id : {0u, 1u, 2u}) {
    const Vec3 f1 = s.particles.force[index_of(s, id)],
               f2 = same.particles.force[index_of(same, id)];
    const Vec3 t1 = s.particles.torque[index_of(s, id)],
               t2 = same.particles.torque[index_of(same, id)];
    EXPECT_LE(norm(f1 - f2), 1e-12 * norm(f2)) << "force on " << id;
    EXPECT_LE(norm(t1 - t2), 1e-12 * norm(t2) + 1e-30) << "torque on " << id;
  }
  // and the runs go on together
  for (int step = 0; step < 200; ++step) {
    if (step % 10 == 0) s.rebuild_neighbors(true);
    s.advance();
    same.advance();
  }
  for (std::uint32_t id : {0u, 1u}) {
    const Vec3 f1 = s.particles.force[index_of(s, id)],
               f2 = same.particles.force[index_of(same, id)];
    EXPECT_LE(norm(f1 - f2), 1e-9 * norm(f2)) << "force on " << id;
  }
}
