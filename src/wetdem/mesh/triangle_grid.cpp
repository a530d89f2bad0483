// The cell grid over a mesh's triangles (mesh/triangle_grid.hpp): the cell size, the binning by
// halving blocks of cells, the queries.
#include "wetdem/mesh/triangle_grid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "wetdem/core/error.hpp"
#include "wetdem/mesh/triangle_geometry.hpp"

namespace wetdem {

namespace {

double distance_to_triangle(const TriangleMesh& mesh, std::size_t t, const Vec3& x) {
  return norm(
      x - nearest_on_triangle(x, mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2)).point);
}

struct CellBox {
  std::int64_t lo[3], hi[3];  // inclusive
};

}  // namespace

bool TriangleGrid::cell_of(const Vec3& x, std::int64_t (&c)[3]) const {
  const double f[3] = {(x.x - origin_.x) / cell_, (x.y - origin_.y) / cell_,
                       (x.z - origin_.z) / cell_};
  for (int a = 0; a < 3; ++a) {
    if (!(f[a] >= 0.0 && f[a] < static_cast<double>(dims_[a]))) return false;
    c[a] = static_cast<std::int64_t>(std::floor(f[a]));
    if (c[a] >= dims_[a]) return false;
  }
  return true;
}

TriangleGrid::TriangleGrid(const TriangleMesh& mesh, double reach, double cell_size)
    : reach_(reach) {
  if (!(std::isfinite(reach) && reach >= 0.0))
    throw InputError(fmt::format("{}: the triangle grid's reach must be finite and >= 0, got {}",
                                 mesh.origin, reach));
  if (!(std::isfinite(cell_size) && cell_size >= 0.0))
    throw InputError(
        fmt::format("{}: the triangle grid's cell size must be finite and >= 0 (0: chosen), got {}",
                    mesh.origin, cell_size));
  const std::size_t n = mesh.triangle_count();
  if (n == 0) return;

  // each triangle's bounding box, grown by the reach
  std::vector<std::pair<Vec3, Vec3>> boxes(n);
  std::vector<double> longest(n);
  for (std::size_t t = 0; t < n; ++t) {
    const Vec3 &a = mesh.corner(t, 0), &b = mesh.corner(t, 1), &c = mesh.corner(t, 2);
    const Vec3 r{reach, reach, reach};
    boxes[t] = {
        Vec3{std::min({a.x, b.x, c.x}), std::min({a.y, b.y, c.y}), std::min({a.z, b.z, c.z})} - r,
        Vec3{std::max({a.x, b.x, c.x}), std::max({a.y, b.y, c.y}), std::max({a.z, b.z, c.z})} + r};
    longest[t] = std::sqrt(std::max({norm2(b - a), norm2(c - b), norm2(a - c)}));
    longest_edge_ = std::max(longest_edge_, longest[t]);
  }
  centre_.resize(n);
  bound_.resize(n);
  normal_.resize(n);
  edge_lines_.resize(n);
  for (std::size_t t = 0; t < n; ++t) {
    const Vec3 &a = mesh.corner(t, 0), &b = mesh.corner(t, 1), &c = mesh.corner(t, 2);
    centre_[t] = (1.0 / 3.0) * (a + b + c);
    // (a plane test needs a unit normal: one that is not, of a sliver, tests nothing)
    const double length = norm(mesh.normals[t]);
    normal_[t] = std::fabs(length - 1.0) < 1e-6 ? mesh.normals[t] : Vec3{};
    bound_[t] =
        std::sqrt(std::max({norm2(a - centre_[t]), norm2(b - centre_[t]), norm2(c - centre_[t])}));
    EdgeLines& lines = edge_lines_[t];
    if (norm2(normal_[t]) == 0.0) continue;
    for (int k = 0; k < 3; ++k) {
      const Vec3& from = mesh.corner(t, k);
      const Vec3& to = mesh.corner(t, (k + 1) % 3);
      const Vec3& other = mesh.corner(t, (k + 2) % 3);
      Vec3 m = cross(normal_[t], to - from);
      const double l = norm(m);
      if (!(l > 0.0)) {
        lines = {};
        break;
      }
      m = (1.0 / l) * m;
      if (dot(m, other - from) < 0.0) m = -1.0 * m;
      lines.normal[k] = m;
      lines.offset[k] = dot(m, from);
    }
  }
  const Vec3 grow{reach, reach, reach};
  origin_ = mesh.lower - grow;
  const Vec3 extent = mesh.upper + grow - origin_;

  auto set_cell = [&](double h) {
    cell_ = h;
    dims_[0] = static_cast<std::int64_t>(std::floor(extent.x / h)) + 1;
    dims_[1] = static_cast<std::int64_t>(std::floor(extent.y / h)) + 1;
    dims_[2] = static_cast<std::int64_t>(std::floor(extent.z / h)) + 1;
  };
  auto box_cells = [&](const std::pair<Vec3, Vec3>& box) {
    CellBox cb;
    const double lo[3] = {box.first.x, box.first.y, box.first.z};
    const double hi[3] = {box.second.x, box.second.y, box.second.z};
    const double o[3] = {origin_.x, origin_.y, origin_.z};
    for (int a = 0; a < 3; ++a) {
      cb.lo[a] = std::clamp<std::int64_t>(
          static_cast<std::int64_t>(std::floor((lo[a] - o[a]) / cell_)), 0, dims_[a] - 1);
      cb.hi[a] = std::clamp<std::int64_t>(
          static_cast<std::int64_t>(std::floor((hi[a] - o[a]) / cell_)), 0, dims_[a] - 1);
    }
    return cb;
  };
  // an upper bound of the entries: every cell of every grown box
  auto bound = [&]() {
    double entries = 0.0;
    for (const auto& box : boxes) {
      const CellBox cb = box_cells(box);
      entries += static_cast<double>(cb.hi[0] - cb.lo[0] + 1) *
                 static_cast<double>(cb.hi[1] - cb.lo[1] + 1) *
                 static_cast<double>(cb.hi[2] - cb.lo[2] + 1);
    }
    return entries;
  };
  auto too_many_cells = [&](double h) {
    const double cells = (std::floor(extent.x / h) + 1) * (std::floor(extent.y / h) + 1) *
                         (std::floor(extent.z / h) + 1);
    return cells > 4e18;  // the keys are 64-bit
  };

  if (cell_size > 0.0) {
    if (too_many_cells(cell_size))
      throw InputError(fmt::format(
          "{}: a triangle grid of {} m cells over a mesh {} x {} x {} m large has more cells "
          "than 64-bit keys address; choose larger cells",
          mesh.origin, cell_size, extent.x, extent.y, extent.z));
    set_cell(cell_size);
  } else {
    std::vector<double> sorted = longest;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 2),
                     sorted.end());
    double h = std::max(reach, sorted[n / 2]);
    if (!(h > 0.0)) h = std::max(norm(extent), 1e-300);
    while (too_many_cells(h)) h *= 2.0;
    set_cell(h);
    const double limit = 64.0 * static_cast<double>(n) + 4194304.0;
    while (bound() > limit) set_cell(cell_ * 2.0);
  }

  // binning: blocks of cells halved until a block is certainly out of reach or one cell
  std::vector<std::pair<std::uint64_t, std::uint32_t>> binned;
  binned.reserve(4 * n);
  std::vector<CellBox> stack;
  for (std::size_t t = 0; t < n; ++t) {
    const Vec3 &a = mesh.corner(t, 0), &b = mesh.corner(t, 1), &c = mesh.corner(t, 2);
    stack.clear();
    stack.push_back(box_cells(boxes[t]));
    while (!stack.empty()) {
      const CellBox cb = stack.back();
      stack.pop_back();
      const std::int64_t size[3] = {cb.hi[0] - cb.lo[0] + 1, cb.hi[1] - cb.lo[1] + 1,
                                    cb.hi[2] - cb.lo[2] + 1};
      const Vec3 centre = origin_ + Vec3{0.5 * static_cast<double>(cb.lo[0] + cb.hi[0] + 1),
                                         0.5 * static_cast<double>(cb.lo[1] + cb.hi[1] + 1),
                                         0.5 * static_cast<double>(cb.lo[2] + cb.hi[2] + 1)} *
                                        cell_;
      const double half_diagonal =
          0.5 * cell_ *
          std::sqrt(static_cast<double>(size[0] * size[0] + size[1] * size[1] + size[2] * size[2]));
      // the slack covers the rounding of the cell bounds against a query's floor()
      const double slack = 1e-9 * (reach + half_diagonal + cell_);
      const double distance = norm(centre - nearest_on_triangle(centre, a, b, c).point);
      if (distance > reach + half_diagonal + slack) continue;
      if (size[0] == 1 && size[1] == 1 && size[2] == 1) {
        binned.emplace_back(key(cb.lo[0], cb.lo[1], cb.lo[2]), static_cast<std::uint32_t>(t));
        continue;
      }
      const int axis =
          size[0] >= size[1] ? (size[0] >= size[2] ? 0 : 2) : (size[1] >= size[2] ? 1 : 2);
      const std::int64_t mid = cb.lo[axis] + size[axis] / 2;
      CellBox low = cb, high = cb;
      low.hi[axis] = mid - 1;
      high.lo[axis] = mid;
      stack.push_back(high);
      stack.push_back(low);
    }
  }
  // (key, triangle) sorted: each cell's triangles ascending
  std::sort(binned.begin(), binned.end());
  check_32bit_count(binned.size(), "triangle grid");
  list_.reserve(binned.size());
  cell_start_.reserve(binned.size() / 2 + 1);
  for (std::size_t i = 0; i < binned.size();) {
    std::size_t j = i;
    const auto begin = static_cast<std::uint32_t>(list_.size());
    while (j < binned.size() && binned[j].first == binned[i].first)
      list_.push_back(binned[j++].second);
    cell_start_.emplace(binned[i].first,
                        CellRange{begin, static_cast<std::uint32_t>(list_.size())});
    i = j;
  }
}

