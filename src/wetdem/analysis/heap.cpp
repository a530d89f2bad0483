#include "wetdem/analysis/heap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "wetdem/core/constants.hpp"

namespace wetdem {

HeapResult heap_angle(const std::vector<std::uint32_t>& id, const std::vector<Vec3>& position,
                      const std::vector<double>& radius, const std::vector<bool>& fixed,
                      double y_base, double ring_width, double fit_from, double fit_to,
                      double max_gap) {
  HeapResult h;
  h.angle = std::numeric_limits<double>::quiet_NaN();
  auto is_fixed = [&](std::size_t i) { return id[i] < fixed.size() && fixed[id[i]]; };
  // the axis through the median x and z of the free particles (a bead that rolled away does not
  // move it)
  std::vector<double> xs, zs;
  double r_mean = 0.0;
  for (std::size_t i = 0; i < position.size(); ++i) {
    if (is_fixed(i)) continue;
    xs.push_back(position[i].x);
    zs.push_back(position[i].z);
    r_mean += radius[i];
  }
  if (xs.size() < 3) return h;
  r_mean /= static_cast<double>(xs.size());
  auto median = [](std::vector<double>& v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
  };
  const double cx = median(xs), cz = median(zs);
  // per ring the two highest tops (the highest is surface unless it floats max_gap radii above)
  std::vector<double> top, second;
  for (std::size_t i = 0; i < position.size(); ++i) {
    if (is_fixed(i)) continue;
    const double rho = std::hypot(position[i].x - cx, position[i].z - cz);
    const auto k = static_cast<std::size_t>(rho / ring_width);
    if (k >= 100000) continue;
    if (top.size() <= k) {
      top.resize(k + 1, -INFINITY);
      second.resize(k + 1, -INFINITY);
    }
    const double y = position[i].y + radius[i] - y_base;
    if (y > top[k]) {
      second[k] = top[k];
      top[k] = y;
    } else if (y > second[k]) {
      second[k] = y;
    }
  }
  std::vector<double> surface(top.size(), -INFINITY);
  for (std::size_t k = 0; k < top.size(); ++k)
    surface[k] =
        std::isfinite(second[k]) && top[k] - second[k] > max_gap * r_mean ? second[k] : top[k];
  // the heap ends at the first two empty rings out from its axis (beads that rolled away beyond
  // are not the heap)
  std::size_t outer = 0;
  for (std::size_t k = 0; k < surface.size(); ++k) {
    if (std::isfinite(surface[k])) {
      outer = k;
    } else if (k + 1 < surface.size() && !std::isfinite(surface[k + 1])) {
      break;
    }
  }
  h.radius = static_cast<double>(outer + 1) * ring_width;
  for (std::size_t k = 0; k <= outer; ++k)
    if (std::isfinite(surface[k])) h.height = std::max(h.height, surface[k]);
  double sx = 0, sy = 0, sxx = 0, sxy = 0, m = 0;
  for (std::size_t k = 0; k <= outer; ++k) {
    const double rho = (static_cast<double>(k) + 0.5) * ring_width;
    if (!std::isfinite(surface[k]) || rho < fit_from * h.radius || rho > fit_to * h.radius)
      continue;
    sx += rho;
    sy += surface[k];
    sxx += rho * rho;
    sxy += rho * surface[k];
    m += 1.0;
  }
  h.rings_fitted = static_cast<int>(m);
  if (m < 3) return h;
  const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
  h.angle = std::atan(-slope) * 180.0 / pi;
  return h;
}

}  // namespace wetdem
