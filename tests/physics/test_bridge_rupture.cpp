// Rupture of capillary bridges with liquid redistribution (thesis 2.3, Figure 3, Appendix A;
// SPEC.md section 3 "Rupture"), volumes worked by hand. V_max = 0.6 r_p^3 = 1171.875 nl.
// A ruptured pair bridge V gives h = V/2 to each bead X; with n_X other bridges to particles,
// each gets C_D h / n_X (capped at V_max; overflow to X's film, never to other bridges) and
// X's film gets (1 - C_D) h; with n_X = 0 the film gets h. A ruptured wall bridge gives all of
// its V_b to the bead, C_D of it shared over the bead's other bridges (wall bridges included).
// Which bridges count: V_b > 0, plus (count_empty_contacts = true, the thesis' altered rule)
// empty contacts; Figure 3: A-B breaks while B-D is an empty contact, which then becomes a
// bridge of C_D V/2 and pulls with F_max.
//
// Scene for the n = 0, 1, 3 cases: X (id 0) at the origin, Y (id 1) at +x, Z_k (ids 2, 3, 4) at
// -x, +y, -y, all touching X and nothing else. Films X 0, Y 400 nl, Z 100 nl: the first bridge
// stage forms X-Y = 400 nl and X-Z = 100 nl each; then Y is pulled 2 mm away (> S_c = 1.13 mm).
#include <gtest/gtest.h>
#include <omp.h>

#include "scene.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

const double v_max = 0.6 * r_p * r_p * r_p;
constexpr double tol = 1e-12 * 1e-9;
const double theta = 61.5 * pi / 180.0;

System star(int n_other, double cd, const std::vector<double>& z_films = {},
            bool count_empty = true, double y_film = 400 * nl) {
  const Config c = scene_config(
      "", {fmt::format("liquid.distribution_coefficient={}", cd),
           std::string("liquid.count_empty_contacts=") + (count_empty ? "true" : "false")});
  const double t = 2 * r_p - 1e-8;
  const Vec3 spots[3] = {{-t, 0, 0}, {0, t, 0}, {0, -t, 0}};
  std::vector<Ball> balls = {{0, {0, 0, 0}, {}, {}, r_p, 0.0}, {1, {t, 0, 0}, {}, {}, r_p, y_film}};
  for (int z = 0; z < n_other; ++z)
    balls.push_back({static_cast<std::uint32_t>(2 + z),
                     spots[z],
                     {},
                     {},
                     r_p,
                     z_films.empty() ? 100 * nl : z_films[static_cast<std::size_t>(z)]});
  System s = make_scene(c, balls);
  s.bridge_stage();
  EXPECT_NEAR(bridge_volume(s, 0, 1), y_film, tol);
  return s;
}

void pull_y_away(System& s) {
  position(s, 1) = {2 * r_p + 2e-3, 0, 0};
  const double before = s.liquid_total();
  forces_and_bridges(s);
  EXPECT_EQ(bridge_volume(s, 0, 1), 0.0);
  EXPECT_FALSE(pair_record(s, 0, 1).was_in_contact);
  EXPECT_LE(rel(s.liquid_total(), before), 1e-15);
}

struct Case {
  int n;
  double cd;
  double film_x;  // [nl]
  double z_each;  // [nl]
};

}  // namespace

TEST(BridgeRupture, ZeroOneAndThreeOtherBridgesForEachDistributionCoefficient) {
  // h = 200 nl to X and to Y (Y has no other bridge: its film gets all 200 nl)
  const Case cases[] = {
      {0, 0.0, 200, 0},
      {0, 0.5, 200, 0},
      {0, 1.0, 200, 0},
      {1, 0.0, 200, 100},
      {1, 0.5, 100, 200},
      {1, 1.0, 0, 300},
      {3, 0.0, 200, 100},
      {3, 0.5, 100, 100 + 100.0 / 3},
      {3, 1.0, 0, 100 + 200.0 / 3},
  };
  for (const Case& c : cases) {
    System s = star(c.n, c.cd);
    pull_y_away(s);
    SCOPED_TRACE(fmt::format("n = {}, C_D = {}", c.n, c.cd));
    EXPECT_NEAR(film(s, 0), c.film_x * nl, tol);
    EXPECT_NEAR(film(s, 1), 200 * nl, tol);
    for (int z = 0; z < c.n; ++z) {
      const auto id = static_cast<std::uint32_t>(2 + z);
      EXPECT_NEAR(bridge_volume(s, 0, id), c.z_each * nl, tol) << "bridge X-Z" << z;
      EXPECT_EQ(film(s, id), 0.0);
    }
  }
}

