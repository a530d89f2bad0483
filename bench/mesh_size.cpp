// What a mesh wall's size costs a contact query (issue 39: a mesh of 1e5 triangles should cost
// no more than 1.2x one of 1e3 triangles at the same contacts). A flat floor of square cells
// `cell` wide, each two triangles, n x n cells (2 n^2 triangles), and the same beads over its
// central 40 x 40 mm: their centres at random places from 0.9 r to r + skin above it (the
// contacts and near contacts of a settled bed), the same for every mesh size. Times
// mesh_wall_contacts (the broad phase of the triangle grid and the contact rule, as each force
// pass and list build ask it) over all beads, best of R rounds, and prints ns per query and the
// contacts found (equal for every size: the same contacts).
//
//   wetdem_bench_mesh [--beads 20000] [--rounds 7] [--cell 0.002]
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "wetdem/walls/mesh_wall.hpp"

using namespace wetdem;

namespace {
double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// the floor y = 0 over [-half, half]^2 in x and z as n x n cells of two triangles, facing +y
MeshWallGeometry floor_of(int n, double cell, double reach) {
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  const double half = 0.5 * n * cell;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) points.push_back({-half + i * cell, 0.0, -half + j * cell});
  auto at = [&](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
      triangles.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
    }
  MeshWallGeometry g;
  g.file = fmt::format("floor of {} triangles", triangles.size());
  MeshBuild built = build_triangle_mesh(indexed_triangles(g.file, points, triangles));
  g.mesh = std::move(built.mesh);
  g.grid = TriangleGrid(g.mesh, reach);
  return g;
}
}  // namespace

int main(int argc, char** argv) {
  std::size_t beads = 20000;
  int rounds = 7;
  double cell = 0.002;
  for (int k = 1; k + 1 < argc; k += 2) {
    const std::string key = argv[k], value = argv[k + 1];
    if (key == "--beads")
      beads = std::stoul(value);
    else if (key == "--rounds")
      rounds = std::stoi(value);
    else if (key == "--cell")
      cell = std::stod(value);
    else {
      fmt::print(stderr, "unknown option {} (allowed: --beads, --rounds, --cell)\n", key);
      return 2;
    }
  }
  const double r = 1.25e-3, skin = 2.5e-4;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> across(-0.02, 0.02), above(0.9 * r, r + skin);
  std::vector<Vec3> x(beads);
  for (Vec3& p : x) p = {across(rng), above(rng), across(rng)};
  fmt::print(
      "mesh size against the cost of a contact query: {} beads over 40 x 40 mm, cells of "
      "{} mm, best of {} rounds\n",
      beads, cell * 1e3, rounds);
  fmt::print("{:>10} {:>14} {:>10} {:>12}\n", "triangles", "ns per query", "contacts",
             "grid cells");
  // from 40 x 40 mm (2 n^2 ~ 800 triangles at 2 mm) out to some 1e5 and 1e6 triangles
  for (const int n : {20, 22, 224, 708}) {
    const MeshWallGeometry g = floor_of(n, cell, r + skin);
    MeshQueryScratch scratch;
    std::vector<MeshContact> found;
    double best = 1e300;
    std::size_t contacts = 0;
    for (int round = 0; round < rounds; ++round) {
      contacts = 0;
      const double t0 = seconds_now();
      for (const Vec3& p : x) {
        mesh_wall_contacts(g, p, r, 0.0, scratch, found);
        contacts += found.size();
      }
      best = std::min(best, seconds_now() - t0);
    }
    fmt::print("{:>10} {:>14.1f} {:>10} {:>12}\n", g.mesh.triangle_count(),
               1e9 * best / static_cast<double>(beads), contacts, g.grid.occupied_cells());
  }
  return 0;
}
