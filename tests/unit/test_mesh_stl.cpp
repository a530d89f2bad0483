// The STL reader (mesh/stl.hpp): the same cube in ASCII and binary gives the same mesh; a binary
// file whose header begins with "solid" is read as binary; a truncated binary file is refused
// with its byte count and the expected one; ASCII errors name their line, non-finite
// coordinates their triangle and line; the placement (scale, rotation, translation) in closed
// form.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "support/messages.hpp"
#include "unit/mesh_shapes.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/mesh/stl.hpp"
#include "wetdem/mesh/triangle_mesh.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

std::vector<Corners> unit_cube() {
  return cube_triangles({0, 0, 0}, {1, 2, 0.5});
}

// the text with line `line` (1-based) replaced
std::string with_line(const std::string& text, std::size_t line, const std::string& replacement) {
  std::istringstream in(text);
  std::string out, l;
  for (std::size_t n = 1; std::getline(in, l); ++n) out += (n == line ? replacement : l) + "\n";
  return out;
}

void expect_same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (std::size_t v = 0; v < a.vertices.size(); ++v) EXPECT_EQ(a.vertices[v], b.vertices[v]);
  for (std::size_t t = 0; t < a.triangles.size(); ++t) {
    EXPECT_EQ(a.triangles[t], b.triangles[t]);
    EXPECT_EQ(a.triangle_edges[t], b.triangle_edges[t]);
  }
  EXPECT_EQ(a.edge_vertices, b.edge_vertices);
  EXPECT_EQ(a.edge_triangle_list, b.edge_triangle_list);
}

}  // namespace

TEST(MeshStl, AsciiAndBinaryCubeGiveTheSameMesh) {
  const auto cube = unit_cube();
  const StlFile ascii = parse_stl(ascii_stl("cube", cube), "cube.stl");
  const StlFile binary = parse_stl(binary_stl("exported cube", cube), "cube_bin.stl");
  EXPECT_EQ(ascii.encoding, StlEncoding::Ascii);
  EXPECT_EQ(binary.encoding, StlEncoding::Binary);
  EXPECT_EQ(ascii.name, "cube");
  EXPECT_EQ(binary.name, "exported cube");
  ASSERT_EQ(ascii.triangles.size(), 12u);
  ASSERT_EQ(binary.triangles.size(), 12u);
  for (std::size_t t = 0; t < 12; ++t) {
    EXPECT_EQ(ascii.triangles[t].line, facet_line(t));
    EXPECT_EQ(binary.triangles[t].line, 0u);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(ascii.triangles[t].vertices[k], cube[t][k]);
      EXPECT_EQ(binary.triangles[t].vertices[k], cube[t][k]);
    }
  }
  const MeshBuild a = build_triangle_mesh(ascii, {.require_closed = true});
  const MeshBuild b = build_triangle_mesh(binary, {.require_closed = true});
  EXPECT_EQ(a.mesh.vertex_count(), 8u);
  EXPECT_EQ(a.mesh.triangle_count(), 12u);
  EXPECT_EQ(a.mesh.edge_count(), 18u);
  expect_same_mesh(a.mesh, b.mesh);
  EXPECT_EQ(a.mesh.describe_triangle(3), "triangle 3 (line 23)");
  EXPECT_EQ(b.mesh.describe_triangle(3), "triangle 3");
}

TEST(MeshStl, BinaryWithSolidHeaderIsReadAsBinary) {
  const auto cube = unit_cube();
  const std::string bytes = binary_stl("solid cube", cube);
  ASSERT_EQ(bytes.size(), 84u + 50u * 12u);
  ASSERT_EQ(bytes.rfind("solid", 0), 0u);
  EXPECT_EQ(detect_stl_encoding(bytes, "x.stl"), StlEncoding::Binary);
  const StlFile stl = parse_stl(bytes, "x.stl");
  EXPECT_EQ(stl.encoding, StlEncoding::Binary);
  EXPECT_EQ(stl.name, "solid cube");
  ASSERT_EQ(stl.triangles.size(), 12u);
  EXPECT_EQ(stl.triangles[11].vertices[2], cube[11][2]);
  // a header of exactly "solid" and nothing else, and an empty binary file of 84 bytes
  EXPECT_EQ(parse_stl(binary_stl("solid", cube), "y.stl").triangles.size(), 12u);
  EXPECT_EQ(parse_stl(binary_stl("solid", {}), "z.stl").encoding, StlEncoding::Binary);
}