// A film is a volume, never below zero. With C_D = 1 the h = V/2 that X receives goes to its
// three other bridges, none to its film, and h/3 + h/3 + h/3 rounds above h for V = 230 nl (by
// 1.3e-26 m^3): X's film stays 0, as by hand, where it went that much below 0 before (and a
// checkpoint holding it could not be resumed: a C_D = 1 study point failed so).
TEST(BridgeRupture, FilmWhoseSharesRoundAboveTheRuptureVolumeStaysZero) {
  const double h = 0.5 * (230 * nl), q = h / 3.0;
  ASSERT_GT(q + q + q, h);  // (the rounding this case is about)
  System s = star(3, 1.0, {}, true, 230 * nl);
  pull_y_away(s);
  EXPECT_EQ(film(s, 0), 0.0);
  EXPECT_EQ(film(s, 1), h);  // Y has no other bridge: all of its h
  for (std::uint32_t id = 2; id < 5; ++id) EXPECT_NEAR(bridge_volume(s, 0, id), 100 * nl + q, tol);
}

// The rupture counts of the analysis (Particles::ruptures): one for each of the two particles
// of a ruptured pair bridge with liquid, none for the others; an empty contact (V_b = 0) that
// ends and a wall bridge that ruptures move no liquid between particles and count nothing.
TEST(BridgeRupture, EachRupturedPairBridgeCountsOnceForBothOfItsParticles) {
  System s = star(3, 0.5, {100 * nl, 100 * nl, 0.0});  // Z_3 dry: X-Z_3 an empty contact
  for (std::uint32_t id = 0; id < 5; ++id) EXPECT_EQ(s.particles.ruptures[index_of(s, id)], 0u);
  ASSERT_TRUE(pair_record(s, 0, 4).was_in_contact);
  position(s, 4) = {0, -(2 * r_p + 2e-3), 0};  // the empty contact X-Z_3 ends
  forces_and_bridges(s);
  ASSERT_FALSE(pair_record(s, 0, 4).was_in_contact);
  pull_y_away(s);
  const std::uint32_t expected[5] = {1, 1, 0, 0, 0};
  for (std::uint32_t id = 0; id < 5; ++id) {
    EXPECT_EQ(s.particles.ruptures[index_of(s, id)], expected[id]) << "particle " << id;
    // h = V_b/2 = 200 nl released to each of X and Y
    EXPECT_EQ(s.particles.released_liquid[index_of(s, id)], expected[id] * 200 * nl);
  }

  const Config c = scene_config(plane_wall("floor", {0, 0, 0}, {0, 1, 0}, true, 0.25));
  System w = make_scene(c, {{0, {0, r_p - 5e-9, 0}, {}, {}, r_p, 300 * nl}});
  w.bridge_stage();
  ASSERT_GT(w.wall_table.record[wall_slot(w, 0, 0)].bridge_volume, 0.0);
  position(w, 0).y += 3e-3;
  forces_and_bridges(w);
  ASSERT_EQ(w.wall_table.record[wall_slot(w, 0, 0)].bridge_volume, 0.0);
  EXPECT_EQ(w.particles.ruptures[0], 0u);
  EXPECT_EQ(w.particles.released_liquid[0], 0.0);
}

