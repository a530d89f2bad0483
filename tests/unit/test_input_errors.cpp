// Hostile input: every bad case file or particle list is refused with an InputError whose message
// a user can act on (SPEC.md / STYLE.md point 7): an unknown key names the nearest valid key; an
// out-of-range value names the key, the value and the allowed range; a bad particle list (NaN,
// duplicate id, overlapping particles, negative radius, a particle inside a wall) names the file,
// the line or the particles. The expected fragments are the keys and values given here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "physics/scene.hpp"
#include "support/messages.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/io/particle_csv.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

const char* header = "id,x,y,z,vx,vy,vz,wx,wy,wz,radius\n";

// Writes a particle list and a case file using it into a fresh temp directory; returns the case.
Config scene_with_list(const std::string& name, const std::string& csv) {
  const auto dir = std::filesystem::temp_directory_path() / ("wetdem_test_" + name);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "particles.csv") << csv;
  std::ofstream(dir / "case.toml") << "[drum]\nenabled = false\n[particles]\nsource = \"file\"\n"
                                      "file = \"particles.csv\"\n"
                                   << plane_wall("floor", {0, 0, 0}, {0, 1, 0}, false);
  return Config::from_file((dir / "case.toml").string());
}

}  // namespace

TEST(InputErrors, UnknownKeySuggestsNearest) {
  expect_has(input_error([] { Config::from_string("[drum]\nrmp = 25\n"); }),
             {"drum.rmp", "drum.rpm"});
  expect_has(input_error([] { Config::from_string("[liquid]\nbeta_ = 0.6\n"); }),
             {"liquid.beta_", "liquid.beta"});
  expect_has(input_error([] { Config().set("liquid.distribution_coeff=0.5"); }),
             {"liquid.distribution_coeff", "liquid.distribution_coefficient"});
  expect_has(input_error([] { Config::from_string("[liquids]\nbeta = 0.6\n"); }),
             {"liquids.beta", "liquid.beta"});
}

TEST(InputErrors, OutOfRangeNamesKeyValueAndRange) {
  expect_has(input_error([] { Config::from_string("[liquid]\nbeta = -0.1\n"); }),
             {"liquid.beta", "-0.1", "(0, 100]"});
  expect_has(input_error([] { Config::from_string("[liquid]\ndistribution_coefficient = 1.5\n"); }),
             {"liquid.distribution_coefficient", "1.5", "[0, 1]"});
  expect_has(input_error([] { Config::from_string("[particles]\nradius = -1.25e-3\n"); }),
             {"particles.radius", "-0.00125", "(0, 1]"});
  expect_has(input_error([] { Config().set("liquid.contact_angle=120"); }),
             {"liquid.contact_angle", "120", "[0, 90]"});
  expect_has(input_error([] { Config().set("simulation.time_step=0"); }),
             {"simulation.time_step", "(0,"});
  // wrong type
  expect_has(input_error([] { Config::from_string("[drum]\nrpm = \"fast\"\n"); }),
             {"drum.rpm", "fast", "number"});
}

TEST(InputErrors, ParticleListWithNaN) {
  expect_has(input_error([] {
               parse_particle_csv(std::string(header) +
                                      "0,0,0.00125,0,0,0,0,0,0,0,0.00125\n"
                                      "1,nan,0.00125,0,0,0,0,0,0,0,0.00125\n",
                                  "p.csv");
             }),
             {"p.csv:3", "'x'", "nan", "finite"});
}

TEST(InputErrors, ParticleListWithDuplicateId) {
  expect_has(input_error([] {
               parse_particle_csv(std::string(header) +
                                      "7,0,0.00125,0,0,0,0,0,0,0,0.00125\n"
                                      "7,0.01,0.00125,0,0,0,0,0,0,0,0.00125\n",
                                  "p.csv");
             }),
             {"p.csv:3", "id 7", "twice"});
}

TEST(InputErrors, ParticleListWithNegativeRadius) {
  expect_has(input_error([] {
               parse_particle_csv(std::string(header) + "0,0,0.00125,0,0,0,0,0,0,0,-0.00125\n",
                                  "p.csv");
             }),
             {"p.csv:2", "radius", "-0.00125"});
}

TEST(InputErrors, ParticleListWithOverlappingParticles) {
  // centres 1 mm apart, radii 1.25 mm: overlap 1.5 mm
  const Config c = scene_with_list("overlap", std::string(header) +
                                                  "3,0,0.002,0,0,0,0,0,0,0,0.00125\n"
                                                  "5,0.001,0.002,0,0,0,0,0,0,0,0.00125\n");
  expect_has(input_error([&] { build_system(c); }), {"particles 3 and 5", "overlap"});
  // touching within 10 % of r* is accepted
  const Config ok = scene_with_list("touching", std::string(header) +
                                                    "3,0,0.002,0,0,0,0,0,0,0,0.00125\n"
                                                    "5,0.00249,0.002,0,0,0,0,0,0,0,0.00125\n");
  EXPECT_EQ(build_system(ok).particles.size(), 2u);
}