TEST(MeshStl, TruncatedBinaryIsRefusedWithItsByteCounts) {
  const auto cube = unit_cube();
  for (const std::string header : {"exported cube", "solid cube"}) {
    const std::string bytes = binary_stl(header, cube);
    // 12 triangles take 84 + 600 = 684 bytes; cut 17 off the last record
    const std::string cut = bytes.substr(0, bytes.size() - 17);
    expect_has(
        input_error([&] { parse_stl(cut, "cut.stl"); }),
        {"cut.stl", "12 triangles", "684 bytes", "has 667 bytes", "truncated", "17 bytes missing"});
    // and one with bytes past the last record
    expect_has(input_error([&] { parse_stl(bytes + "xyz", "long.stl"); }),
               {"long.stl", "684 bytes", "has 687 bytes", "3 bytes too many"});
  }
  expect_has(input_error([] { parse_stl(std::string(40, '\x01'), "tiny.stl"); }),
             {"tiny.stl", "40 bytes", "fewer than the 84"});
}

TEST(MeshStl, AsciiSyntaxErrorNamesItsLine) {
  const std::string good = ascii_stl("cube", unit_cube());
  // triangle 3's "endloop" (line 7 + 21 = 28) misspelt
  const std::string bad = with_line(good, 28, "    endlop");
  expect_has(input_error([&] { parse_stl(bad, "cube.stl"); }),
             {"cube.stl:28:", "syntax error", "expected 'endloop'", "'endlop'", "triangle 3"});
  // a coordinate that is not a number, on vertex 2 of triangle 6
  const std::string word = with_line(good, vertex_line(6, 2), "      vertex 1 two 0.5");
  expect_has(input_error([&] { parse_stl(word, "cube.stl"); }),
             {fmt::format("cube.stl:{}:", vertex_line(6, 2)), "'two' is not a number",
              "the y coordinate of vertex 2 of triangle 6"});
  // the file cut inside a facet
  const std::string cut = good.substr(0, good.find("endloop", good.find("facet normal", 100)));
  expect_has(input_error([&] { parse_stl(cut, "cut.stl"); }),
             {"cut.stl:", "the file ends where 'endloop' was expected"});
  // no endsolid
  const std::string open = good.substr(0, good.rfind("endsolid"));
  expect_has(input_error([&] { parse_stl(open, "open.stl"); }),
             {fmt::format("open.stl:{}:", facet_line(11) + 6), "before its 'endsolid'"});
  // something else where a facet should begin
  expect_has(input_error([&] {
               parse_stl(with_line(good, facet_line(2), "  face normal 0 0 1"), "f.stl");
             }),
             {fmt::format("f.stl:{}:", facet_line(2)), "expected 'facet' or 'endsolid'", "'face'"});
}

TEST(MeshStl, NonFiniteCoordinateNamesTriangleAndLine) {
  const auto cube = unit_cube();
  const std::string good = ascii_stl("cube", cube);
  for (const char* value : {"nan", "inf", "-Infinity"}) {
    const std::string bad = with_line(good, vertex_line(5, 1), fmt::format("vertex 0 {} 1", value));
    expect_has(input_error([&] { parse_stl(bad, "cube.stl"); }),
               {fmt::format("cube.stl:{}:", vertex_line(5, 1)), "triangle 5 (line 37)",
                "not finite", "vertex 1"});
  }
  // binary: triangle 3's record is bytes 84 + 150 = 234 to 283
  auto bad_cube = cube;
  bad_cube[3][2].z = std::numeric_limits<double>::infinity();
  expect_has(input_error([&] { parse_stl(binary_stl("cube", bad_cube), "cube.stl"); }),
             {"cube.stl", "triangle 3 (bytes 234 to 283)", "not finite", "vertex 2", "inf"});
  // a huge number is refused as out of range, not read as infinity
  const std::string huge = with_line(good, vertex_line(0, 0), "vertex 1e400 0 0");
  expect_has(input_error([&] { parse_stl(huge, "cube.stl"); }),
             {"cube.stl:4:", "'1e400'", "out of the range"});
}

