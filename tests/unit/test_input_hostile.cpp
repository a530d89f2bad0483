// Hostile case files and particle lists, key by key (issue 6 point 5; complements
// test_input_errors.cpp): every key of the schema given a value of the wrong type, every bounded
// number given one outside its range, typos of every key, malformed TOML, bad [[wall]] tables,
// --set misuse, characters toml++ 3.3 cannot take safely, and particle lists that are broken in
// each way a reader can see. Every refusal is an InputError naming the key (or file and line), the
// value and what is allowed.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "support/messages.hpp"
#include "wetdem/case/config.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/io/particle_csv.hpp"
#include "wetdem/neighbor/linked_cells.hpp"
#include "wetdem/scene/setup.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

// "[section]\nname = value\n" for a schema key
std::string toml_of(const std::string& key, const std::string& value) {
  const auto dot = key.find('.');
  return fmt::format("[{}]\n{} = {}\n", key.substr(0, dot), key.substr(dot + 1), value);
}

std::string range_of(const KeySpec& s) {
  const std::string lo =
      std::isinf(s.min) ? "(-inf" : fmt::format("{}{}", s.min_open ? "(" : "[", s.min);
  const std::string hi =
      std::isinf(s.max) ? "inf)" : fmt::format("{}{}", s.max, s.max_open ? ")" : "]");
  return fmt::format("{}, {}", lo, hi);
}

const char* header = "id,x,y,z,vx,vy,vz,wx,wy,wz,radius\n";

}  // namespace

TEST(HostileCase, EveryKeyWithAValueOfTheWrongType) {
  std::size_t checked = 0;
  for (const auto& spec : case_schema()) {
    std::vector<std::pair<std::string, std::string>> wrong;  // value, expected wording
    switch (spec.type) {
      case KeyType::Float:
        wrong = {{"\"12\"", "expected a number"},
                 {"true", "expected a number"},
                 {"[1.0]", "expected a number"}};
        break;
      case KeyType::Integer:
        wrong = {{"2.5", "expected an integer"}, {"\"3\"", "expected an integer"}};
        break;
      case KeyType::Boolean:
        wrong = {{"1", "expected true or false"}, {"\"yes\"", "expected true or false"}};
        break;
      case KeyType::String:
        wrong = {{"3", "expected a string"}, {"[\"a\"]", "expected a string"}};
        break;
      case KeyType::Vector:
        wrong = {{"[1.0, 2.0]", "3 numbers"},
                 {"5.0", "3 numbers"},
                 {"[1.0, \"a\", 2.0]", "3"},
                 {"[1.0, nan, 2.0]", "finite"}};
        break;
      case KeyType::FloatList:
        wrong = {{"0.001", "list of numbers"}, {"[0.001, \"a\"]", "list of numbers"}};
        break;
    }
    for (const auto& [value, why] : wrong) {
      const std::string m =
          input_error([&] { Config::from_string(toml_of(spec.key, value), "c.toml"); });
      expect_has(m, {"c.toml:2: " + spec.key + " = ", "is not allowed", why, "(allowed: "});
      ++checked;
    }
  }
  EXPECT_GT(checked, 150u);
}

