// Thesis Eq. 11 (flow speed), Eq. 12 (granular temperature), Eq. 13 (strain rate); see fields.hpp.
#include "wetdem/analysis/fields.hpp"

#include <algorithm>
#include <cmath>

namespace wetdem {

NeighbourGrid::NeighbourGrid(std::span<const Vec3> points, double cell)
    : points_(points), cell_(cell > 0 ? cell : 1.0) {
  if (points.empty()) {
    start_.assign(2, 0);
    return;
  }
  Vec3 hi = points[0];
  lo_ = points[0];
  for (const auto& p : points) {
    lo_ = {std::min(lo_.x, p.x), std::min(lo_.y, p.y), std::min(lo_.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  auto cells = [&](double a, double b) {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>((b - a) / cell_) + 1, 1, 1 << 20);
  };
  nx_ = cells(lo_.x, hi.x);
  ny_ = cells(lo_.y, hi.y);
  nz_ = cells(lo_.z, hi.z);
  const auto nc = static_cast<std::size_t>(nx_ * ny_ * nz_);
  start_.assign(nc + 1, 0);
  std::vector<std::uint32_t> cell_of(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto c = static_cast<std::uint32_t>(
        (coord(points[i].z, lo_.z, nz_) * ny_ + coord(points[i].y, lo_.y, ny_)) * nx_ +
        coord(points[i].x, lo_.x, nx_));
    cell_of[i] = c;
    ++start_[c + 1];
  }
  for (std::size_t c = 0; c < nc; ++c) start_[c + 1] += start_[c];
  items_.resize(points.size());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < points.size(); ++i)
    items_[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
}

std::int64_t NeighbourGrid::coord(double v, double lo, std::int64_t n) const {
  return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((v - lo) / cell_)), 0,
                                  n - 1);
}

void NeighbourGrid::for_each_within(const Vec3& x, double radius,
                                    const std::function<void(std::uint32_t)>& f) const {
  if (points_.empty()) return;
  const double r2 = radius * radius;
  const std::int64_t cx = coord(x.x, lo_.x, nx_), cy = coord(x.y, lo_.y, ny_),
                     cz = coord(x.z, lo_.z, nz_);
  for (std::int64_t k = std::max<std::int64_t>(cz - 1, 0); k <= std::min(cz + 1, nz_ - 1); ++k)
    for (std::int64_t j = std::max<std::int64_t>(cy - 1, 0); j <= std::min(cy + 1, ny_ - 1); ++j)
      for (std::int64_t i = std::max<std::int64_t>(cx - 1, 0); i <= std::min(cx + 1, nx_ - 1);
           ++i) {
        const auto c = static_cast<std::size_t>((k * ny_ + j) * nx_ + i);
        for (std::uint32_t s = start_[c]; s < start_[c + 1]; ++s) {
          const std::uint32_t p = items_[s];
          if (norm2(points_[p] - x) <= r2) f(p);
        }
      }
}

void NeighbourGrid::within(const Vec3& x, double radius, std::vector<std::uint32_t>& out) const {
  out.clear();
  for_each_within(x, radius, [&](std::uint32_t j) { out.push_back(j); });
  std::sort(out.begin(), out.end());
}

std::vector<Vec3> flow_velocity(std::span<const Vec3> positions, std::span<const Vec3> velocities,
                                double omega_z) {
  std::vector<Vec3> phi(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    // wall velocity omega z x x = (-omega y, omega x, 0)
    phi[i] = {velocities[i].x + omega_z * positions[i].y,
              velocities[i].y - omega_z * positions[i].x, 0.0};
  }
  return phi;
}

std::vector<double> flow_speed(std::span<const Vec3> phi) {
  std::vector<double> s(phi.size());
  for (std::size_t i = 0; i < phi.size(); ++i) s[i] = std::hypot(phi[i].x, phi[i].y);
  return s;
}

std::vector<double> granular_temperature(std::span<const Vec3> positions, std::span<const Vec3> phi,
                                         double radius) {
  const std::size_t n = positions.size();
  std::vector<double> t(n, 0.0);
  const NeighbourGrid grid(positions, radius);
#pragma omp parallel
  {
    std::vector<std::uint32_t> nb;
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      grid.within(positions[i], radius, nb);
      double ax = 0, ay = 0;
      for (const auto j : nb) {
        ax += phi[j].x;
        ay += phi[j].y;
      }
      const double inv = 1.0 / static_cast<double>(nb.size());
      const double dx = phi[i].x - ax * inv, dy = phi[i].y - ay * inv;
      t[i] = 0.5 * (dx * dx + dy * dy);
    }
  }
  return t;
}

std::vector<double> strain_rate_eq13(std::span<const Vec3> positions, std::span<const Vec3> phi,
                                     double r_s) {
  const std::size_t n = positions.size();
  std::vector<double> e(n, 0.0);
  const NeighbourGrid grid(positions, r_s);
#pragma omp parallel
  {
    std::vector<std::uint32_t> nb;
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      grid.within(positions[i], r_s, nb);
      double m2 = 0.0;
      for (std::size_t a = 0; a < nb.size(); ++a)
        for (std::size_t b = a + 1; b < nb.size(); ++b) {
          const double dx = phi[nb[a]].x - phi[nb[b]].x, dy = phi[nb[a]].y - phi[nb[b]].y;
          m2 = std::max(m2, dx * dx + dy * dy);
        }
      e[i] = std::sqrt(m2) / (2.0 * r_s);
    }
  }
  return e;
}

ParticleAnalysis particle_analysis(std::span<const Vec3> positions,
                                   std::span<const Vec3> velocities, double omega_z, double r_p,
                                   double temperature_radii, double strain_radii,
                                   bool with_temperature) {
  ParticleAnalysis a;
  a.flow_velocity = flow_velocity(positions, velocities, omega_z);
  a.flow_speed = flow_speed(a.flow_velocity);
  if (with_temperature)
    a.granular_temperature =
        granular_temperature(positions, a.flow_velocity, temperature_radii * r_p);
  a.strain_rate = strain_rate_eq13(positions, a.flow_velocity, strain_radii * r_p);
  return a;
}

}  // namespace wetdem