TEST(InputErrors, ParticleInsideAWall) {
  const Config c =
      scene_with_list("in_wall", std::string(header) + "4,0,0.0005,0,0,0,0,0,0,0,0.00125\n");
  expect_has(input_error([&] { build_system(c); }), {"particle 4", "floor"});
}

// A refused number is printed as the user wrote it (the shortest text that reads back the same),
// not with 17 digits.
TEST(InputErrors, ARefusedNumberIsPrintedAsWritten) {
  Config c;
  const std::string msg = input_error([&] { c.set("fill.packing_fraction=-0.3"); });
  expect_has(msg, {"fill.packing_fraction = -0.3 is not allowed", "[0, 0.38]"});
  EXPECT_EQ(msg.find("0.2999"), std::string::npos) << msg;
}

// --set (and so a study axis and Python's Case.set) addresses a wall by its name:
// wall.NAME.KEY. A wall that is not there, a key walls do not have, and a bad value are refused
// naming them; the name and the type stay as the case file gives them.
TEST(InputErrors, AWallIsSetByItsName) {
  Config c = Config::from_string(plane_wall("floor", {0, 0, 0}, {0, 1, 0}, true) +
                                     "[[wall]]\nname = \"outlet\"\ntype = \"orifice\"\n"
                                     "point = [0.0, 0.01, 0.0]\nnormal = [0.0, 1.0, 0.0]\n"
                                     "radius = 0.004\n",
                                 "<two walls>");
  c.set("wall.outlet.radius=0.0075");
  c.set("wall.floor.bridge_force_factor=0.5");
  c.set("wall.floor.point=[0.0, -0.001, 0.0]");
  ASSERT_EQ(c.walls().size(), 2u);
  EXPECT_EQ(c.walls()[1].radius, 0.0075);
  EXPECT_EQ(c.walls()[0].bridge_force_factor, 0.5);
  EXPECT_EQ(c.walls()[0].point.y, -0.001);
  // the resolved case carries the new values
  const Config again = Config::from_string(c.to_string(false), "<resolved>");
  EXPECT_EQ(again.walls()[1].radius, 0.0075);
  expect_has(input_error([&] { c.set("wall.lid.radius=0.01"); }),
             {"wall.lid.radius", "no wall named 'lid'", "'floor', 'outlet'"});
  expect_has(input_error([&] { c.set("wall.outlet.colour=1"); }),
             {"wall.outlet.colour", "unknown wall key 'colour'"});
  expect_has(input_error([&] { c.set("wall.outlet.radius=-1"); }),
             {"wall.outlet.radius", "[0, 1000000]", "-1"});
  expect_has(input_error([&] { c.set("wall.outlet.type=\"plane\""); }),
             {"wall.outlet.type", "cannot be changed"});
  EXPECT_TRUE(is_wall_key("wall.outlet.radius"));
  EXPECT_FALSE(is_wall_key("wall.outlet.colour"));
  EXPECT_FALSE(is_wall_key("wall.radius"));
}

TEST(InputErrors, SetSpeciesKeysByNameChecksThemAsTheCaseFileDoes) {
  Config c = Config::from_string(
      "[[species]]\nname = \"clean\"\ncontact_angle = 20.0\n[[species]]\nname = \"silanised\"\n",
      "<two species>");
  c.set("species.silanised.contact_angle=80");
  c.set("species.clean.radius = 1.0e-3");
  ASSERT_EQ(c.species().size(), 2u);
  EXPECT_EQ(c.species()[0].get("contact_angle", 0.0), 20.0);
  EXPECT_EQ(c.species()[0].get("radius", 0.0), 1.0e-3);
  EXPECT_EQ(c.species()[1].get("contact_angle", 0.0), 80.0);
  // the case text keeps them (a resumed run and a study point read it back)
  const Config back = Config::from_string(c.to_string(false), "<back>");
  EXPECT_EQ(back.species()[1].get("contact_angle", 0.0), 80.0);
  expect_has(input_error([&] { c.set("species.steel.density=7800"); }),
             {"species.steel.density", "no species named 'steel'", "'clean', 'silanised'"});
  expect_has(input_error([&] { c.set("species.clean.colour=1"); }),
             {"unknown key 'colour' in [[species]]"});
  expect_has(input_error([&] { c.set("species.clean.contact_angle=200"); }),
             {"species.contact_angle = 200", "is not allowed", "liquid.contact_angle"});
  expect_has(input_error([&] { c.set("species.clean.name=\"steel\""); }),
             {"species.clean.name", "cannot be changed"});
  EXPECT_TRUE(is_species_key("species.clean.contact_angle"));
  EXPECT_FALSE(is_species_key("species.clean.colour"));
  EXPECT_FALSE(is_species_key("species.contact_angle"));
}

// The pair and wall tables index with 32 bits: a list that would hold more entries (a large bed
// with neighbor.skin of several diameters) is refused with what to lower, never wrapped around.
TEST(InputErrors, MoreThan32BitListEntriesAreRefused) {
  EXPECT_NO_THROW(check_32bit_count(4294967295u, "pair table"));
  const std::string msg =
      error_message<RunError>([] { check_32bit_count(std::size_t{4294967296}, "neighbour list"); });
  expect_has(msg, {"neighbour list", "4294967296", "32-bit", "neighbor.skin"});
}
