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
                                                 double width, double cutoff, double area,
                                                 double density, std::vector<bool> fixed)
    : y_from_(y_from),
      dy_(dy),
      w_(width),
      cutoff_(cutoff),
      area_(area),
      density_(density),
      bins_(static_cast<std::size_t>(std::max(1.0, std::ceil((y_to - y_from) / dy)))),
      fixed_(std::move(fixed)),
      volume_(bins_),
      mass_(bins_),
      px_(bins_),
      py_(bins_),
      kin_(bins_),
      count_(bins_),
      liquid_(bins_),
      bridges_(bins_) {}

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
  }
  return p;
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