TEST(BridgeRupture, ReceivingBridgeAtVmaxOverflowsToTheFilm) {
  {
    // Z1 30 nl short of V_max, Z2 100 nl, C_D = 0.5: q = 50 nl each; Z1 takes 30, 20 overflow
    System s = star(2, 0.5, {v_max - 30 * nl, 100 * nl});
    pull_y_away(s);
    EXPECT_NEAR(bridge_volume(s, 0, 2), v_max, tol);
    EXPECT_NEAR(bridge_volume(s, 0, 3), 150 * nl, tol);  // no cascade of the overflow
    EXPECT_NEAR(film(s, 0), (100 + 20) * nl, tol);
    EXPECT_NEAR(film(s, 1), 200 * nl, tol);
  }
  {
    // Z1 full, C_D = 1: q = 100 nl each; Z1 takes nothing, all 100 nl to X's film
    System s = star(2, 1.0, {v_max, 100 * nl});
    pull_y_away(s);
    EXPECT_NEAR(bridge_volume(s, 0, 2), v_max, tol);
    EXPECT_NEAR(bridge_volume(s, 0, 3), 200 * nl, tol);
    EXPECT_NEAR(film(s, 0), 100 * nl, tol);
  }
}

TEST(BridgeRupture, OriginalRuleCountsOnlyFilledBridges) {
  // X-Z2 is an empty contact (Z2 dry): with count_empty_contacts = false only X-Z1 counts
  System s = star(2, 1.0, {100 * nl, 0.0}, false);
  EXPECT_TRUE(pair_record(s, 0, 3).was_in_contact);
  pull_y_away(s);
  EXPECT_NEAR(bridge_volume(s, 0, 2), 300 * nl, tol);
  EXPECT_EQ(bridge_volume(s, 0, 3), 0.0);
  EXPECT_NEAR(film(s, 0), 0.0, tol);
  // the altered rule: both count, 100 nl each
  System t = star(2, 1.0, {100 * nl, 0.0}, true);
  pull_y_away(t);
  EXPECT_NEAR(bridge_volume(t, 0, 2), 200 * nl, tol);
  EXPECT_NEAR(bridge_volume(t, 0, 3), 100 * nl, tol);
}

TEST(BridgeRupture, Figure3EmptyContactReceivesLiquidUnderAlteredRule) {
  // A (id 0) - B (id 1) bridge of 400 nl; B - D (id 2) an empty contact (both dry)
  const double f_max = 2.0 * pi * r_p * 0.038 * std::cos(theta);
  for (bool count_empty : {false, true})
    for (double cd : {0.5, 1.0}) {
      SCOPED_TRACE(fmt::format("count_empty_contacts = {}, C_D = {}", count_empty, cd));
      const Config c = scene_config(
          "", {fmt::format("liquid.distribution_coefficient={}", cd),
               std::string("liquid.count_empty_contacts=") + (count_empty ? "true" : "false")});
      const double t = 2 * r_p - 1e-8;
      System s = make_scene(c, {{0, {-t, 0, 0}, {}, {}, r_p, 400 * nl},
                                {1, {0, 0, 0}, {}, {}, r_p, 0.0},
                                {2, {0, t, 0}, {}, {}, r_p, 0.0}});
      s.bridge_stage();
      ASSERT_NEAR(bridge_volume(s, 0, 1), 400 * nl, tol);
      ASSERT_TRUE(pair_record(s, 1, 2).was_in_contact);
      ASSERT_EQ(bridge_volume(s, 1, 2), 0.0);
      position(s, 0) = {-2 * r_p - 2e-3, 0, 0};
      forces_and_bridges(s);
      EXPECT_EQ(bridge_volume(s, 0, 1), 0.0);
      EXPECT_NEAR(film(s, 0), 200 * nl, tol);
      const double to_bd = count_empty ? cd * 200 * nl : 0.0;  // C_D V/2 with n = 1
      EXPECT_NEAR(bridge_volume(s, 1, 2), to_bd, tol);
      EXPECT_NEAR(film(s, 1), 200 * nl - to_bd, tol);
      EXPECT_EQ(film(s, 2), 0.0);
      // and the new bridge pulls B and D together with F_max (they touch)
      s.compute_forces();
      const auto k = static_cast<std::size_t>(pair_of(s, 1, 2));
      EXPECT_NEAR(s.pairs.capillary_force[k], count_empty ? f_max : 0.0, 1e-12 * f_max);
      // D sits above B: its force along +y is f_n - F_cap
      EXPECT_NEAR(s.particles.force[index_of(s, 2)].y,
                  s.pairs.normal_force[k] - (count_empty ? f_max : 0.0), 1e-12 * f_max);
    }
}

