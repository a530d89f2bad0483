// STL files (issue 39: triangle-mesh walls): the reader of ASCII and binary STL, and the placement
// of the mesh in the scene (unit scale, rotation, translation) applied as the file is read.
//
// Formats (the 3D Systems StereoLithography Interface Specification, 1989):
//   binary: an 80-byte header, a little-endian uint32 triangle count n, then n records of 50
//           bytes: 12 little-endian float32 (the normal, then the three vertices) and a uint16
//           "attribute byte count"; the file is 84 + 50 n bytes.
//   ASCII:  solid <name>
//             facet normal <nx> <ny> <nz>
//               outer loop
//                 vertex <x> <y> <z>      (three times)
//               endloop
//             endfacet ...
//           endsolid <name>
//           (keywords in any case; several solids one after the other are read as one mesh).
// Which one a file is: a file of 84 + 50 n bytes, n its count, is binary, even if its header
// begins with "solid" (many exporters write "solid <name>" into the binary header); otherwise a
// file that begins with "solid" and holds only text is ASCII; anything else is refused, a binary
// file of the wrong size with the size it has and the size its count asks for.
//
// The stored facet normal is kept for information only: a triangle's orientation is its vertex
// order (right-hand rule), which the specification requires the normal to agree with, and many
// writers leave the normal zero.
//
// Placement: x_scene = R(axis, angle) (scale x_file) + translation, with R the rotation by `angle`
// (right-handed) about `axis` through the origin (Rodrigues' formula:
// R v = v cos(a) + (k x v) sin(a) + k (k . v)(1 - cos(a)), k = axis / |axis|). Normals rotate
// only.
//
// Errors are InputErrors naming the file and: for a binary file its byte count and the expected
// one, or the triangle (counted from 0 in file order) and its bytes; for an ASCII file the line.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

// Where the file's mesh goes in the scene.
struct MeshPlacement {
  double scale = 1.0;           // metres per file unit (1e-3 for a file in millimetres), > 0
  Vec3 rotation_axis{0, 0, 1};  // [-], any length > 0
  double rotation_angle = 0.0;  // [rad], right-handed about rotation_axis
  Vec3 translation;             // [m], applied after scaling and rotating

  // Throws an InputError naming `origin` for a scale <= 0 or not finite, a zero or non-finite
  // axis, a non-finite angle or translation.
  void validate(const std::string& origin) const;
  // x_scene of a file point; rotate(): of a direction (no scale, no translation)
  Vec3 place(const Vec3& x_file) const;
  Vec3 rotate(const Vec3& v) const;
};

enum class StlEncoding { Ascii, Binary };

struct StlTriangle {
  std::array<Vec3, 3> vertices;  // [m], placed
  Vec3 stored_normal;            // as the file has it, rotated [-]
  std::size_t line = 0;          // ASCII: the line of its "facet"; binary: 0
};

struct StlFile {
  std::string origin;  // the path (or what the caller named the bytes)
  std::string name;    // the solid's name (ASCII) or the header's text (binary), trimmed
  StlEncoding encoding = StlEncoding::Ascii;
  std::vector<StlTriangle> triangles;  // in file order

  // "triangle 5 (line 37)" for ASCII, "triangle 5" for binary (counted from 0)
  std::string describe_triangle(std::size_t index) const;
};

// Which encoding the bytes are in; throws an InputError for bytes that are neither (see the top).
StlEncoding detect_stl_encoding(std::string_view bytes, const std::string& origin);

// Reads STL bytes (either encoding) and places the triangles. Throws InputError.
StlFile parse_stl(std::string_view bytes, const std::string& origin,
                  const MeshPlacement& placement = {});

// Reads an STL file. Throws InputError (also when it cannot be opened).
StlFile read_stl(const std::string& path, const MeshPlacement& placement = {});

}  // namespace wetdem
