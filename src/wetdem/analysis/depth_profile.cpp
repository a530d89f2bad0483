#include "wetdem/analysis/depth_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "wetdem/core/constants.hpp"

namespace wetdem {

namespace {
double sphere_volume(double r) {
  return 4.0 / 3.0 * pi * r * r * r;
}
}  // namespace

DepthProfileAccumulator::DepthProfileAccumulator(double y_from, double y_to, double dy,
                                                 double width, double cutoff, double length_x,
                                                 double length_z, double density,
                                                 std::vector<bool> fixed, double contact_tolerance)
    : y_from_(y_from),
      dy_(dy),
      w_(width),
      cutoff_(cutoff),
      length_x_(length_x),
      length_z_(length_z),
      area_(length_x * length_z),
      density_(density),
      tolerance_(contact_tolerance),
      bins_(static_cast<std::size_t>(std::max(1.0, std::ceil((y_to - y_from) / dy)))),
      fixed_(std::move(fixed)),
      volume_(bins_),
      mass_(bins_),
      px_(bins_),
      py_(bins_),
      kin_(bins_),
      count_(bins_),
      liquid_(bins_),
      bridges_(bins_),
      contacts_(bins_) {}

template <class G>
void DepthProfileAccumulator::spread(double y, G&& g) const {
  const double reach = cutoff_ * w_;
  const double norm = 1.0 / (std::sqrt(2.0 * pi) * w_);
  const auto lo = static_cast<long>(std::floor((y - reach - y_from_) / dy_));
  const auto hi = static_cast<long>(std::floor((y + reach - y_from_) / dy_));
  for (long k = std::max(0L, lo); k <= std::min(static_cast<long>(bins_) - 1, hi); ++k) {
    const double s = y_from_ + (static_cast<double>(k) + 0.5) * dy_ - y;
    if (std::fabs(s) > reach) continue;
    g(static_cast<std::size_t>(k), norm * std::exp(-0.5 * s * s / (w_ * w_)));
  }
}

void DepthProfileAccumulator::add_frame(const Frame& f) {
  std::unordered_map<std::uint32_t, double> bridges;
  for (std::size_t b = 0; b < f.bridge_a.size(); ++b) {
    if (!frame_is_wall(f.bridge_a[b])) bridges[f.bridge_a[b]] += 1.0;
    if (!frame_is_wall(f.bridge_b[b])) bridges[f.bridge_b[b]] += 1.0;
  }
  const std::vector<int> contacts = contact_numbers(f, length_x_, length_z_, tolerance_);
  // the frame's own velocity profile first (for the temperature's fluctuations)
  std::vector<double> m(bins_, 0.0), px(bins_, 0.0), py(bins_, 0.0);
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (is_fixed(f.id[i])) continue;
    const double mi = density_ * sphere_volume(f.radius[i]);
    spread(f.position[i].y, [&](std::size_t k, double wgt) {
      m[k] += mi * wgt;
      px[k] += mi * f.velocity[i].x * wgt;
      py[k] += mi * f.velocity[i].y * wgt;
    });
  }
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double vi = sphere_volume(f.radius[i]);
    const bool fixed = is_fixed(f.id[i]);
    // the local mean velocity at the particle: the bin it is in
    const double yb = (f.position[i].y - y_from_) / dy_;
    const auto kb =
        static_cast<std::size_t>(std::clamp(std::floor(yb), 0.0, static_cast<double>(bins_ - 1)));
    const double ux = m[kb] > 0 ? px[kb] / m[kb] : 0.0;
    const double uy = m[kb] > 0 ? py[kb] / m[kb] : 0.0;
    const Vec3& v = f.velocity[i];
    const double fluct = (v.x - ux) * (v.x - ux) + (v.y - uy) * (v.y - uy) + v.z * v.z;
    const auto nb = bridges.find(f.id[i]);
    const double n_bridges = nb == bridges.end() ? 0.0 : nb->second;
    spread(f.position[i].y, [&](std::size_t k, double wgt) {
      volume_[k] += vi * wgt;
      if (fixed) return;
      const double mi = density_ * vi;
      mass_[k] += mi * wgt;
      px_[k] += mi * v.x * wgt;
      py_[k] += mi * v.y * wgt;
      kin_[k] += mi * fluct * wgt;
      count_[k] += wgt;
      liquid_[k] += f.liquid[i] * wgt;
      bridges_[k] += n_bridges * wgt;
      contacts_[k] += contacts[i] * wgt;
    });
  }
  ++frames_;
}

DepthProfile DepthProfileAccumulator::result() const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  DepthProfile p;
  p.y_from = y_from_;
  p.dy = dy_;
  p.frames = frames_;
  const double n = std::max<double>(1.0, static_cast<double>(frames_));
  for (std::size_t k = 0; k < bins_; ++k) {
    // where almost no mass is (above the surface) the averages are noise: NaN below phi 0.01
    const double phi = volume_[k] / (area_ * n);
    const bool some = mass_[k] > 0 && phi > 0.01;
    p.solid_fraction.push_back(phi);
    p.velocity_x.push_back(some ? px_[k] / mass_[k] : nan);
    p.velocity_y.push_back(some ? py_[k] / mass_[k] : nan);
    p.temperature.push_back(some ? kin_[k] / (3.0 * mass_[k]) : nan);
    p.liquid_per_particle.push_back(some && count_[k] > 0 ? liquid_[k] / count_[k] : nan);
    p.bridges_per_particle.push_back(some && count_[k] > 0 ? bridges_[k] / count_[k] : nan);
    p.coordination_number.push_back(some && count_[k] > 0 ? contacts_[k] / count_[k] : nan);
  }
  return p;
}

