// The thesis' liquid-migration rule (liquid/migration_thesis.hpp; thesis 2.2, 2.3, Figure 1,
// Appendix A; SPEC section 3) on volumes worked by hand, through the registry's dispatchers
// (liquid/migration_rules.hpp) as the bridge stage calls them.
// Formation: V = V_f,i + V_f,j; V <= V_max: V_b = V, films emptied; V > V_max: V_b = V_max, each
// film gives V_max V_f / V. Rupture: each particle gets h = V_b / 2 (a wall bridge: h = V_b),
// shares C_D h evenly over its n other bridges (each capped at V_max), the film gets (1 - C_D) h
// plus what the caps left. Volumes in nl (1 nl = 1e-12 m^3); V_max = 900 nl unless said.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "wetdem/liquid/migration_rules.hpp"

using namespace wetdem;

namespace {

constexpr double nl = 1e-12;        // [m^3]
constexpr double tol = 1e-9 * nl;   // far below any volume here, far above round-off
constexpr double v_max = 900 * nl;  // an absolute V_max, for round numbers

MigrationRule thesis(double cd = 0.5, bool count_empty = true) {
  MigrationRule r;
  r.kind = 0;
  r.distribution_coefficient = cd;
  r.count_empty_contacts = count_empty;
  return r;
}

}  // namespace

TEST(MigrationRule, TheThesisRuleIsTheOneChoice) {
  EXPECT_EQ(migration_rule_names(), std::vector<std::string>{"thesis"});
  EXPECT_EQ(MigrationRule{}.kind, 0);
  EXPECT_EQ(MigrationRule{}.distribution_coefficient, 0.5);  // the thesis' C_D
  EXPECT_TRUE(MigrationRule{}.count_empty_contacts);         // the altered rule
}

TEST(MigrationRule, FormationUnderMaxTakesBothFilms) {
  // V = 300 + 500 = 800 nl <= 900 nl: V_b = 800 nl, both films emptied
  const PairFormation f = form_pair_bridge(thesis(), 300 * nl, 500 * nl, v_max);
  EXPECT_TRUE(f.bridge);
  EXPECT_NEAR(f.bridge_volume, 800 * nl, tol);
  EXPECT_EQ(f.film_i, 0.0);
  EXPECT_EQ(f.film_j, 0.0);
  // V exactly V_max: still all of it (V <= V_max)
  const PairFormation g = form_pair_bridge(thesis(), 400 * nl, 500 * nl, v_max);
  EXPECT_NEAR(g.bridge_volume, 900 * nl, tol);
  EXPECT_EQ(g.film_i, 0.0);
  EXPECT_EQ(g.film_j, 0.0);
}

TEST(MigrationRule, FormationOverMaxDrawsInProportion) {
  // V = 600 + 1200 = 1800 nl > 900 nl: V_b = 900 nl; i gives 900 * 600/1800 = 300 nl (film
  // 600 - 300 = 300 nl), j gives 900 * 1200/1800 = 600 nl (film 1200 - 600 = 600 nl)
  const PairFormation f = form_pair_bridge(thesis(), 600 * nl, 1200 * nl, v_max);
  EXPECT_TRUE(f.bridge);
  EXPECT_NEAR(f.bridge_volume, 900 * nl, tol);
  EXPECT_NEAR(f.film_i, 300 * nl, tol);
  EXPECT_NEAR(f.film_j, 600 * nl, tol);
  // one film empty: V = 0 + 1000 nl; i gives 0, j gives all 900 nl, keeps 100 nl
  const PairFormation g = form_pair_bridge(thesis(), 0.0, 1000 * nl, v_max);
  EXPECT_NEAR(g.bridge_volume, 900 * nl, tol);
  EXPECT_EQ(g.film_i, 0.0);
  EXPECT_NEAR(g.film_j, 100 * nl, tol);
}

TEST(MigrationRule, FormationWithoutLiquidIsAnEmptyContact) {
  const PairFormation f = form_pair_bridge(thesis(), 0.0, 0.0, v_max);
  EXPECT_FALSE(f.bridge);
  EXPECT_EQ(f.bridge_volume, 0.0);
  const WallFormation w = form_wall_bridge(thesis(), 0.0, v_max);
  EXPECT_FALSE(w.bridge);
  EXPECT_EQ(w.bridge_volume, 0.0);
}

