#include "wetdem/neighbor/linked_cells.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "wetdem/core/error.hpp"
#include "wetdem/core/simd.hpp"
#include "wetdem/neighbor/search_kernel.hpp"

namespace wetdem {

std::size_t CellGrid::cell_of(const Vec3& x, int c[3]) const {
  const double inv = 1.0 / cell;
  c[0] = std::clamp(static_cast<int>((x.x - origin.x) * inv), 0, n[0] - 1);
  c[1] = std::clamp(static_cast<int>((x.y - origin.y) * inv), 0, n[1] - 1);
  c[2] = std::clamp(static_cast<int>((x.z - origin.z) * inv), 0, n[2] - 1);
  return index(c);
}

CellGrid make_grid(const std::vector<Vec3>& position, double min_cell) {
  if (position.empty()) {
    CellGrid g;
    g.cell = min_cell;
    return g;
  }
  Vec3 lo = position[0], hi = position[0];
  for (const auto& p : position) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  return make_grid(lo, hi, position.size(), min_cell);
}

CellGrid make_grid(const Vec3& lo, const Vec3& hi, std::size_t count, double min_cell) {
  CellGrid g;
  g.origin = lo;
  double cell = min_cell;
  const double max_cells = 8.0 * static_cast<double>(count) + 64.0;
  for (;;) {
    const double cx = std::floor((hi.x - lo.x) / cell) + 1;
    const double cy = std::floor((hi.y - lo.y) / cell) + 1;
    const double cz = std::floor((hi.z - lo.z) / cell) + 1;
    if (cx * cy * cz <= max_cells) {
      g.n[0] = static_cast<int>(cx);
      g.n[1] = static_cast<int>(cy);
      g.n[2] = static_cast<int>(cz);
      break;
    }
    cell *= 1.5;
    // positions spanning more than the largest double (or NaN) never fit: stop, do not loop
    if (!std::isfinite(cell))
      throw RunError(
          "the particle positions span no finite box (a coordinate is non-finite or "
          "beyond 1e307 m); the neighbour grid cannot be built");
  }
  g.cell = cell;
  // fewest cells fastest (ties: x before y before z)
  std::sort(g.axis, g.axis + 3,
            [&](int a, int b) { return g.n[a] != g.n[b] ? g.n[a] < g.n[b] : a < b; });
  return g;
}

bool search_simd_available() {
  return simd_target() != 0;
}

void find_pairs(const std::vector<Vec3>& position, const std::vector<double>& radius, double skin,
                std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& partner, bool simd) {
  simd = simd && search_simd_available();
  const std::size_t n = position.size();
  start.assign(n + 1, 0);
  partner.clear();
  if (n == 0) return;
  const double r_max = *std::max_element(radius.begin(), radius.end());
  const CellGrid g = make_grid(position, 2.0 * r_max + skin);
  const std::size_t cells = g.cells();

  // bin the particles (counting sort, ascending index inside each cell); slot[i]: i's place in
  // `members`
  std::vector<std::uint32_t> cell_start(cells + 1, 0), cell_of(n), members(n), slot(n);
  // the members' positions and radii in member order, for the vector candidate test
  // (padded: the vector test reads whole vectors, past a run's end, up to member_padding more)
  std::vector<double> member_xyzr(simd ? 4 * n + member_padding : 0);
  std::vector<std::uint32_t> member_index;
  std::vector<int> coords(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of[i] = static_cast<std::uint32_t>(g.cell_of(position[i], &coords[3 * i]));
    ++cell_start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_start[c + 1] += cell_start[c];
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      slot[i] = fill[cell_of[i]]++;
      members[slot[i]] = static_cast<std::uint32_t>(i);
    }
  }
  if (simd) {
    for (std::size_t m = 0; m < n; ++m) {
      const std::uint32_t i = members[m];
      member_xyzr[m] = position[i].x;
      member_xyzr[n + m] = position[i].y;
      member_xyzr[2 * n + m] = position[i].z;
      member_xyzr[3 * n + m] = radius[i];
    }
  }
  CellMembers member_view{members.data(), nullptr, nullptr, nullptr, nullptr};
  if (simd) {
    const double* xyzr = member_xyzr.data();
    member_index.assign(n + member_padding, 0);
    std::copy(members.begin(), members.end(), member_index.begin());
    member_view = {member_index.data(), xyzr, xyzr + n, xyzr + 2 * n, xyzr + 3 * n};
  }