double frame_contact_tolerance(const Frame& f, int value_bytes) {
  if (value_bytes != 4) return 0.0;
  double largest = 0.0;
  for (const Vec3& x : f.position)
    largest = std::max({largest, std::fabs(x.x), std::fabs(x.y), std::fabs(x.z)});
  return 2.0 * std::sqrt(3.0) * std::ldexp(largest, -24);
}

std::vector<int> contact_numbers(const Frame& f, double length_x, double length_z,
                                 double tolerance) {
  const std::size_t n = f.size();
  std::vector<int> count(n, 0);
  if (n == 0) return count;
  const double r_max = *std::max_element(f.radius.begin(), f.radius.end());
  const double cell = 2.0 * r_max + tolerance;
  // cells of at least 2 r_max; along a period a whole number of them (fewer than three: one
  // cell across, every pair along that axis checked)
  const double period[3] = {length_x, 0.0, length_z};
  long cells[3] = {0, 0, 0};
  double size[3] = {cell, cell, cell};
  double low[3] = {0.0, 0.0, 0.0};
  for (int a = 0; a < 3; ++a) {
    if (period[a] > 0.0) {
      cells[a] = std::max(1L, static_cast<long>(std::floor(period[a] / cell)));
      if (cells[a] < 3) cells[a] = 1;
      size[a] = period[a] / static_cast<double>(cells[a]);
    } else {
      low[a] = std::numeric_limits<double>::infinity();
      for (const Vec3& x : f.position) low[a] = std::min(low[a], (&x.x)[a]);
    }
  }
  auto cell_of = [&](const Vec3& x, int a) {
    const double u = std::floor(((&x.x)[a] - low[a]) / size[a]);
    if (period[a] <= 0.0) return static_cast<long>(u);
    const long c = static_cast<long>(u) % cells[a];
    return c < 0 ? c + cells[a] : c;
  };
  auto key = [](long cx, long cy, long cz) {
    return (static_cast<std::uint64_t>(cx & 0xFFFFF) << 40) |
           (static_cast<std::uint64_t>(cy & 0xFFFFF) << 20) |
           static_cast<std::uint64_t>(cz & 0xFFFFF);
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(n);
  for (std::size_t i = 0; i < n; ++i)
    sorted[i] = {
        key(cell_of(f.position[i], 0), cell_of(f.position[i], 1), cell_of(f.position[i], 2)),
        static_cast<std::uint32_t>(i)};
  std::sort(sorted.begin(), sorted.end());
  auto separation = [&](double d, int a) {
    return period[a] > 0.0 ? d - period[a] * std::round(d / period[a]) : d;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const long c[3] = {cell_of(f.position[i], 0), cell_of(f.position[i], 1),
                       cell_of(f.position[i], 2)};
    long from[3], to[3];
    for (int a = 0; a < 3; ++a) {
      const bool whole = period[a] > 0.0 && cells[a] == 1;
      from[a] = whole ? 0 : -1;
      to[a] = whole ? 0 : 1;
    }
    for (long ox = from[0]; ox <= to[0]; ++ox)
      for (long oy = from[1]; oy <= to[1]; ++oy)
        for (long oz = from[2]; oz <= to[2]; ++oz) {
          long q[3] = {c[0] + ox, c[1] + oy, c[2] + oz};
          for (int a = 0; a < 3; ++a)
            if (period[a] > 0.0) q[a] = (q[a] % cells[a] + cells[a]) % cells[a];
          const std::uint64_t k = key(q[0], q[1], q[2]);
          auto it = std::lower_bound(sorted.begin(), sorted.end(),
                                     std::pair<std::uint64_t, std::uint32_t>{k, 0});
          for (; it != sorted.end() && it->first == k; ++it) {
            const std::size_t j = it->second;
            if (j == i) continue;
            const Vec3 d = f.position[i] - f.position[j];
            const double dx = separation(d.x, 0), dy = d.y, dz = separation(d.z, 2);
            const double reach = f.radius[i] + f.radius[j] + tolerance;
            if (dx * dx + dy * dy + dz * dz < reach * reach) ++count[i];
          }
        }
  }
  return count;
}

FlowNumbers flow_numbers(const Frame& f, const std::vector<bool>& fixed, double density,
                         double y_base, double length) {
  FlowNumbers r;
  r.time = f.time;
  double m = 0.0, mx = 0.0, my = 0.0, ke = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.id[i] < fixed.size() && fixed[f.id[i]]) continue;
    const double mi = density * sphere_volume(f.radius[i]);
    m += mi;
    mx += mi * f.velocity[i].x;
    my += mi * f.position[i].y;
    ke += 0.5 * mi * norm2(f.velocity[i]);
  }
  if (m > 0) {
    r.depth_averaged_velocity = mx / m;
    r.flow_height = 2.0 * (my / m - y_base);
    r.mass_flow_rate = mx / length;
  }
  r.kinetic_energy = ke;
  return r;
}

}  // namespace wetdem
