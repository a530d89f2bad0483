// Formation of capillary bridges (thesis 2.2, SPEC.md section 3 "Formation"), volumes worked by
// hand. Table 1 beads r_p = 1.25 mm, beta = 0.6: V_max = 0.6 r_p^3 = 1171.875 nl.
//   V = V_f,i + V_f,j;  V = 0: an empty contact (was_in_contact, no bridge, no force);
//   V <= V_max: V_b = V, both films emptied;
//   V > V_max: V_b = V_max, i gives V_max V_f,i / V, j gives V_max V_f,j / V.
//   Unequal radii: V_max = beta (2 r_i r_j / (r_i + r_j))^3.
//   Wall bridge: drawn from the particle's film alone, V_max = beta r_i^3; never with a wall
//   whose `bridges` is false.
#include <gtest/gtest.h>

#include "scene.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

const double v_max = 0.6 * r_p * r_p * r_p;  // 1171.875 nl
constexpr double tol = 1e-12 * 1e-9;         // 1e-12 relative of a nanolitre-scale volume

// Two beads touching along x, films given; after the first bridge stage.
System formed_pair(double film_i, double film_j, double ri = r_p, double rj = r_p) {
  System s = make_scene(scene_config(), {{0, {-ri + 5e-9, 0, 0}, {}, {}, ri, film_i},
                                         {1, {rj - 5e-9, 0, 0}, {}, {}, rj, film_j}});
  const double before = s.liquid_total();
  s.bridge_stage();
  EXPECT_TRUE(pair_record(s, 0, 1).was_in_contact);
  EXPECT_LE(rel(s.liquid_total(), before), 1e-15);
  return s;
}

}  // namespace

TEST(BridgeFormation, EqualFilmsBelowVmaxAllLiquidMoves) {
  const System s = formed_pair(300 * nl, 300 * nl);
  EXPECT_NEAR(bridge_volume(s, 0, 1), 600 * nl, tol);
  EXPECT_EQ(film(s, 0), 0.0);
  EXPECT_EQ(film(s, 1), 0.0);
}

TEST(BridgeFormation, EqualFilmsOfTable1AboveVmax) {
  // V_f = 4 ml / 6112 = 654.45 nl each, V = 1308.9 nl > V_max: each gives V_max / 2
  const double vf = 4e-6 / 6112.0;
  const System s = formed_pair(vf, vf);
  EXPECT_NEAR(bridge_volume(s, 0, 1), 1171.875 * nl, tol);
  EXPECT_NEAR(film(s, 0), vf - 585.9375 * nl, tol);  // 68.513 nl
  EXPECT_NEAR(film(s, 1), vf - 585.9375 * nl, tol);
}

TEST(BridgeFormation, UnequalFilmsAboveVmaxDrawInProportion) {
  // 1000 + 500 = 1500 nl > V_max: i gives 1171.875 * 2/3 = 781.25 nl, j gives 390.625 nl
  const System s = formed_pair(1000 * nl, 500 * nl);
  EXPECT_NEAR(bridge_volume(s, 0, 1), 1171.875 * nl, tol);
  EXPECT_NEAR(film(s, 0), 218.75 * nl, tol);
  EXPECT_NEAR(film(s, 1), 109.375 * nl, tol);
  // the other way round: the draw follows the films, not the ids
  const System t = formed_pair(500 * nl, 1000 * nl);
  EXPECT_NEAR(film(t, 0), 109.375 * nl, tol);
  EXPECT_NEAR(film(t, 1), 218.75 * nl, tol);
}

TEST(BridgeFormation, UnequalFilmsBelowVmaxAllLiquidMoves) {
  const System s = formed_pair(700 * nl, 100 * nl);
  EXPECT_NEAR(bridge_volume(s, 0, 1), 800 * nl, tol);
  EXPECT_EQ(film(s, 0), 0.0);
  EXPECT_EQ(film(s, 1), 0.0);
  const System t = formed_pair(0.0, 400 * nl);  // one dry bead
  EXPECT_NEAR(bridge_volume(t, 0, 1), 400 * nl, tol);
  EXPECT_EQ(film(t, 1), 0.0);
}