  // Half the stencil: each pair is looked at once, from the particle in the cell with the
  // smaller number (the same cell: from the smaller index). Those are i's own cell after i, the
  // next cell of its row along the fastest axis, the three cells of the next row and the nine of
  // the next plane: five runs of consecutive cells, whose members are consecutive. A pair found
  // from its larger index (a particle that left the cell order since the last re-sort) goes to
  // the other particle's row afterwards. One contiguous chunk of particles per thread (threads
  // that take small chunks as they come free each touch the whole grid: 30 % slower here); every
  // row is sorted at the end, so the list is the same for any thread count.
  const int threads = n >= 1024 ? omp_get_max_threads() : 1;
  const auto chunks = static_cast<std::size_t>(threads);
  struct Chunk {
    std::vector<std::uint32_t> own;        // the rows of the chunk's particles, in order
    std::vector<std::uint32_t> elsewhere;  // pairs (row, partner) found from their larger index
  };
  std::vector<Chunk> part(chunks);
  std::vector<std::uint32_t> count(n, 0), foreign(n + 1, 0);
  const int a0 = g.axis[0], a1 = g.axis[1], a2 = g.axis[2];
  // the number of the first cell of row s1 of plane s2
  auto row_base = [&](int s2, int s1) {
    return (static_cast<std::size_t>(s2) * static_cast<std::size_t>(g.n[a1]) +
            static_cast<std::size_t>(s1)) *
           static_cast<std::size_t>(g.n[a0]);
  };
#pragma omp parallel num_threads(threads)
  {
    std::vector<std::uint32_t> larger, smaller;  // a particle's partners found, by side
#pragma omp for schedule(static)
    for (std::size_t chunk = 0; chunk < chunks; ++chunk) {
      const std::size_t b = n * chunk / chunks, e = n * (chunk + 1) / chunks;
      // (filled here and moved in at the end: the threads' chunks, side by side in `part`,
      // would share cache lines, written at every pair found)
      Chunk out;
      out.own.reserve(4 * (e - b));
      for (std::size_t i = b; i < e; ++i) {
        const Vec3 xi = position[i];
        const double ri = radius[i];
        const int* c = &coords[3 * i];
        // the five runs of members: i's own cell after i and the next cell of the row; the
        // next row of the plane; the three rows of the next plane
        const auto f0 = static_cast<std::size_t>(std::max(c[a0] - 1, 0));
        const auto f1 = static_cast<std::size_t>(std::min(c[a0] + 1, g.n[a0] - 1)) + 1;
        std::uint32_t run[5][2];
        int runs = 0;
        run[runs][0] = slot[i] + 1;
        run[runs++][1] = cell_start[row_base(c[a2], c[a1]) + f1];
        if (c[a1] + 1 < g.n[a1]) {
          const std::size_t base = row_base(c[a2], c[a1] + 1);
          run[runs][0] = cell_start[base + f0];
          run[runs++][1] = cell_start[base + f1];
        }
        if (c[a2] + 1 < g.n[a2]) {
          for (int s1 = std::max(c[a1] - 1, 0); s1 <= std::min(c[a1] + 1, g.n[a1] - 1); ++s1) {
            const std::size_t base = row_base(c[a2] + 1, s1);
            run[runs][0] = cell_start[base + f0];
            run[runs++][1] = cell_start[base + f1];
          }
        }
        std::size_t total = 0;
        for (int q = 0; q < runs; ++q) total += run[q][1] - run[q][0];
        if (larger.size() < total + member_padding) {
          larger.resize(2 * total + member_padding);
          smaller.resize(2 * total + member_padding);
        }
        // without branches: every member is written to both, kept on its side when within reach
        std::uint32_t* up = larger.data();
        std::uint32_t* down = smaller.data();
        std::size_t n_up = 0, n_down = 0;
        if (simd) {
          const double x3[3] = {xi.x, xi.y, xi.z};
          for (int q = 0; q < runs; ++q)
            near_members_simd(member_view, run[q][0], run[q][1], static_cast<std::uint32_t>(i), x3,
                              ri, skin, up, n_up, down, n_down);
        }
        for (int q = 0; q < runs && !simd; ++q) {
          for (std::uint32_t m = run[q][0]; m < run[q][1]; ++m) {
            const std::uint32_t j = members[m];
            const double reach = ri + radius[j] + skin;
            const bool near = norm2(position[j] - xi) <= reach * reach;
            up[n_up] = j;
            down[n_down] = j;
            n_up += static_cast<std::size_t>(near & (j > i));
            n_down += static_cast<std::size_t>(near & (j < i));
          }
        }
        count[i] = static_cast<std::uint32_t>(n_up);
        out.own.insert(out.own.end(), up, up + n_up);
        for (std::size_t q = 0; q < n_down; ++q)
          out.elsewhere.insert(out.elsewhere.end(), {down[q], static_cast<std::uint32_t>(i)});
      }
      part[chunk] = std::move(out);
    }
  }
  // rows: the pairs found from their smaller index, then those found from the larger one
  for (const Chunk& c : part)
    for (std::size_t q = 0; q < c.elsewhere.size(); q += 2) ++foreign[c.elsewhere[q] + 1];
  std::size_t total = 0;
  for (std::size_t i = 0; i < n; ++i) total += std::size_t{count[i]} + foreign[i + 1];
  check_32bit_count(total, "neighbour list");
  for (std::size_t i = 0; i < n; ++i) start[i + 1] = start[i] + count[i] + foreign[i + 1];
  partner.resize(start[n]);
#pragma omp parallel for schedule(static) num_threads(threads)  // (each thread its own chunk)
  for (std::size_t chunk = 0; chunk < chunks; ++chunk) {
    const std::size_t b = n * chunk / chunks, e = n * (chunk + 1) / chunks;
    const std::uint32_t* from = part[chunk].own.data();
    for (std::size_t i = b; i < e; ++i) {
      std::copy(from, from + count[i], partner.begin() + start[i]);
      from += count[i];
    }
  }
  if (start[n] > 0) {
    std::vector<std::uint32_t> fill(n);
    for (std::size_t i = 0; i < n; ++i) fill[i] = start[i] + count[i];
    for (const Chunk& c : part)
      for (std::size_t q = 0; q < c.elsewhere.size(); q += 2)
        partner[fill[c.elsewhere[q]]++] = c.elsewhere[q + 1];
  }
  // rows are short (a few partners): insertion sort
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t* r = partner.data() + start[i];
    const std::size_t len = start[i + 1] - start[i];
    for (std::size_t a = 1; a < len; ++a) {
      const std::uint32_t v = r[a];
      std::size_t q = a;
      for (; q > 0 && r[q - 1] > v; --q) r[q] = r[q - 1];
      r[q] = v;
    }
  }
}

