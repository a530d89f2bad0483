// Meshes for the mesh tests (test_mesh_*.cpp): a cube's twelve outward triangles, an STL writer
// of either encoding, a triangle soup as an StlFile.
//
// The ASCII writer puts triangle i's lines at fixed places, which the tests' expected line
// numbers use: "solid" on line 1, then per triangle 7 lines: facet (2 + 7 i), outer loop, vertex
// k (4 + 7 i + k), endloop, endfacet; "endsolid" on line 2 + 7 n.
#pragma once

#include <fmt/format.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "wetdem/core/vec3.hpp"
#include "wetdem/mesh/stl.hpp"
#include "wetdem/mesh/triangle_mesh.hpp"

namespace wetdem::test {

using Corners = std::array<Vec3, 3>;

inline std::size_t facet_line(std::size_t i) {
  return 2 + 7 * i;
}
inline std::size_t vertex_line(std::size_t i, int k) {
  return 4 + 7 * i + static_cast<std::size_t>(k);
}

inline Vec3 unit_normal(const Corners& t) {
  const Vec3 c = cross(t[1] - t[0], t[2] - t[0]);
  return c * (1.0 / norm(c));
}

inline Corners reversed(const Corners& t) {
  return {t[0], t[2], t[1]};
}

// The cube [lo, hi] as 12 triangles with outward normals, two per face, faces in the order -x,
// +x, -y, +y, -z, +z. Each face is split along the diagonal from its (u, v) = (0, 0) corner,
// unless that diagonal holds the corner `avoid` (then along the other one).
inline std::vector<Corners> cube_triangles(const Vec3& lo, const Vec3& hi,
                                           const Vec3* avoid = nullptr) {
  std::vector<Corners> out;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      auto corner = [&](int cu, int cv) {
        double c[3];
        const double l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
        c[axis] = side ? h[axis] : l[axis];
        c[u] = cu ? h[u] : l[u];
        c[v] = cv ? h[v] : l[v];
        return Vec3{c[0], c[1], c[2]};
      };
      const Vec3 q[4] = {corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)};
      Corners t1{q[0], q[1], q[2]}, t2{q[0], q[2], q[3]};
      if (avoid && (q[0] == *avoid || q[2] == *avoid)) {
        t1 = {q[0], q[1], q[3]};
        t2 = {q[1], q[2], q[3]};
      }
      double outward[3] = {0, 0, 0};
      outward[axis] = side ? 1.0 : -1.0;
      const Vec3 out_dir{outward[0], outward[1], outward[2]};
      if (dot(unit_normal(t1), out_dir) < 0) t1 = reversed(t1);
      if (dot(unit_normal(t2), out_dir) < 0) t2 = reversed(t2);
      out.push_back(t1);
      out.push_back(t2);
    }
  return out;
}

inline std::string ascii_stl(const std::string& name, const std::vector<Corners>& triangles) {
  std::string s = "solid " + name + "\n";
  for (const auto& t : triangles) {
    const Vec3 n = unit_normal(t);
    s += fmt::format("  facet normal {} {} {}\n    outer loop\n", n.x, n.y, n.z);
    for (const Vec3& p : t) s += fmt::format("      vertex {} {} {}\n", p.x, p.y, p.z);
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid " + name + "\n";
}

inline std::string binary_stl(const std::string& header, const std::vector<Corners>& triangles) {
  std::string s(80, '\0');
  std::memcpy(s.data(), header.data(), std::min<std::size_t>(header.size(), 80));
  auto put_u32 = [&](std::uint32_t x) {
    for (int b = 0; b < 4; ++b) s.push_back(static_cast<char>((x >> (8 * b)) & 0xffu));
  };
  auto put_f32 = [&](double x) {
    std::uint32_t u;
    const auto f = static_cast<float>(x);
    std::memcpy(&u, &f, 4);
    put_u32(u);
  };
  put_u32(static_cast<std::uint32_t>(triangles.size()));
  for (const auto& t : triangles) {
    const Vec3 n = unit_normal(t);
    put_f32(n.x);
    put_f32(n.y);
    put_f32(n.z);
    for (const Vec3& p : t) {
      put_f32(p.x);
      put_f32(p.y);
      put_f32(p.z);
    }
    s.push_back('\0');
    s.push_back('\0');
  }
  return s;
}

// A directory of this test process's own (under the system's temporary directory), and a file
// of the given bytes in it; its path.
inline std::filesystem::path test_temp_dir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() /
        fmt::format("wetdem_mesh_tests_{}", static_cast<long>(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}
inline std::string write_test_file(const std::string& name, const std::string& bytes) {
  const std::filesystem::path p = test_temp_dir() / name;
  std::ofstream out(p, std::ios::binary);
  out << bytes;
  return p.string();
}

// The rectangle o + s u + t v (s, t in [0, 1]) as n x n cells of two triangles, each cell cut
// along its diagonal from (s, t) = (0, 0); the triangles' normals along u x v.
inline std::vector<Corners> rectangle(const Vec3& o, const Vec3& u, const Vec3& v, int n) {
  std::vector<Corners> out;
  const double h = 1.0 / n;
  auto at = [&](int i, int j) { return o + (i * h) * u + (j * h) * v; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      out.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      out.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return out;
}

inline StlFile soup(const std::string& origin, const std::vector<Corners>& triangles) {
  StlFile stl;
  stl.origin = origin;
  stl.encoding = StlEncoding::Binary;
  for (const auto& t : triangles) stl.triangles.push_back({t, unit_normal(t), 0});
  return stl;
}

inline MeshBuild mesh_of(const std::vector<Corners>& triangles, const MeshOptions& options = {}) {
  return build_triangle_mesh(soup("test mesh", triangles), options);
}

}  // namespace wetdem::test