TEST(BridgeFormation, UnequalRadiiUsePairRadiusForVmax) {
  // r_i = 1 mm, r_j = 2 mm: r = 4/3 mm, V_max = 0.6 (4/3 mm)^3 = 1422.22 nl; equal films halve it
  const double vmax = 0.6 * std::pow(4.0 / 3.0 * 1e-3, 3);
  const System s = formed_pair(1000 * nl, 1000 * nl, 1e-3, 2e-3);
  EXPECT_NEAR(bridge_volume(s, 0, 1), vmax, tol);
  EXPECT_NEAR(film(s, 0), 1000 * nl - 0.5 * vmax, tol);  // 288.89 nl
  EXPECT_NEAR(film(s, 1), 1000 * nl - 0.5 * vmax, tol);
}

TEST(BridgeFormation, BothFilmsEmptyGiveAnEmptyContact) {
  System s = formed_pair(0.0, 0.0);
  const ContactRecord r = pair_record(s, 0, 1);
  EXPECT_TRUE(r.was_in_contact);
  EXPECT_EQ(r.bridge_volume, 0.0);
  s.compute_forces();
  const auto k = static_cast<std::size_t>(pair_of(s, 0, 1));
  EXPECT_EQ(s.pairs.capillary_force[k], 0.0);
  const Diagnostics d = s.diagnostics();
  EXPECT_EQ(d.bridges, 0);
  EXPECT_EQ(d.empty_contacts, 1);
  // no force but the elastic one: particle 0 (at -x) is pushed along -x by f_n
  EXPECT_LE(rel(-s.particles.force[index_of(s, 0)].x, s.pairs.normal_force[k]), 1e-14);
}

TEST(BridgeFormation, WallBridgeDrawsOnlyOnTheParticle) {
  const Config c = scene_config(plane_wall("floor", {0, 0, 0}, {0, 1, 0}, true));
  // bead 0 on the floor; bead 1 beside it, 0.1 mm away (in the list, not touching), wet
  for (auto [vf, v_b, left] :
       {std::tuple{500 * nl, 500 * nl, 0.0}, {2000 * nl, 1171.875 * nl, 828.125 * nl}}) {
    System s = make_scene(c, {{0, {0, r_p - 5e-9, 0}, {}, {}, r_p, vf},
                              {1, {2 * r_p + 1e-4, r_p + 1e-3, 0}, {}, {}, r_p, 300 * nl}});
    s.bridge_stage();
    const ContactRecord& w = s.wall_table.record[wall_slot(s, 0, 0)];
    EXPECT_TRUE(w.was_in_contact);
    EXPECT_NEAR(w.bridge_volume, v_b, tol) << "film " << vf;
    EXPECT_NEAR(film(s, 0), left, tol) << "film " << vf;
    EXPECT_EQ(film(s, 1), 300 * nl);  // untouched
    // bead 1 is 1 mm above the floor, beyond the skin: no record with the floor at all
    EXPECT_LT(s.wall_table.find(static_cast<std::uint32_t>(index_of(s, 1)), 0), 0);
  }
}

TEST(BridgeFormation, NeverWithAWallWithoutBridges) {
  // a wet bead resting on a `bridges = false` floor under gravity for 20 ms, next to a bridging
  // side wall it does not touch
  const Config c = scene_config(plane_wall("floor", {0, 0, 0}, {0, 1, 0}, false) +
                                    plane_wall("side", {-1e-3, 0, 0}, {1, 0, 0}, true),
                                {"simulation.gravity=[0.0, -9.81, 0.0]"});
  System s = make_scene(c, {{0, {2 * r_p, r_p - 2.2e-10, 0}, {}, {}, r_p, 500 * nl}});  // at rest
  int touching = 0;
  for (int step = 0; step < 8000; ++step) {
    s.advance();
    const std::size_t slot = wall_slot(s, 0, 0);
    touching += s.wall_table.gap[slot] < 0.0;
    ASSERT_FALSE(s.wall_table.record[slot].was_in_contact) << "step " << step;
    ASSERT_EQ(s.wall_table.record[slot].bridge_volume, 0.0);
    ASSERT_EQ(s.wall_table.capillary_force[slot], 0.0);
  }
  EXPECT_GT(touching, 7000);
  EXPECT_EQ(film(s, 0), 500 * nl);
}
