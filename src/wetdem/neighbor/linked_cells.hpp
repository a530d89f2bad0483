// Linked-cell neighbour search (O(N)) for the Verlet list: all pairs i < j whose surface gap
// |x_i - x_j| - r_i - r_j is at most the skin. Cells are at least 2 r_max + skin wide, so only
// the 27 surrounding cells are searched. Rows come out sorted by partner, identical for any thread
// count. Also the space-filling-curve (Morton) order used to re-sort particles for locality.
#pragma once

#include <cstdint>
#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

struct CellGrid {
  Vec3 origin;
  double cell = 0.0;
  int nx = 1, ny = 1, nz = 1;
  int cell_of(const Vec3& x, int c[3]) const;  // returns the linear index, fills integer coords
};

// Builds a grid that covers the points with cells of at least `min_cell`, at most ~8 cells per
// point (larger cells for sparse clouds).
CellGrid make_grid(const std::vector<Vec3>& position, double min_cell);

// Verlet list candidates in CSR form: partners of i in [start[i], start[i+1]).
void find_pairs(const std::vector<Vec3>& position, const std::vector<double>& radius, double skin,
                std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& partner);

// Particle order along a Morton curve over cells of size `cell` (ties by index): order[k] is the
// particle that goes to place k.
std::vector<std::uint32_t> morton_order(const std::vector<Vec3>& position, double cell);

}  // namespace wetdem