TEST(HostileCase, EveryBoundedNumberOutsideItsRange) {
  std::size_t checked = 0;
  for (const auto& spec : case_schema()) {
    if (spec.type != KeyType::Float && spec.type != KeyType::Integer &&
        spec.type != KeyType::FloatList)
      continue;
    std::vector<double> bad;
    if (std::isfinite(spec.min)) bad.push_back(spec.min_open ? spec.min : spec.min - 1.0);
    if (std::isfinite(spec.max)) bad.push_back(spec.max_open ? spec.max : spec.max * 2.0 + 1.0);
    for (const double v : bad) {
      std::string value = spec.type == KeyType::Integer
                              ? fmt::format("{}", static_cast<long long>(v))
                              : fmt::format("{:.17g}", v);
      if (spec.type == KeyType::Float && value.find_first_of(".e") == std::string::npos)
        value += ".0";
      if (spec.type == KeyType::FloatList) value = fmt::format("[{}]", value);
      const std::string m =
          input_error([&] { Config::from_string(toml_of(spec.key, value), "c.toml"); });
      expect_has(m, {spec.key, "out of range", "(allowed: " + range_of(spec)});
      ++checked;
    }
    // non-finite numbers are never in range
    if (spec.type == KeyType::Float) {
      for (const char* v : {"nan", "inf", "-inf"}) {
        const std::string m =
            input_error([&] { Config::from_string(toml_of(spec.key, v), "c.toml"); });
        expect_has(m, {spec.key, v, "out of range"});
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 200u);
}

TEST(HostileCase, EveryKeyMisspeltSuggestsItself) {
  for (const auto& spec : case_schema()) {
    const std::string typo = spec.key + "x";
    const std::string m = input_error([&] { Config::from_string(toml_of(typo, "1"), "c.toml"); });
    expect_has(m, {"unknown key '" + typo + "'", "did you mean '" + spec.key + "'"});
    const std::string s = input_error([&] { Config().set(typo + "=1"); });
    expect_has(s, {"unknown key '" + typo + "'", "did you mean '" + spec.key + "'"});
  }
}

TEST(HostileCase, ChoicesNameTheAllowedStrings) {
  expect_has(input_error([] { Config::from_string("[particles]\nsource = \"grid\"\n"); }),
             {"particles.source = 'grid'", "not a known choice", "one of \"drum_grid\", \"file\""});
}

TEST(HostileCase, MalformedTomlNamesFileLineAndColumn) {
  for (const char* text : {"[drum\nrpm = 3\n", "[drum]\nrpm = = 3\n", "[drum]\nrpm = 3\nrpm = 4\n",
                           "[liquid]\nbeta = 0.6 0.7\n", "[particles]\nfile = \"a\\qb\"\n",
                           "[particles]\nfile = \"unterminated\n", "\x01\x02\x03", "[[drum]]]\n",
                           "[drum]\nrpm = 25\n[drum]\nrpm = 5\n"}) {
    const std::string m = input_error([&] { Config::from_string(text, "bad.toml"); });
    expect_has(m, {"bad.toml:", "not a valid"});
  }
}

TEST(HostileCase, SectionsAndWallsThatAreNotTables) {
  expect_has(input_error([] { Config::from_string("drum = 3\n", "c.toml"); }),
             {"'drum' is not a section"});
  expect_has(input_error([] { Config::from_string("wall = 3\n", "c.toml"); }),
             {"'wall' must be an array of tables"});
  expect_has(input_error([] { Config::from_string("[[wall]]\ncolour = \"red\"\n", "c.toml"); }),
             {"unknown wall key 'colour'", "allowed: name, type"});
  expect_has(input_error([] { Config::from_string("[[wall]]\ntype = \"sphere\"\n", "c.toml"); }),
             {"wall.type = 'sphere' is not allowed",
              "\"plane\", \"cylinder\", \"orifice\", \"cone\", \"box\" or \"mesh\""});
  expect_has(input_error([] { Config::from_string("[[wall]]\nnormal = [0, 0, 0]\n", "c.toml"); }),
             {"zero normal"});
  expect_has(input_error([] { Config::from_string("[[wall]]\ntype = \"cylinder\"\n", "c.toml"); }),
             {"needs radius > 0"});
  expect_has(input_error([] { Config::from_string("[[wall]]\nradius = -1\n", "c.toml"); }),
             {"wall.radius must be a number in [0, 1000000], got -1"});
  expect_has(input_error([] { Config::from_string("[[wall]]\npoint = [0, nan, 0]\n", "c.toml"); }),
             {"wall.point must be a list of 3 finite numbers"});
}

TEST(HostileCase, SetMisuse) {
  expect_has(input_error([] { Config().set("drum.rpm"); }), {"expected key=value"});
  expect_has(input_error([] { Config().set("=5"); }), {"expected key=value"});
  expect_has(input_error([] { Config().set("drum.rpm=fast"); }), {"drum.rpm", "fast", "number"});
  expect_has(input_error([] { Config().set("drum.rpm=[1, 2"); }), {"drum.rpm"});
  Config c;
  c.set("particles.file = /data/run 1/p.csv");  // a bare word is a string
  EXPECT_EQ(c.get_string("particles.file"), "/data/run 1/p.csv");
}

TEST(HostileCase, NonAsciiOutsideStringsIsRefusedInsideStringsKept) {
  // toml++ 3.3 reached __builtin_unreachable on these (tests/fuzz/corpus/case_file/crash-*)
  expect_has(input_error([] { Config::from_string("[drum]\nrpm = 25\xc2\xb0\n", "c.toml"); }),
             {"c.toml:2", "beyond ASCII", "comments"});
  expect_has(input_error([] { Config::from_string("[drum]\n\"r\xc3\xa9\" = 1\n", "c.toml"); }),
             {"unknown key 'drum.r\xc3\xa9'"});
  expect_has(input_error([] { Config::from_string("[drum]\nrpm = 0.\xd0\xa2\n", "c.toml"); }),
             {"c.toml:2", "beyond ASCII"});
  expect_has(input_error([] { Config::from_string("[drum]\nrpm = 2\xff\n", "c.toml"); }),
             {"c.toml:2"});
  const Config c = Config::from_string(
      "# Dr\xc3\xbcmmel \xe2\x80\x94 ok in comments\n[particles]\nsource = \"file\" # \xc2\xb0\n"
      "file = \"/data/j\xc3\xbcrgen/\xf0\x9f\x98\x80.csv\"\n");
  EXPECT_EQ(c.get_string("particles.file"), "/data/j\xc3\xbcrgen/\xf0\x9f\x98\x80.csv");
  const Config lit = Config::from_string("[particles]\nfile = 'C:\\data\\\xc3\xa9t\xc3\xa9.csv'\n");
  EXPECT_EQ(lit.get_string("particles.file"), "C:\\data\\\xc3\xa9t\xc3\xa9.csv");
  Config s;
  s.set("particles.file=/data/j\xc3\xbcrgen/p.csv");
  EXPECT_EQ(s.get_string("particles.file"), "/data/j\xc3\xbcrgen/p.csv");
  // the resolved case still writes and reads back the same
  EXPECT_EQ(Config::from_string(c.to_string(false)).to_string(false), c.to_string(false));
}

TEST(HostileCase, ListValuesBelowOneAreShownInMessages) {
  // toml++ 3.3's formatter had undefined behaviour laying out such arrays
  expect_has(input_error([] {
               Config::from_string("[particles]\nradius_list = [0.001, -0.5]\n", "c.toml");
             }),
             {"particles.radius_list = [0.001, -0.5]", "entry -0.5 out of range"});
}

TEST(HostileParticles, BrokenListsNameFileLineAndValue) {
  const std::string h = header;
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"", {"p.csv", "empty particle list"}},
      {"# only a comment\n\n", {"empty particle list"}},
      {h, {"no particles"}},
      {"id,x,y,z\n0,0,0,0\n", {"p.csv:1", "required column 'radius'"}},
      {"id,x,y,z,radius,colour\n", {"p.csv:1", "unknown column 'colour'"}},
      {"id,x,x,z,radius\n", {"p.csv:1", "column 'x' appears twice"}},
      {h + "0,0,0.1,0,0,0,0,0,0,0\n", {"p.csv:2", "10 values", "11 columns"}},
      {h + "0,0,0.1,0,0,0,0,0,0,0,0.001,7\n", {"p.csv:2", "12 values"}},
      {h + "0,inf,0.1,0,0,0,0,0,0,0,0.001\n", {"p.csv:2", "'x' = 'inf'", "finite"}},
      {h + "0,0,0.1,0,0,-nan,0,0,0,0,0.001\n", {"p.csv:2", "'vy'", "finite"}},
      {h + "0,0,,0,0,0,0,0,0,0,0.001\n", {"p.csv:2", "'y' = ''"}},
      {h + "0,0,0.1 m,0,0,0,0,0,0,0,0.001\n", {"p.csv:2", "'y' = '0.1 m'"}},
      {h + "0,0,1e999,0,0,0,0,0,0,0,0.001\n", {"p.csv:2", "'y'"}},
      {h + "1.5,0,0.1,0,0,0,0,0,0,0,0.001\n", {"p.csv:2", "id = 1.5", "integer"}},
      {h + "-1,0,0.1,0,0,0,0,0,0,0,0.001\n", {"p.csv:2", "id = -1"}},
      {h + "5e9,0,0.1,0,0,0,0,0,0,0,0.001\n", {"p.csv:2", "id = 5000000000"}},
      {h + "0,0,0.1,0,0,0,0,0,0,0,0\n", {"p.csv:2", "radius = 0 m", "(0, 1]"}},
      {h + "0,0,0.1,0,0,0,0,0,0,0,2\n", {"p.csv:2", "radius = 2 m"}},
      {"id,x,y,z,radius,film_volume\n0,0,0.1,0,0.001,-1e-9\n", {"p.csv:2", "film_volume"}},
  };
  for (const auto& [text, parts] : cases)
    expect_has(input_error([&] { parse_particle_csv(text, "p.csv"); }), parts);
}

