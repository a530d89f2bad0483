// Measures of the liquid's migration; the definitions are in migration.hpp.
#include "wetdem/analysis/migration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_set>

namespace wetdem {

namespace {
const double nan = std::numeric_limits<double>::quiet_NaN();

double node_distance(const MapGrid& g, int i, int j, const Vec3& c) {
  const double dx = g.x(i) - c.x, dy = g.y(j) - c.y;
  return std::sqrt(dx * dx + dy * dy);
}

// Bilinear value of a scalar map field at (x, y); NaN outside the grid or next to NaN nodes.
double sample(const Maps& m, const MapField& f, double x, double y) {
  const MapGrid& g = m.grid;
  const double fx = (x - g.x0) / g.h, fy = (y - g.y0) / g.h;
  const int i = static_cast<int>(std::floor(fx)), j = static_cast<int>(std::floor(fy));
  if (i < 0 || j < 0 || i + 1 >= g.nx || j + 1 >= g.ny) return nan;
  const double tx = fx - i, ty = fy - j;
  auto at = [&](int a, int b) {
    return f.data[static_cast<std::size_t>(b) * static_cast<std::size_t>(g.nx) +
                  static_cast<std::size_t>(a)];
  };
  return (1 - tx) * (1 - ty) * at(i, j) + tx * (1 - ty) * at(i + 1, j) +
         (1 - tx) * ty * at(i, j + 1) + tx * ty * at(i + 1, j + 1);
}
}  // namespace

Vec3 bed_centre(std::span<const Vec3> positions) {
  Vec3 c{0.0, 0.0, 0.0};
  if (positions.empty()) return c;
  for (const auto& x : positions) {
    c.x += x.x;
    c.y += x.y;
  }
  const double n = static_cast<double>(positions.size());
  return {c.x / n, c.y / n, 0.0};
}

std::vector<double> liquid_shells(std::span<const Vec3> positions, std::span<const double> liquid,
                                  int shells) {
  const std::size_t n = positions.size();
  std::vector<double> out(static_cast<std::size_t>(std::max(1, shells)), nan);
  if (n == 0 || liquid.size() != n) return out;
  const Vec3 c = bed_centre(positions);
  std::vector<std::pair<double, std::size_t>> order(n);
  for (std::size_t p = 0; p < n; ++p) {
    const double dx = positions[p].x - c.x, dy = positions[p].y - c.y;
    order[p] = {dx * dx + dy * dy, p};  // ties broken by index: the same on every machine
  }
  std::sort(order.begin(), order.end());
  const double mean = std::accumulate(liquid.begin(), liquid.end(), 0.0) / static_cast<double>(n);
  if (!(mean > 0.0)) return out;
  const std::size_t k_max = out.size();
  for (std::size_t k = 0; k < k_max; ++k) {
    const std::size_t from = k * n / k_max, to = (k + 1) * n / k_max;
    if (to <= from) continue;
    double s = 0.0;
    for (std::size_t r = from; r < to; ++r) s += liquid[order[r].second];
    out[k] = s / static_cast<double>(to - from) / mean;
  }
  return out;
}

std::vector<Vec3> ruptured_between(const Frame& a, const Frame& b, std::vector<double>* volumes) {
  std::unordered_set<std::uint64_t> later;
  later.reserve(b.bridge_a.size() * 2);
  for (std::size_t k = 0; k < b.bridge_a.size(); ++k)
    later.insert((static_cast<std::uint64_t>(b.bridge_a[k]) << 32) | b.bridge_b[k]);
  // frame ids are sorted: the index of an id by binary search
  auto index_of = [&](std::uint32_t id) -> std::ptrdiff_t {
    const auto it = std::lower_bound(a.id.begin(), a.id.end(), id);
    return it != a.id.end() && *it == id ? it - a.id.begin() : -1;
  };
  std::vector<Vec3> out;
  for (std::size_t k = 0; k < a.bridge_a.size(); ++k) {
    if (frame_is_wall(a.bridge_b[k]) || frame_is_wall(a.bridge_a[k])) continue;
    if (later.count((static_cast<std::uint64_t>(a.bridge_a[k]) << 32) | a.bridge_b[k])) continue;
    const auto i = index_of(a.bridge_a[k]), j = index_of(a.bridge_b[k]);
    if (i < 0 || j < 0) continue;
    const Vec3& xi = a.position[static_cast<std::size_t>(i)];
    const Vec3& xj = a.position[static_cast<std::size_t>(j)];
    out.push_back({0.5 * (xi.x + xj.x), 0.5 * (xi.y + xj.y), 0.5 * (xi.z + xj.z)});
    if (volumes) volumes->push_back(a.bridge_volume[k]);
  }
  return out;
}

double RuptureEvents::total() const {
  double t = 0.0;
  for (double w : weight) t += w;
  return t;
}

RuptureEvents ruptures_between(const Frame& a, const Frame& b) {
  RuptureEvents out;
  if (a.ruptures.size() != a.size() || b.ruptures.size() != b.size() ||
      a.released_liquid.size() != a.size() || b.released_liquid.size() != b.size()) {
    out.place = ruptured_between(a, b, &out.liquid);
    out.weight.assign(out.place.size(), 1.0);
    return out;
  }
  out.counted = true;
  // both frames sorted by id: walk them side by side
  std::size_t j = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    while (j < b.size() && b.id[j] < a.id[i]) ++j;
    if (j == b.size()) break;
    if (b.id[j] != a.id[i] || b.ruptures[j] <= a.ruptures[i]) continue;  // (gone, or none)
    out.place.push_back(a.position[i]);
    out.weight.push_back(0.5 * static_cast<double>(b.ruptures[j] - a.ruptures[i]));
    out.liquid.push_back(b.released_liquid[j] - a.released_liquid[i]);
  }
  return out;
}