std::span<const std::uint32_t> TriangleGrid::candidates(const Vec3& x) const {
  std::int64_t c[3];
  if (list_.empty() || !cell_of(x, c)) return {};
  const auto it = cell_start_.find(key(c[0], c[1], c[2]));
  if (it == cell_start_.end()) return {};
  return {list_.data() + it->second.begin, list_.data() + it->second.end};
}

void TriangleGrid::triangles_within(const TriangleMesh& mesh, const Vec3& x, double d,
                                    std::vector<std::uint32_t>& out, double* nearest) const {
  out.clear();
  if (nearest != nullptr) *nearest = d;
  if (!(d >= 0.0) || list_.empty()) return;
  double least = d;
  auto within = [&](std::uint32_t t) {
    if (beyond(t, x, d)) return false;
    const double distance = distance_to_triangle(mesh, t, x);
    least = std::min(least, distance);
    return distance <= d;
  };
  if (d <= reach_) {
    for (const std::uint32_t t : candidates(x))
      if (within(t)) out.push_back(t);
    if (nearest != nullptr) *nearest = least;
    return;
  }
  // the cells of the cube of half-side d - reach about x, clamped to the grid
  const double half = d - reach_;
  const double lo[3] = {x.x - half, x.y - half, x.z - half};
  const double hi[3] = {x.x + half, x.y + half, x.z + half};
  const double o[3] = {origin_.x, origin_.y, origin_.z};
  std::int64_t c0[3], c1[3];
  for (int a = 0; a < 3; ++a) {
    const double f0 = std::floor((lo[a] - o[a]) / cell_), f1 = std::floor((hi[a] - o[a]) / cell_);
    if (f1 < 0.0 || f0 >= static_cast<double>(dims_[a])) return;  // the cube misses the grid
    c0[a] = f0 < 0.0 ? 0 : static_cast<std::int64_t>(f0);
    c1[a] = f1 >= static_cast<double>(dims_[a]) ? dims_[a] - 1 : static_cast<std::int64_t>(f1);
  }
  for (std::int64_t k = c0[2]; k <= c1[2]; ++k)
    for (std::int64_t j = c0[1]; j <= c1[1]; ++j)
      for (std::int64_t i = c0[0]; i <= c1[0]; ++i) {
        const auto it = cell_start_.find(key(i, j, k));
        if (it == cell_start_.end()) continue;
        out.insert(out.end(), list_.begin() + it->second.begin, list_.begin() + it->second.end);
      }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  out.erase(std::remove_if(out.begin(), out.end(), [&](std::uint32_t t) { return !within(t); }),
            out.end());
  if (nearest != nullptr) *nearest = least;
}

}  // namespace wetdem
