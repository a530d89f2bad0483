// Angle of repose by binned surface points and a line fit (thesis 2.7.1); see repose.hpp.
#include "wetdem/analysis/repose.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "wetdem/core/constants.hpp"

namespace wetdem {

namespace {

struct Fit {
  double slope = 0.0, intercept = 0.0;
  bool ok = false;
};

Fit line_fit(const std::vector<SurfacePoint>& pts, bool only_fitted) {
  double n = 0, su = 0, sv = 0;
  for (const auto& p : pts)
    if (!only_fitted || p.fitted) {
      n += 1;
      su += p.u;
      sv += p.v;
    }
  Fit f;
  if (n < 2) return f;
  const double mu = su / n, mv = sv / n;
  double suu = 0, suv = 0;
  for (const auto& p : pts)
    if (!only_fitted || p.fitted) {
      suu += (p.u - mu) * (p.u - mu);
      suv += (p.u - mu) * (p.v - mv);
    }
  if (!(suu > 0)) return f;
  f.slope = suv / suu;
  f.intercept = mv - f.slope * mu;
  f.ok = true;
  return f;
}

}  // namespace

ReposeResult angle_of_repose(std::span<const Vec3> positions, double particle_radius,
                             int rotation_sign, const ReposeOptions& o, const Vec3& up_in) {
  ReposeResult res;
  res.angle = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = positions.size();
  const int nb = std::max(1, o.bins);
  Vec3 up{up_in.x, up_in.y, 0.0};
  if (!(norm(up) > 0)) up = {0.0, 1.0, 0.0};
  up = (1.0 / norm(up)) * up;
  const Vec3 h = cross(up, Vec3{0.0, 0.0, 1.0});
  if (n == 0) return res;
  double umin = INFINITY, umax = -INFINITY;
  for (const auto& x : positions) {
    const double u = dot(x, h);
    umin = std::min(umin, u);
    umax = std::max(umax, u);
  }
  const double width = (umax - umin) / nb;
  // particles per bin, as (v, u), sorted by height
  std::vector<std::vector<std::pair<double, double>>> bins(static_cast<std::size_t>(nb));
  for (const auto& x : positions) {
    const double u = dot(x, h);
    int b = width > 0 ? static_cast<int>((u - umin) / width) : 0;
    b = std::clamp(b, 0, nb - 1);
    bins[static_cast<std::size_t>(b)].emplace_back(dot(x, up), u);
  }
  const double gap = o.max_gap * particle_radius;
  for (int b = 0; b < nb; ++b) {
    auto& col = bins[static_cast<std::size_t>(b)];
    if (col.empty()) continue;
    std::sort(col.begin(), col.end());
    std::size_t top = 0;
    while (top + 1 < col.size() && col[top + 1].first - col[top].first <= gap) ++top;
    res.surface.push_back({b, col[top].second, col[top].first, false});
  }
  int side = rotation_sign > 0 ? 1 : (rotation_sign < 0 ? -1 : 0);
  if (side == 0) {
    const Fit all = line_fit(res.surface, false);
    side = all.ok && all.slope < 0 ? -1 : 1;
  }
  res.upper_side = side;
  for (auto& p : res.surface) {
    // bin centre as a fraction of the extent, counted from the upper end
    const double from_upper = side > 0 ? (nb - p.bin - 0.5) / nb : (p.bin + 0.5) / nb;
    p.fitted = from_upper >= o.fit_from - 1e-12 && from_upper <= o.fit_to + 1e-12;
  }
  const Fit f = line_fit(res.surface, true);
  if (!f.ok) return res;
  res.slope = f.slope;
  res.intercept = f.intercept;
  res.angle = degrees(std::atan(side * f.slope));
  return res;
}

double angle_in_window(const ReposeResult& r, int bins, double from, double to) {
  std::vector<SurfacePoint> pts = r.surface;
  const int nb = std::max(1, bins);
  for (auto& p : pts) {
    const double from_upper = r.upper_side > 0 ? (nb - p.bin - 0.5) / nb : (p.bin + 0.5) / nb;
    p.fitted = from_upper >= from - 1e-12 && from_upper <= to + 1e-12;
  }
  const Fit f = line_fit(pts, true);
  return f.ok ? degrees(std::atan(r.upper_side * f.slope))
              : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace wetdem