double weighted_distance(const Maps& m, const std::string& field, const Vec3& c) {
  const MapField* f = m.find(field);
  const MapField* phi = m.find("solid_fraction");
  const MapField* speed = m.find("flow_speed");
  if (!f || !phi || !speed || f->components != 1) return nan;
  double sf = 0, sfd = 0, sp = 0, spd2 = 0;
  for (int j = 0; j < m.grid.ny; ++j)
    for (int i = 0; i < m.grid.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * static_cast<std::size_t>(m.grid.nx) +
                            static_cast<std::size_t>(i);
      if (!std::isfinite(speed->data[k])) continue;  // outside the bed
      const double d = node_distance(m.grid, i, j, c);
      sp += phi->data[k];
      spd2 += phi->data[k] * d * d;
      if (std::isfinite(f->data[k]) && f->data[k] > 0.0) {
        sf += f->data[k];
        sfd += f->data[k] * d;
      }
    }
  if (!(sf > 0.0) || !(sp > 0.0)) return nan;
  return (sfd / sf) / std::sqrt(spd2 / sp);
}

double map_correlation(const Maps& m, const std::string& a, const std::string& b) {
  const MapField* fa = m.find(a);
  const MapField* fb = m.find(b);
  if (!fa || !fb || fa->components != 1 || fb->components != 1) return nan;
  double n = 0, sa = 0, sb = 0;
  for (std::size_t k = 0; k < fa->data.size(); ++k)
    if (std::isfinite(fa->data[k]) && std::isfinite(fb->data[k])) {
      n += 1;
      sa += fa->data[k];
      sb += fb->data[k];
    }
  if (n < 3) return nan;
  const double ma = sa / n, mb = sb / n;
  double saa = 0, sbb = 0, sab = 0;
  for (std::size_t k = 0; k < fa->data.size(); ++k)
    if (std::isfinite(fa->data[k]) && std::isfinite(fb->data[k])) {
      const double da = fa->data[k] - ma, db = fb->data[k] - mb;
      saa += da * da;
      sbb += db * db;
      sab += da * db;
    }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : nan;
}