namespace {
std::uint64_t spread_bits(std::uint64_t v) {  // 21 bits -> every third bit
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

std::vector<std::uint32_t> sort_order(const std::vector<Vec3>& position, double cell,
                                      SortOrder how) {
  std::vector<std::uint32_t> index(position.size());
  std::iota(index.begin(), index.end(), 0u);
  std::vector<std::uint64_t> key;
  return sort_order(position, index, make_grid(position, cell), how, key);
}

std::vector<std::uint32_t> sort_order(const std::vector<Vec3>& position,
                                      const std::vector<std::uint32_t>& id, const CellGrid& g,
                                      SortOrder how, std::vector<std::uint64_t>& key) {
  const std::size_t n = position.size();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  key.assign(n, 0);
  if (n == 0) return order;
  for (std::size_t i = 0; i < n; ++i) {
    int c[3];
    const std::size_t number = g.cell_of(position[i], c);
    key[i] = how == SortOrder::Cells ? number
                                     : spread_bits(static_cast<std::uint64_t>(c[0])) |
                                           spread_bits(static_cast<std::uint64_t>(c[1])) << 1 |
                                           spread_bits(static_cast<std::uint64_t>(c[2])) << 2;
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return key[a] != key[b] ? key[a] < key[b] : id[a] < id[b];
  });
  return order;
}

}  // namespace wetdem