TEST(HostileParticles, ParticlesOutsideTheDrumAreRefused) {
  const auto dir = std::filesystem::temp_directory_path() / "wetdem_test_hostile_drum";
  std::filesystem::create_directories(dir);
  auto setup = [&](const std::string& row) {
    std::ofstream(dir / "p.csv") << header << row;
    Config c;
    c.set("particles.source=\"file\"");
    c.set("particles.file=\"" + (dir / "p.csv").string() + "\"");
    return input_error([&] { build_system(c); });
  };
  // drum radius 0.0605 m, plates at z = 0 and z = 0.022 m
  expect_has(setup("4,0,-0.07,0.011,0,0,0,0,0,0,0.00125\n"),
             {"particle 4", "deep in wall 'cylinder'"});
  expect_has(setup("5,0,-0.03,0.03,0,0,0,0,0,0,0.00125\n"),
             {"particle 5", "deep in wall 'back_plate'"});
  expect_has(setup("6,0,-0.03,-0.5,0,0,0,0,0,0,0.00125\n"), {"particle 6", "front_plate"});
  expect_has(setup("7,0.5,-0.03,0.01,0,0,0,0,0,0,0.00125\n"), {"particle 7", "cylinder"});
}

TEST(HostileParticles, CoordinatesBeyondAnySceneAreRefused) {
  // two particles at -1e308 and 1e308 m in a scene with only a floor made the linked-cell grid
  // loop forever (its extent overflows to inf); the reader refuses them, the grid stops
  expect_has(
      input_error([] { parse_particle_csv("id,x,y,z,radius\n0,-1e308,0.01,0,0.001\n", "p.csv"); }),
      {"p.csv:2", "x = -1e+308 m is outside [-1e+06, 1e+06] m"});
  expect_has(
      input_error([] { parse_particle_csv("id,x,y,z,radius\n0,0,0.01,2e6,0.001\n", "p.csv"); }),
      {"p.csv:2", "z = 2000000 m"});
  std::vector<std::uint32_t> start, partner;
  EXPECT_THROW(find_pairs({{-1e308, 0, 0}, {1e308, 0, 0}}, {1e-3, 1e-3}, 0.0, start, partner),
               RunError);
  EXPECT_THROW(find_pairs({{0, std::nan(""), 0}, {0, 0, 0}}, {1e-3, 1e-3}, 0.0, start, partner),
               RunError);
}