TEST(BridgeRupture, WallBridgeReturnsEverythingToTheParticle) {
  // bead P (id 1) on a bridging floor with a 300 nl wall bridge, bead Q (id 0) on top of it with a
  // 100 nl bridge P-Q. Lifting both 3 mm (> S_c,wall = 1.17 mm) breaks the wall bridge:
  // C_D = 0.5 of 300 nl goes to P's other bridge P-Q (n = 1), the rest to P's film.
  const Config c = scene_config(plane_wall("floor", {0, 0, 0}, {0, 1, 0}, true, 0.25));
  System s = make_scene(c, {{0, {0, 10e-3, 0}, {}, {}, r_p, 100 * nl},
                            {1, {0, r_p - 5e-9, 0}, {}, {}, r_p, 300 * nl}});
  s.bridge_stage();
  ASSERT_NEAR(s.wall_table.record[wall_slot(s, 1, 0)].bridge_volume, 300 * nl, tol);
  position(s, 0) = {0, 3 * r_p - 1e-8, 0};  // Q onto P
  forces_and_bridges(s, true);
  ASSERT_NEAR(bridge_volume(s, 0, 1), 100 * nl, tol);
  ASSERT_EQ(film(s, 0), 0.0);
  ASSERT_EQ(film(s, 1), 0.0);
  const double theta_w = std::acos(0.25 * std::cos(theta) / 2.0);
  EXPECT_NEAR(s.wall_table.record[wall_slot(s, 1, 0)].rupture_distance,
              (1 + 0.5 * theta_w) * std::cbrt(300 * nl), 1e-15);
  position(s, 0).y += 3e-3;
  position(s, 1).y += 3e-3;
  forces_and_bridges(s);
  const ContactRecord& w = s.wall_table.record[wall_slot(s, 1, 0)];
  EXPECT_EQ(w.bridge_volume, 0.0);
  EXPECT_FALSE(w.was_in_contact);
  EXPECT_NEAR(bridge_volume(s, 0, 1), 250 * nl, tol);
  EXPECT_NEAR(film(s, 1), 150 * nl, tol);
  EXPECT_EQ(film(s, 0), 0.0);
  EXPECT_NEAR(s.liquid_total(), 400 * nl, tol);
}

TEST(BridgeRupture, PairRuptureDoesNotFeedWallBridges) {
  // same start; now Q is pulled off P: P's only other bridge is to the wall, which does not
  // count for a particle-particle rupture (n_P = 0): P's film gets h = 50 nl
  const Config c = scene_config(plane_wall("floor", {0, 0, 0}, {0, 1, 0}, true, 0.25));
  System s = make_scene(c, {{0, {0, 10e-3, 0}, {}, {}, r_p, 100 * nl},
                            {1, {0, r_p - 5e-9, 0}, {}, {}, r_p, 300 * nl}});
  s.bridge_stage();
  position(s, 0) = {0, 3 * r_p - 1e-8, 0};
  forces_and_bridges(s, true);
  ASSERT_NEAR(bridge_volume(s, 0, 1), 100 * nl, tol);
  position(s, 0).y += 2e-3;
  forces_and_bridges(s);
  EXPECT_EQ(bridge_volume(s, 0, 1), 0.0);
  EXPECT_NEAR(s.wall_table.record[wall_slot(s, 1, 0)].bridge_volume, 300 * nl, tol);
  EXPECT_NEAR(film(s, 1), 50 * nl, tol);
  EXPECT_NEAR(film(s, 0), 50 * nl, tol);
}

