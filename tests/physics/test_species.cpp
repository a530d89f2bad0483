// Species of particles (scene/species.hpp): the mixed parameters of a glass-steel pair worked by
// hand from the mixing rules, a head-on glass-steel collision against the closed forms of the
// linear law with those parameters, a drum of two identical species in the bits of the
// one-species drum, and the refused inputs. The expected numbers are the formulas written out
// here, not the code's:
//   1/E* = (1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b,  1/G* = 2(2 - nu_a)(1 + nu_a)/E_a + (same, b)
//   r* = r_a r_b / (r_a + r_b),  m* = m_a m_b / (m_a + m_b),  x_ab = sqrt(x_a x_b) (e, mu)
//   linear law (thesis Eq. 10): k = 16/15 sqrt(r*) E* (15 m* v^2 / (16 sqrt(r*) E*))^(1/5),
//     gamma = sqrt(4 m* k / (1 + (pi / ln e)^2)), t_c = pi / sqrt(k/m* - (gamma / (2 m*))^2)
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "scene.hpp"
#include "support/messages.hpp"
#include "wetdem/core/error.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

// Table 1 glass (particles.* defaults) and a steel: E = 210 GPa, nu = 0.3, rho = 7800 kg/m^3,
// e = 0.8, mu_s = 0.25, mu_d = 0.2, mu_r = 0.02, theta = 60 deg.
const char* glass_and_steel = R"([[species]]
name = "glass"
[[species]]
name = "steel"
density = 7800.0
youngs_modulus = 2.1e11
poisson_ratio = 0.3
restitution = 0.8
friction_static = 0.25
friction_dynamic = 0.2
rolling_friction = 0.02
contact_angle = 60.0
)";

constexpr double e_glass = 6.4e10, nu_glass = 0.2, rho_glass = 2500.0;
constexpr double e_steel = 2.1e11, nu_steel = 0.3, rho_steel = 7800.0;
constexpr double e_wall = 1.2e10, nu_wall = 0.3;  // particle_wall.youngs_modulus, poisson_ratio

double mass(double rho, double r) {
  return rho * 4.0 / 3.0 * pi * r * r * r;
}
double youngs_star(double ya, double na, double yb, double nb) {
  return 1.0 / ((1.0 - na * na) / ya + (1.0 - nb * nb) / yb);
}
double shear_star(double ya, double na, double yb, double nb) {
  return 1.0 / (2.0 * (2.0 - na) * (1.0 + na) / ya + 2.0 * (2.0 - nb) * (1.0 + nb) / yb);
}
double stiffness_eq10(double e_star, double r_star, double m_star, double v) {
  const double s = std::sqrt(r_star) * e_star;
  return 16.0 / 15.0 * s * std::pow(15.0 * m_star * v * v / (16.0 * s), 0.2);
}
double damping_of(double k, double m_star, double e) {
  const double q = pi / std::log(e);
  return std::sqrt(4.0 * m_star * k / (1.0 + q * q));
}

// A scene of the species given (TOML) and the settings: scene.hpp's generic scene.
Config species_scene(const std::string& species, const std::vector<std::string>& sets) {
  return scene_config(species, sets);
}

// Two beads of the species given, head-on at v_rel along x, g0 apart, each with `film`.
System two_beads(const Config& c, std::uint32_t species_0, std::uint32_t species_1, double v_rel,
                 double g0 = 1e-8, double film = 0.0) {
  return make_scene(c,
                    {{0, {-r_p - 0.5 * g0, 0, 0}, {0.5 * v_rel, 0, 0}, {}, r_p, film, species_0},
                     {1, {r_p + 0.5 * g0, 0, 0}, {-0.5 * v_rel, 0, 0}, {}, r_p, film, species_1}});
}

}  // namespace