TEST(MeshStl, KeywordsInAnyCaseSeveralSolidsAndSigns) {
  const std::string text =
      "solid a\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX +0 0 0\nVERTEX 1 0 0\nVERTEX 0 +1e0 0\n"
      "ENDLOOP\nENDFACET\nENDSOLID a\n"
      "solid b\r\nfacet normal 0 0 1\r\nouter loop\r\nvertex 1 0 0\r\nvertex 1 1 0\r\n"
      "vertex 0 1 -0\r\nendloop\r\nendfacet\r\nendsolid b\r\n";
  const StlFile stl = parse_stl(text, "two.stl");
  ASSERT_EQ(stl.triangles.size(), 2u);
  EXPECT_EQ(stl.triangles[0].line, 2u);
  EXPECT_EQ(stl.triangles[1].line, 11u);
  EXPECT_EQ(stl.triangles[0].vertices[2], Vec3(0, 1, 0));
  const MeshBuild m = build_triangle_mesh(stl);
  EXPECT_EQ(m.mesh.vertex_count(), 4u);  // -0 welds with 0
  EXPECT_EQ(m.mesh.edge_count(), 5u);
  expect_has(input_error([&] { parse_stl(text + "junk\n", "two.stl"); }),
             {"two.stl:19:", "after 'endsolid'", "'junk'"});
}

TEST(MeshStl, PlacementScalesRotatesAndTranslates) {
  // a triangle in millimetres, turned 90 degrees about z, moved by (1, 2, 3) m:
  // (x, y, z) mm -> (-y, x, z) 1e-3 + (1, 2, 3)
  const std::string text =
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 10 0 0\nvertex 0 20 0\nvertex 0 0 30\n"
      "endloop\nendfacet\nendsolid t\n";
  MeshPlacement place;
  place.scale = 1e-3;
  place.rotation_axis = {0, 0, 2};  // any length
  place.rotation_angle = std::numbers::pi / 2;
  place.translation = {1, 2, 3};
  const StlFile stl = parse_stl(text, "t.stl", place);
  const Vec3 expected[3] = {{1.0, 2.010, 3.0}, {1.0 - 0.020, 2.0, 3.0}, {1.0, 2.0, 3.030}};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(stl.triangles[0].vertices[k].x, expected[k].x, 1e-15) << k;
    EXPECT_NEAR(stl.triangles[0].vertices[k].y, expected[k].y, 1e-15) << k;
    EXPECT_NEAR(stl.triangles[0].vertices[k].z, expected[k].z, 1e-15) << k;
  }
  // the stored normal rotates (and is not scaled or moved)
  EXPECT_NEAR(stl.triangles[0].stored_normal.z, 1.0, 1e-15);
  // a rotation about (1, 1, 1) by 120 degrees permutes the axes: x -> y -> z -> x
  MeshPlacement cyc;
  cyc.rotation_axis = {1, 1, 1};
  cyc.rotation_angle = 2 * std::numbers::pi / 3;
  const Vec3 r = cyc.place({1, 0, 0});
  EXPECT_NEAR(r.x, 0.0, 1e-15);
  EXPECT_NEAR(r.y, 1.0, 1e-15);
  EXPECT_NEAR(r.z, 0.0, 1e-15);

  MeshPlacement zero;
  zero.scale = 0;
  expect_has(input_error([&] { parse_stl(text, "t.stl", zero); }), {"t.stl", "unit scale", "> 0"});
  MeshPlacement no_axis;
  no_axis.rotation_axis = {0, 0, 0};
  expect_has(input_error([&] { parse_stl(text, "t.stl", no_axis); }), {"rotation axis"});
}

TEST(MeshStl, ReadsFilesAndNamesTheOneItCannotOpen) {
  const auto dir = std::filesystem::temp_directory_path() / "wetdem_test_mesh_stl";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "cube.stl").string();
  std::ofstream(path, std::ios::binary) << binary_stl("solid cube", unit_cube());
  const StlFile stl = read_stl(path);
  EXPECT_EQ(stl.encoding, StlEncoding::Binary);
  EXPECT_EQ(stl.origin, path);
  EXPECT_EQ(stl.triangles.size(), 12u);
  const auto missing = (dir / "missing.stl").string();
  expect_has(input_error([&] { read_stl(missing); }), {missing, "cannot open"});
}