double flowing_layer_depth(const Maps& m, const Vec3& c, const Vec3& up_n, double solid_min,
                           double fraction) {
  const MapField* phi = m.find("solid_fraction");
  const MapField* speed = m.find("flow_speed");
  if (!phi || !speed) return nan;
  const double step = 0.25 * m.grid.h;
  const double reach = m.grid.h * std::max(m.grid.nx, m.grid.ny);
  // the free surface: the farthest point along +up_n with the solid fraction above solid_min
  double top = nan;
  for (double s = 0.0; s < reach; s += step) {
    const double p = sample(m, *phi, c.x + s * up_n.x, c.y + s * up_n.y);
    if (!(p >= solid_min)) break;
    top = s;
  }
  if (!std::isfinite(top)) return nan;
  // the largest flow speed on the line below the surface
  std::vector<std::pair<double, double>> line;  // (depth, speed)
  for (double s = top; s > -reach; s -= step) {
    const double p = sample(m, *phi, c.x + s * up_n.x, c.y + s * up_n.y);
    if (!(p >= solid_min)) break;
    line.emplace_back(top - s, sample(m, *speed, c.x + s * up_n.x, c.y + s * up_n.y));
  }
  double vmax = 0.0;
  for (const auto& [d, v] : line)
    if (std::isfinite(v)) vmax = std::max(vmax, v);
  if (!(vmax > 0.0)) return nan;
  bool reached = false;
  for (const auto& [d, v] : line) {
    if (std::isfinite(v) && v >= fraction * vmax) reached = true;
    if (reached && std::isfinite(v) && v < fraction * vmax) return d;
  }
  return line.empty() ? nan : line.back().first;
}

double liquid_where_highest(const Maps& m, const std::string& field, double share) {
  const MapField* f = m.find(field);
  const MapField* lpp = m.find("liquid_per_particle");
  const MapField* phi = m.find("solid_fraction");
  if (!f || !lpp || !phi || f->components != 1) return nan;
  std::vector<std::size_t> bed;
  for (std::size_t k = 0; k < f->data.size(); ++k)
    if (std::isfinite(f->data[k]) && std::isfinite(lpp->data[k])) bed.push_back(k);
  if (bed.size() < 10) return nan;
  std::vector<double> values;
  for (auto k : bed) values.push_back(f->data[k]);
  std::sort(values.begin(), values.end());
  const auto cut =
      static_cast<std::size_t>(std::clamp((1.0 - share) * static_cast<double>(values.size()), 0.0,
                                          static_cast<double>(values.size() - 1)));
  const double threshold = values[cut];
  double all = 0, all_w = 0, top = 0, top_w = 0;
  for (auto k : bed) {
    all += phi->data[k] * lpp->data[k];
    all_w += phi->data[k];
    if (f->data[k] >= threshold) {
      top += phi->data[k] * lpp->data[k];
      top_w += phi->data[k];
    }
  }
  return all_w > 0 && top_w > 0 && all > 0 ? (top / top_w) / (all / all_w) : nan;
}

double lower_half_mean(const Maps& m, const std::string& field, const Vec3& c, const Vec3& up) {
  const MapField* f = m.find(field);
  if (!f || f->components != 1) return nan;
  const double vc = c.x * up.x + c.y * up.y;
  double s = 0, n = 0;
  for (int j = 0; j < m.grid.ny; ++j)
    for (int i = 0; i < m.grid.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * static_cast<std::size_t>(m.grid.nx) +
                            static_cast<std::size_t>(i);
      if (!std::isfinite(f->data[k])) continue;
      if (m.grid.x(i) * up.x + m.grid.y(j) * up.y >= vc) continue;
      s += f->data[k];
      n += 1;
    }
  return n > 0 ? s / n : nan;
}

}  // namespace wetdem