TEST(Species, GlassSteelPairGetsTheMixedParametersByHand) {
  const Model m = build_model(species_scene(glass_and_steel, {"particles.source=\"none\""}));
  ASSERT_EQ(m.species.size(), 2u);
  ASSERT_EQ(m.species_pairs.size(), 4u);
  ASSERT_EQ(m.species_walls.size(), 2u);
  const double r = r_p, v = 1.0;
  const double mg = mass(rho_glass, r), ms = mass(rho_steel, r);
  // glass-steel: (0, 1) and (1, 0) alike
  for (const std::size_t t : {1u, 2u}) {
    const ContactParams& p = m.species_pairs[t];
    const double es = youngs_star(e_glass, nu_glass, e_steel, nu_steel);
    const double r_star = r * r / (r + r), m_star = mg * ms / (mg + ms);
    const double k = stiffness_eq10(es, r_star, m_star, v);
    EXPECT_LT(rel(p.stiffness, k), 1e-12) << p.stiffness << " vs " << k;
    EXPECT_LT(rel(p.damping, damping_of(k, m_star, std::sqrt(0.9 * 0.8))), 1e-12);
    EXPECT_LT(rel(p.friction_static, std::sqrt(0.3 * 0.25)), 1e-15);
    EXPECT_LT(rel(p.friction_dynamic, std::sqrt(0.3 * 0.2)), 1e-15);
    EXPECT_EQ(p.rolling_friction, 0.0);  // sqrt(0 * 0.02)
    EXPECT_TRUE(p.rolling);              // on for every type, as steel-steel has it
    EXPECT_LT(rel(p.tangential_stiffness, 0.2857142857142857 * k), 1e-12);
  }
  // steel-steel: its own numbers
  const ContactParams& ss = m.species_pairs[3];
  const double k_ss =
      stiffness_eq10(youngs_star(e_steel, nu_steel, e_steel, nu_steel), 0.5 * r, 0.5 * ms, v);
  EXPECT_LT(rel(ss.stiffness, k_ss), 1e-12);
  EXPECT_LT(rel(ss.damping, damping_of(k_ss, 0.5 * ms, 0.8)), 1e-12);
  EXPECT_EQ(ss.friction_static, 0.25);
  EXPECT_EQ(ss.rolling_friction, 0.02);
  // glass-glass: the one-species run's numbers, to the bit
  const Model one = build_model(species_scene("", {"particles.source=\"none\""}));
  EXPECT_EQ(m.species_pairs[0].stiffness, one.particle_particle.stiffness);
  EXPECT_EQ(m.species_pairs[0].damping, one.particle_particle.damping);
  // steel at the wall: E* with the wall's material, the wall's restitution and friction
  const ContactParams& sw = m.species_walls[1];
  const double k_sw = stiffness_eq10(youngs_star(e_steel, nu_steel, e_wall, nu_wall), r, ms, v);
  EXPECT_LT(rel(sw.stiffness, k_sw), 1e-12);
  EXPECT_LT(rel(sw.damping, damping_of(k_sw, ms, 0.9)), 1e-12);
  EXPECT_EQ(sw.friction_static, 0.3);
  // Hertz-Mindlin: 4/3 E* and 8 G* of the pair
  const Model h = build_model(species_scene(
      glass_and_steel, {"particles.source=\"none\"", "particle_particle.law=\"hertz_mindlin\""}));
  const HertzMindlin& gs = std::get<HertzMindlin>(h.species_pairs[1].laws);
  EXPECT_LT(rel(gs.normal_factor, 4.0 / 3.0 * youngs_star(e_glass, nu_glass, e_steel, nu_steel)),
            1e-14);
  EXPECT_LT(rel(gs.tangential_factor, 8.0 * shear_star(e_glass, nu_glass, e_steel, nu_steel)),
            1e-14);
  const double ln_e = std::log(std::sqrt(0.9 * 0.8));
  EXPECT_LT(rel(gs.beta, ln_e / std::sqrt(ln_e * ln_e + pi * pi)), 1e-14);
}

TEST(Species, GlassSteelHeadOnCollisionHasTheMixedRestitutionAndDuration) {
  // linear law, the beads of the reference radius: the mixed k and gamma give exactly
  // e = sqrt(e_glass e_steel) and t_c (thesis Eq. 2); both within 1 %
  const double dt = 1e-8, v_rel = 0.5;
  const Config c = species_scene(
      glass_and_steel, {fmt::format("simulation.time_step={}", dt), "liquid.enabled=false"});
  System s = two_beads(c, 0, 1, v_rel);
  ASSERT_EQ(s.particles.species[index_of(s, 1)], 1);
  const HeadOnCollision hc = run_head_on(s, v_rel, 400000);
  ASSERT_TRUE(hc.ended);
  const double mg = mass(rho_glass, r_p), ms = mass(rho_steel, r_p);
  const double m_star = mg * ms / (mg + ms);
  const double k =
      stiffness_eq10(youngs_star(e_glass, nu_glass, e_steel, nu_steel), 0.5 * r_p, m_star, 1.0);
  const double e = std::sqrt(0.9 * 0.8);
  const double gamma = damping_of(k, m_star, e);
  const double h = gamma / (2.0 * m_star);
  const double tc = pi / std::sqrt(k / m_star - h * h);
  EXPECT_NEAR(hc.restitution, e, 0.01 * e);
  EXPECT_NEAR(hc.duration, tc, 0.01 * tc);
  // the same beads both of glass: the one-species restitution 0.9, not the mixed one
  System gg = two_beads(c, 0, 0, v_rel);
  const HeadOnCollision hg = run_head_on(gg, v_rel, 400000);
  EXPECT_NEAR(hg.restitution, 0.9, 0.009);
}

