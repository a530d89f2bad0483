#include "wetdem/neighbor/linked_cells.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "wetdem/core/error.hpp"

namespace wetdem {

std::size_t CellGrid::cell_of(const Vec3& x, int c[3]) const {
  const double inv = 1.0 / cell;
  c[0] = std::clamp(static_cast<int>((x.x - origin.x) * inv), 0, n[0] - 1);
  c[1] = std::clamp(static_cast<int>((x.y - origin.y) * inv), 0, n[1] - 1);
  c[2] = std::clamp(static_cast<int>((x.z - origin.z) * inv), 0, n[2] - 1);
  return index(c);
}

CellGrid make_grid(const std::vector<Vec3>& position, double min_cell) {
  CellGrid g;
  if (position.empty()) {
    g.cell = min_cell;
    return g;
  }
  Vec3 lo = position[0], hi = position[0];
  for (const auto& p : position) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  g.origin = lo;
  double cell = min_cell;
  const double max_cells = 8.0 * static_cast<double>(position.size()) + 64.0;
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

void find_pairs(const std::vector<Vec3>& position, const std::vector<double>& radius, double skin,
                std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& partner) {
  const std::size_t n = position.size();
  start.assign(n + 1, 0);
  partner.clear();
  if (n == 0) return;
  const double r_max = *std::max_element(radius.begin(), radius.end());
  const CellGrid g = make_grid(position, 2.0 * r_max + skin);
  const std::size_t cells = g.cells();

  // bin the particles (counting sort, ascending index inside each cell)
  std::vector<std::uint32_t> cell_start(cells + 1, 0), cell_of(n), members(n);
  std::vector<int> coords(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of[i] = static_cast<std::uint32_t>(g.cell_of(position[i], &coords[3 * i]));
    ++cell_start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_start[c + 1] += cell_start[c];
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) members[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  // contiguous chunks of particles, taken by the threads as they come free (the cost per
  // particle varies with the packing); the chunks' rows are joined in order, so the list is the
  // same for any thread count
  const int threads = n >= 1024 ? omp_get_max_threads() : 1;
  const std::size_t chunks = threads > 1 ? 16 * static_cast<std::size_t>(threads) : 1;
  std::vector<std::vector<std::uint32_t>> part(chunks);
  std::vector<std::uint32_t> count(n, 0);
#pragma omp parallel num_threads(threads)
  {
    std::vector<std::uint32_t> row;
#pragma omp for schedule(dynamic, 1)
    for (std::size_t chunk = 0; chunk < chunks; ++chunk) {
      const std::size_t b = n * chunk / chunks, e = n * (chunk + 1) / chunks;
      auto& out = part[chunk];
      out.reserve(4 * (e - b));
      for (std::size_t i = b; i < e; ++i) {
        const Vec3 xi = position[i];
        const double ri = radius[i];
        const int* c = &coords[3 * i];
        // the three cells of a row along the fastest axis are consecutive, and so are their
        // members
        const int a0 = g.axis[0], a1 = g.axis[1], a2 = g.axis[2];
        const int f0 = std::max(c[a0] - 1, 0), f1 = std::min(c[a0] + 1, g.n[a0] - 1);
        std::size_t cnt = 0;
        for (int d2 = -1; d2 <= 1; ++d2) {
          const int s2 = c[a2] + d2;
          if (s2 < 0 || s2 >= g.n[a2]) continue;
          for (int d1 = -1; d1 <= 1; ++d1) {
            const int s1 = c[a1] + d1;
            if (s1 < 0 || s1 >= g.n[a1]) continue;
            const std::size_t base =
                (static_cast<std::size_t>(s2) * static_cast<std::size_t>(g.n[a1]) +
                 static_cast<std::size_t>(s1)) *
                static_cast<std::size_t>(g.n[a0]);
            const std::uint32_t m0 = cell_start[base + static_cast<std::size_t>(f0)],
                                m1 = cell_start[base + static_cast<std::size_t>(f1) + 1];
            if (row.size() < cnt + (m1 - m0)) row.resize(2 * (cnt + (m1 - m0)));
            std::uint32_t* r = row.data();
            // without branches: every member is written, kept when j > i and within reach
            for (std::uint32_t m = m0; m < m1; ++m) {
              const std::uint32_t j = members[m];
              const double reach = ri + radius[j] + skin;
              r[cnt] = j;
              cnt += static_cast<std::size_t>((j > i) & (norm2(position[j] - xi) <= reach * reach));
            }
          }
        }
        // rows are short (a few partners): insertion sort
        std::uint32_t* r = row.data();
        for (std::size_t a = 1; a < cnt; ++a) {
          const std::uint32_t v = r[a];
          std::size_t q = a;
          for (; q > 0 && r[q - 1] > v; --q) r[q] = r[q - 1];
          r[q] = v;
        }
        count[i] = static_cast<std::uint32_t>(cnt);
        out.insert(out.end(), row.begin(), row.begin() + static_cast<std::ptrdiff_t>(cnt));
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) start[i + 1] = start[i] + count[i];
  partner.resize(start[n]);
  {
    std::size_t at = 0;
    for (const auto& p : part) {
      std::copy(p.begin(), p.end(), partner.begin() + static_cast<std::ptrdiff_t>(at));
      at += p.size();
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
  const std::size_t n = position.size();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  if (n == 0) return order;
  const CellGrid g = make_grid(position, cell);
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    int c[3];
    const std::size_t number = g.cell_of(position[i], c);
    key[i] = how == SortOrder::Cells ? number
                                     : spread_bits(static_cast<std::uint64_t>(c[0])) |
                                           spread_bits(static_cast<std::uint64_t>(c[1])) << 1 |
                                           spread_bits(static_cast<std::uint64_t>(c[2])) << 2;
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return key[a] != key[b] ? key[a] < key[b] : a < b;
  });
  return order;
}

}  // namespace wetdem
