// Linked-cell neighbour search (O(N)) for the Verlet list: all pairs i < j whose surface gap
// |x_i - x_j| - r_i - r_j is at most the skin. Cells are at least 2 r_max + skin wide, so a
// particle's partners lie in the 27 cells around it; each pair is looked at once, from the half of
// them with the larger cell numbers. Rows come out sorted by partner, identical for any thread
// count. Also the orders in which particles are re-sorted for locality: the cell order (the
// grid's own, default) and a Morton space-filling curve.
#pragma once

#include <cstdint>
#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

// Cells are numbered row by row: axis[0] (the axis with the fewest cells) varies fastest,
// axis[2] (the most cells) slowest. A neighbour cell's number then differs by at most one plane
// of the two smaller axes: particles sorted by cell number keep all their neighbours within that
// distance in memory, and two threads' halves of them meet at a single plane of cells.
struct CellGrid {
  Vec3 origin;
  double cell = 0.0;
  int n[3] = {1, 1, 1};     // cells along x, y, z
  int axis[3] = {0, 1, 2};  // the axes from the fastest-varying to the slowest
  // linear index of the integer cell coordinates c (along x, y, z)
  std::size_t index(const int c[3]) const {
    return (static_cast<std::size_t>(c[axis[2]]) * static_cast<std::size_t>(n[axis[1]]) +
            static_cast<std::size_t>(c[axis[1]])) *
               static_cast<std::size_t>(n[axis[0]]) +
           static_cast<std::size_t>(c[axis[0]]);
  }
  std::size_t cells() const {
    return static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) *
           static_cast<std::size_t>(n[2]);
  }
  std::size_t cell_of(const Vec3& x, int c[3]) const;  // the linear index; fills c
};

// Builds a grid that covers the points with cells of at least `min_cell`, at most ~8 cells per
// point (larger cells for sparse clouds).
CellGrid make_grid(const std::vector<Vec3>& position, double min_cell);
// The same grid for `count` points within [lo, hi] (a domain decomposition's whole cloud, from
// the ranks' bounds: the same grid on every rank).
CellGrid make_grid(const Vec3& lo, const Vec3& hi, std::size_t count, double min_cell);

// Verlet list candidates in CSR form: partners of i in [start[i], start[i+1]). simd: the
// candidate test eight at a time where the processor has AVX-512 (the same list; tests switch
// it off to compare; WETDEM_SIMD=0 does too).
void find_pairs(const std::vector<Vec3>& position, const std::vector<double>& radius, double skin,
                std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& partner,
                bool simd = true);
bool search_simd_available();

// How particles are re-sorted at list builds (neighbor.sort_order).
enum class SortOrder {
  Cells,  // by the grid's cell number (CellGrid): neighbours within one plane of cells
  Morton  // along a Morton (Z-order) space-filling curve over the cells
};

// The particle order by `how` over cells of at least `cell` (ties by index): order[k] is the
// particle that goes to place k. Both orders are the same for any thread count.
std::vector<std::uint32_t> sort_order(const std::vector<Vec3>& position, double cell,
                                      SortOrder how);
// The order by `how` over grid g, ties by id (so that it depends on the particles alone, not on
// where they stand in the arrays: the same relative order on every rank); key[i]: particle i's
// cell key (Particles::order_code).
std::vector<std::uint32_t> sort_order(const std::vector<Vec3>& position,
                                      const std::vector<std::uint32_t>& id, const CellGrid& g,
                                      SortOrder how, std::vector<std::uint64_t>& key);

}  // namespace wetdem