namespace {
Config small_drum(const std::string& species, const std::vector<std::string>& sets) {
  Config c = Config::from_string(species, "<species drum>");
  c.set("drum.diameter=0.05");
  c.set("particles.count=1500");
  c.set(fmt::format("liquid.total_volume={:.17g}", 4e-6 * 1500 / 6112.0));
  c.set("drum.rotation_start=0.02");
  for (const auto& s : sets) c.set(s);
  return c;
}
bool same(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}
bool same(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
}  // namespace

TEST(Species, TwoIdenticalSpeciesEndInTheBitsOfOneSpecies) {
  // a wet drum with rolling resistance, falling and then turning: two species with the
  // particles.* material (no keys of their own) against no [[species]]
  const std::vector<std::string> sets = {"particle_particle.rolling_friction=0.05"};
  System one = build_system(small_drum("", sets));
  System two =
      build_system(small_drum("[[species]]\nname = \"a\"\n[[species]]\nname = \"b\"\n", sets));
  one.initialize();
  two.initialize();
  std::size_t of_b = 0;
  for (const std::uint8_t a : two.particles.species) of_b += a == 1;
  EXPECT_GT(of_b, 600u);
  EXPECT_LT(of_b, 900u);
  ASSERT_EQ(two.model.species.size(), 2u);
  // (0.08 s: fallen and turning; the two-species run on two threads)
  {
    ThreadCount threads(1);
    for (int step = 0; step < 32000; ++step) one.advance();
  }
  {
    ThreadCount threads(2);
    for (int step = 0; step < 32000; ++step) two.advance();
  }
  EXPECT_TRUE(same(one.particles.position, two.particles.position));
  EXPECT_TRUE(same(one.particles.velocity, two.particles.velocity));
  EXPECT_TRUE(same(one.particles.angular_velocity, two.particles.angular_velocity));
  EXPECT_TRUE(same(one.particles.film_volume, two.particles.film_volume));
  EXPECT_GT(one.diagnostics().contacts, 300);
}

TEST(Species, BadSpeciesAreRefusedNamingKeyValueAndRange) {
  auto refused = [](const std::string& toml) {
    try {
      (void)build_model(species_scene(toml, {"particles.source=\"none\""}));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  expect_has(refused("[[species]]\nname = \"x\"\ndensity = -1.0\n"),
             {"species.density", "-1", "(0, inf)"});
  expect_has(refused("[[species]]\nname = \"x\"\npoisson_ratio = 0.7\n"),
             {"species.poisson_ratio", "0.7", "(-1, 0.5)"});
  expect_has(refused("[[species]]\nname = \"x\"\nfraction = 0.0\n"),
             {"species.fraction", "(0, 1]"});
  expect_has(refused("[[species]]\nname = \"x\"\ndensty = 2.0\n"),
             {"unknown key 'densty'", "density"});
  expect_has(refused("[[species]]\nname = \"x\"\n[[species]]\nname = \"x\"\n"),
             {"two [[species]] are named 'x'"});
  expect_has(refused("[[species]]\nname = \"x\"\nfriction_static = 0.1\nfriction_dynamic = 0.2\n"
                     "[[species]]\nname = \"y\"\n"),
             {"species 'x'", "friction_dynamic = 0.2", "friction_static = 0.1"});
  expect_has(refused("[[species]]\nname = \"a b\"\n"), {"species.name", "a b"});
}

TEST(Species, AParticleFileNamingAnUnknownSpeciesIsRefused) {
  const Config c = species_scene(glass_and_steel, {"liquid.enabled=false"});
  try {
    (void)two_beads(c, 0, 2, 0.1);
    ADD_FAILURE() << "species = 2 of two species was accepted";
  } catch (const InputError& e) {
    expect_has(std::string(e.what()), {"species = 2", "2 species", "0 to 1"});
  }
}

TEST(Species, ABridgeBetweenTwoSpeciesTakesTheMeanCosineOfTheirAngles) {
  // clean glass (theta = 20 deg) and silanised glass (80 deg), 5 nl films, touching: the bridge
  // of 10 nl has Willett's F at contact 2 pi r gamma cos(theta_ab) (r = r_p for equal beads) and
  // the rupture distance (1 + theta_ab / 2) V^(1/3), cos(theta_ab) = (cos 20 + cos 80) / 2
  const char* angles =
      "[[species]]\nname = \"clean\"\ncontact_angle = 20.0\n[[species]]\nname = "
      "\"silanised\"\ncontact_angle = 80.0\n";
  const double gamma = 0.072, film_v = 5.0 * nl;
  const Config c = species_scene(angles, {fmt::format("liquid.surface_tension={}", gamma)});
  for (const auto& [a, b, cos_ab] :
       {std::tuple{0u, 1u, 0.5 * (std::cos(radians(20.0)) + std::cos(radians(80.0)))},
        std::tuple{0u, 0u, std::cos(radians(20.0))}, std::tuple{1u, 1u, std::cos(radians(80.0))}}) {
    System s = two_beads(c, a, b, 0.0, -1e-9, film_v);
    forces_and_bridges(s);
    const ContactRecord r = pair_record(s, 0, 1);
    ASSERT_LT(rel(r.bridge_volume, 2.0 * film_v), 1e-12) << a << "-" << b;
    EXPECT_LT(rel(r.capillary_max, 2.0 * pi * r_p * gamma * cos_ab), 1e-12) << a << "-" << b;
    EXPECT_LT(rel(r.rupture_distance, (1.0 + 0.5 * std::acos(cos_ab)) * std::cbrt(2.0 * film_v)),
              1e-12)
        << a << "-" << b;
  }
}

TEST(Species, ASpeciesPairTableGivesThatPairItsOwnNumbers) {
  // the glass-steel pair with e = 0.5, mu_s = mu_d = 0.1 and theta = 30 deg of its own; the
  // other pairs keep the mixing rules
  const std::string toml = std::string(glass_and_steel) +
                           "[[species_pair]]\nspecies = [\"steel\", \"glass\"]\nrestitution = "
                           "0.5\nfriction_static = 0.1\nfriction_dynamic = 0.1\ncontact_angle = "
                           "30.0\n";
  const Model m = build_model(species_scene(toml, {"particles.source=\"none\""}));
  const double mg = mass(rho_glass, r_p), ms = mass(rho_steel, r_p), m_star = mg * ms / (mg + ms);
  const double k =
      stiffness_eq10(youngs_star(e_glass, nu_glass, e_steel, nu_steel), 0.5 * r_p, m_star, 1.0);
  for (const std::size_t t : {1u, 2u}) {
    EXPECT_EQ(m.species_pairs[t].friction_static, 0.1);
    EXPECT_EQ(m.species_pairs[t].friction_dynamic, 0.1);
    EXPECT_LT(rel(m.species_pairs[t].damping, damping_of(k, m_star, 0.5)), 1e-12);
    EXPECT_LT(rel(m.liquid.species_pair_laws[t].contact_angle, radians(30.0)), 1e-15);
  }
  EXPECT_EQ(m.species_pairs[3].friction_static, 0.25);  // steel-steel: its own
  // refused: an unknown name, a pair given twice, mu_d > mu_s
  auto refused = [&](const std::string& extra) {
    try {
      (void)build_model(
          species_scene(std::string(glass_and_steel) + extra, {"particles.source=\"none\""}));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  expect_has(refused("[[species_pair]]\nspecies = [\"glass\", \"wood\"]\n"),
             {"'wood'", "not a [[species]]", "'glass', 'steel'"});
  expect_has(refused("[[species_pair]]\nspecies = [\"glass\", \"steel\"]\n[[species_pair]]\n"
                     "species = [\"steel\", \"glass\"]\n"),
             {"second [[species_pair]]"});
  expect_has(refused("[[species_pair]]\nspecies = [\"glass\", \"steel\"]\nfriction_static = "
                     "0.1\nfriction_dynamic = 0.2\n"),
             {"friction_dynamic = 0.2", "friction_static = 0.1"});
  expect_has(refused("[[species_pair]]\nspecies = [\"glass\", \"steel\"]\nrestitution = 1.5\n"),
             {"species_pair.restitution", "1.5"});
}