TEST(BridgeRupture, WallBridgeRuptureFeedsAnotherWallBridgeUpToVmax) {
  // a bead in the corner of a bridging floor (wall 0) and side wall (wall 1), film 1500 nl:
  // the floor bridge takes V_max = 1171.875 nl, the side bridge the remaining 328.125 nl.
  // Lifting the bead 3 mm along the side wall breaks the floor bridge:
  //   C_D = 0.5: 585.9375 nl to the side bridge (-> 914.0625 nl), 585.9375 nl to the film
  //   C_D = 1:   the side bridge fills to V_max (takes 843.75 nl), 328.125 nl overflow to the film
  for (auto [cd, side, film_after] :
       {std::tuple{0.5, 914.0625, 585.9375}, {1.0, 1171.875, 328.125}}) {
    const Config c = scene_config(plane_wall("floor", {0, 0, 0}, {0, 1, 0}, true) +
                                      plane_wall("side", {0, 0, 0}, {1, 0, 0}, true),
                                  {fmt::format("liquid.distribution_coefficient={}", cd)});
    System s = make_scene(c, {{0, {r_p - 5e-9, r_p - 5e-9, 0}, {}, {}, r_p, 1500 * nl}});
    s.bridge_stage();
    ASSERT_NEAR(s.wall_table.record[wall_slot(s, 0, 0)].bridge_volume, 1171.875 * nl, tol);
    ASSERT_NEAR(s.wall_table.record[wall_slot(s, 0, 1)].bridge_volume, 328.125 * nl, tol);
    position(s, 0).y += 3e-3;
    forces_and_bridges(s);
    EXPECT_EQ(s.wall_table.record[wall_slot(s, 0, 0)].bridge_volume, 0.0) << "C_D " << cd;
    EXPECT_NEAR(s.wall_table.record[wall_slot(s, 0, 1)].bridge_volume, side * nl, tol) << cd;
    EXPECT_NEAR(film(s, 0), film_after * nl, tol) << "C_D " << cd;
  }
}

// Two ruptures at one bead in the same step are served in the order of (smaller id, larger id),
// also when the bridge stage finds its events on two threads, each in its own part of the pair
// table, and merges them. X (id 0) holds bridges to a bead at +x (400 nl) and one at -x
// (100 nl); both are pulled away at once (C_D = 0.5, no other bridges, V_max not reached):
//   the 400 nl bridge first: X shares 100 nl into the other bridge (now 200), 100 to its film;
//     then that one gives 100 each: films X 200, +x bead 200, -x bead 100;
//   the 100 nl bridge first: X shares 25 into the other (now 425), 25 to its film; then 212.5
//     each: films X 237.5, +x bead 212.5, -x bead 50.
// The ids of the two outer beads are swapped between the runs, so that one of them has the pair
// served first in the second part of the table.
TEST(BridgeRupture, SimultaneousRupturesServedInIdOrderOnTwoThreads) {
  for (const bool plus_first : {true, false}) {
    const std::uint32_t plus = plus_first ? 1 : 2, minus = plus_first ? 2 : 1;
    const Config c = scene_config("", {"liquid.distribution_coefficient=0.5"});
    const double t = 2 * r_p - 1e-8;
    System s = make_scene(c, {{0, {0, 0, 0}, {}, {}, r_p, 0.0},
                              {plus, {t, 0, 0}, {}, {}, r_p, 400 * nl},
                              {minus, {-t, 0, 0}, {}, {}, r_p, 100 * nl}});
    s.bridge_parallel_from = 0;  // events found by two threads, merged
    const int before = omp_get_max_threads();
    omp_set_num_threads(2);
    s.bridge_stage();
    ASSERT_NEAR(bridge_volume(s, 0, plus), 400 * nl, tol);
    ASSERT_NEAR(bridge_volume(s, 0, minus), 100 * nl, tol);
    position(s, plus) = {2 * r_p + 2e-3, 0, 0};
    position(s, minus) = {-2 * r_p - 2e-3, 0, 0};
    forces_and_bridges(s);
    omp_set_num_threads(before);
    EXPECT_EQ(bridge_volume(s, 0, plus), 0.0);
    EXPECT_EQ(bridge_volume(s, 0, minus), 0.0);
    const std::string what = plus_first ? "+x bead served first" : "-x bead served first";
    if (plus_first) {
      EXPECT_NEAR(film(s, 0), 200 * nl, tol) << what;
      EXPECT_NEAR(film(s, plus), 200 * nl, tol) << what;
      EXPECT_NEAR(film(s, minus), 100 * nl, tol) << what;
    } else {
      EXPECT_NEAR(film(s, 0), 237.5 * nl, tol) << what;
      EXPECT_NEAR(film(s, plus), 212.5 * nl, tol) << what;
      EXPECT_NEAR(film(s, minus), 50 * nl, tol) << what;
    }
  }
}