TEST(MigrationRule, WallFormationDrawsOnTheParticlesFilmAlone) {
  // film 1000 nl > V_max 900 nl: V_b = 900 nl, film 100 nl
  const WallFormation a = form_wall_bridge(thesis(), 1000 * nl, v_max);
  EXPECT_TRUE(a.bridge);
  EXPECT_NEAR(a.bridge_volume, 900 * nl, tol);
  EXPECT_NEAR(a.film, 100 * nl, tol);
  // film 200 nl <= V_max: all of it, film 0
  const WallFormation b = form_wall_bridge(thesis(), 200 * nl, v_max);
  EXPECT_NEAR(b.bridge_volume, 200 * nl, tol);
  EXPECT_EQ(b.film, 0.0);
}

TEST(MigrationRule, RuptureHalvesThePairBridge) {
  // V_b = 600 nl: h = 300 nl to each particle
  EXPECT_NEAR(pair_rupture_release(thesis(), 600 * nl), 300 * nl, tol);
  // a pair rupture shares over bridges to particles only
  EXPECT_FALSE(shares_with_wall_bridges(thesis(), false));
}

TEST(MigrationRule, RuptureWithNoOtherBridgeGoesToTheFilm) {
  // n = 0, h = 300 nl, C_D = 0.5: no bridge takes C_D h = 150 nl (all overflow); the film
  // 100 nl gets (1 - 0.5) 300 + 150 = 300 nl: 400 nl, all of h
  std::vector<ShareReceiver> none;
  const ParticleRelease r = release_to_particle(thesis(0.5), 100 * nl, 300 * nl, none);
  EXPECT_NEAR(r.overflow, 150 * nl, tol);
  EXPECT_NEAR(r.film, 400 * nl, tol);
  // C_D = 1: the same, all of h to the film
  EXPECT_NEAR(release_to_particle(thesis(1.0), 100 * nl, 300 * nl, none).film, 400 * nl, tol);
}

TEST(MigrationRule, RuptureSharesEvenlyOverTwoBridges) {
  // n = 2, h = 300 nl, C_D = 0.5: q = 0.5 * 300 / 2 = 75 nl each: 200 -> 275 nl, 400 -> 475 nl
  // (both under V_max 900 nl); the film 100 nl gets (1 - 0.5) 300 = 150 nl: 250 nl
  std::vector<ShareReceiver> b = {{200 * nl, v_max, false}, {400 * nl, v_max, false}};
  const ParticleRelease r = release_to_particle(thesis(0.5), 100 * nl, 300 * nl, b);
  EXPECT_NEAR(b[0].bridge_volume, 275 * nl, tol);
  EXPECT_NEAR(b[1].bridge_volume, 475 * nl, tol);
  EXPECT_TRUE(b[0].grown);
  EXPECT_TRUE(b[1].grown);
  EXPECT_NEAR(r.overflow, 0.0, tol);
  EXPECT_NEAR(r.film, 250 * nl, tol);
  // liquid kept: 100 + 300 + 200 + 400 = 1000 nl = 250 + 275 + 475
  EXPECT_NEAR(r.film + b[0].bridge_volume + b[1].bridge_volume, 1000 * nl, tol);
}

TEST(MigrationRule, RuptureCappedAtMaxOverflowsToTheFilm) {
  // V_b = 800 nl: h = 400 nl, C_D = 0.5: C_D h = 200 nl, n = 3: q = 200/3 nl each.
  // A at 880 nl takes 900 - 880 = 20 nl (capped), B at 300 nl all 200/3 nl, C at V_max none;
  // overflow = 200 - 20 - 200/3 = 340/3 nl; the film 0 gets 200 + 340/3 = 940/3 nl
  const double h = pair_rupture_release(thesis(), 800 * nl);
  std::vector<ShareReceiver> b = {
      {880 * nl, v_max, false}, {300 * nl, v_max, false}, {900 * nl, v_max, false}};
  const ParticleRelease r = release_to_particle(thesis(0.5), 0.0, h, b);
  EXPECT_NEAR(b[0].bridge_volume, 900 * nl, tol);
  EXPECT_NEAR(b[1].bridge_volume, (300.0 + 200.0 / 3.0) * nl, tol);
  EXPECT_NEAR(b[2].bridge_volume, 900 * nl, tol);
  EXPECT_TRUE(b[0].grown);
  EXPECT_TRUE(b[1].grown);
  EXPECT_FALSE(b[2].grown);  // full: its volume is not touched
  EXPECT_NEAR(r.overflow, 340.0 / 3.0 * nl, tol);
  EXPECT_NEAR(r.film, 940.0 / 3.0 * nl, tol);
  // liquid kept: 400 + 880 + 300 + 900 = 2480 nl
  EXPECT_NEAR(r.film + b[0].bridge_volume + b[1].bridge_volume + b[2].bridge_volume, 2480 * nl,
              tol);
}

TEST(MigrationRule, AlteredRuleCountsAnEmptyContact) {
  // an empty contact: touching (was_in_contact), V_b = 0, between bodies that may form bridges
  const BridgeState empty{0.0, true, true};
  EXPECT_TRUE(counts_as_bridge(thesis(0.5, true), empty));    // altered rule
  EXPECT_FALSE(counts_as_bridge(thesis(0.5, false), empty));  // original rule: V_b > 0 only
  // a bridge counts under both; a separated record without liquid under neither; an empty
  // contact with a wall that forms no bridges never
  EXPECT_TRUE(counts_as_bridge(thesis(0.5, false), {100 * nl, true, true}));
  EXPECT_FALSE(counts_as_bridge(thesis(0.5, true), {0.0, false, true}));
  EXPECT_FALSE(counts_as_bridge(thesis(0.5, true), {0.0, true, false}));
  // Figure 3: B ruptures A-B (h = 300 nl, C_D = 0.5: 150 nl to share) with B-C a bridge of
  // 200 nl and B-D an empty contact. Altered: n = 2, q = 75 nl: B-D becomes a bridge of 75 nl,
  // B-C 275 nl. Original: n = 1, B-C gets all 150 nl: 350 nl. Film 0 + 150 nl either way.
  for (const bool altered : {true, false}) {
    const BridgeState bc{200 * nl, true, true}, bd{0.0, true, true};
    std::vector<ShareReceiver> b;
    for (const BridgeState& s : {bc, bd})
      if (counts_as_bridge(thesis(0.5, altered), s)) b.push_back({s.bridge_volume, v_max, false});
    const ParticleRelease r = release_to_particle(thesis(0.5, altered), 0.0, 300 * nl, b);
    EXPECT_NEAR(r.film, 150 * nl, tol);
    if (altered) {
      ASSERT_EQ(b.size(), 2u);
      EXPECT_NEAR(b[0].bridge_volume, 275 * nl, tol);
      EXPECT_NEAR(b[1].bridge_volume, 75 * nl, tol);
    } else {
      ASSERT_EQ(b.size(), 1u);
      EXPECT_NEAR(b[0].bridge_volume, 350 * nl, tol);
    }
  }
}

TEST(MigrationRule, WallBridgeRuptureReturnsAllToTheParticle) {
  // V_b = 400 nl at the wall: the particle gets all of it (the wall keeps nothing), and its
  // wall bridges are among the receivers
  const double h = wall_rupture_release(thesis(), 400 * nl);
  EXPECT_NEAR(h, 400 * nl, tol);
  EXPECT_TRUE(shares_with_wall_bridges(thesis(), true));
  // no other bridge: the film 100 nl gets all 400 nl: 500 nl
  std::vector<ShareReceiver> none;
  EXPECT_NEAR(release_to_particle(thesis(0.5), 100 * nl, h, none).film, 500 * nl, tol);
  // one other (wall) bridge of 100 nl: it gets C_D V_b = 200 nl (300 nl), the film
  // (1 - 0.5) 400 = 200 nl: 300 nl
  std::vector<ShareReceiver> one = {{100 * nl, v_max, false}};
  const ParticleRelease r = release_to_particle(thesis(0.5), 100 * nl, h, one);
  EXPECT_NEAR(one[0].bridge_volume, 300 * nl, tol);
  EXPECT_NEAR(r.film, 300 * nl, tol);
}

TEST(MigrationRule, FilmNeverGoesBelowZero) {
  // a film drawn whole can round an ulp below zero: the rule clamps it (ThesisMigration)
  EXPECT_EQ(ThesisMigration::film_after(1e-10, -1e-10 * (1.0 + 1e-15)), 0.0);
  EXPECT_EQ(ThesisMigration::film_after(3 * nl, 2 * nl), 3 * nl + 2 * nl);
}
