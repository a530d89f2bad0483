// Periodic boundaries: along each periodic axis the domain [lower, upper) repeats with period
// L = upper - lower, as in LIGGGHTS' `boundary p` and MercuryDPM's PeriodicBoundary.
//
// Positions are wrapped into [lower, upper) at every neighbour-list build (System::
// rebuild_neighbors), never between builds, so a pair keeps one image shift s from one build to
// the next: its centre distance is d = (x_i - x_j) + s with s = -L round((x_i - x_j) / L) per
// periodic axis (the minimum image; unique because every period is longer than twice the
// farthest a pair interacts, checked at setup). Each particle counts the periods it crossed
// (`Image`), so the unwrapped position x + n L is kept for analysis and output.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

// The periods a particle crossed, per axis: its unwrapped position is x + n L.
struct Image {
  std::int32_t n[3] = {0, 0, 0};
  bool operator==(const Image&) const = default;
};

struct PeriodicBox {
  bool periodic[3] = {false, false, false};
  double lower[3] = {0, 0, 0};
  double length[3] = {0, 0, 0};  // L = upper - lower (periodic axes only)

  bool any() const { return periodic[0] || periodic[1] || periodic[2]; }
  // "x", "xz", ... (the case file's domain.periodic)
  std::string axes() const;
  double upper(int a) const { return lower[a] + length[a]; }

  // Brings x into [lower, upper) along the periodic axes and counts the periods in `image`.
  void wrap(Vec3& x, Image& image) const {
    double* c = &x.x;
    for (int a = 0; a < 3; ++a) {
      if (!periodic[a]) continue;
      const double k = std::floor((c[a] - lower[a]) / length[a]);
      if (k == 0.0) continue;
      c[a] -= k * length[a];
      image.n[a] += static_cast<std::int32_t>(k);
      // (rounding can leave x just at upper, or a hair below lower)
      if (c[a] >= upper(a)) {
        c[a] -= length[a];
        ++image.n[a];
      } else if (c[a] < lower[a]) {
        c[a] += length[a];
        --image.n[a];
      }
    }
  }
  // The minimum-image shift s of d = x_i - x_j: d + s is the shortest of the images.
  Vec3 shift_of(const Vec3& d) const {
    Vec3 s;
    const double* dc = &d.x;
    double* sc = &s.x;
    for (int a = 0; a < 3; ++a)
      if (periodic[a]) sc[a] = -length[a] * std::nearbyint(dc[a] / length[a]);
    return s;
  }
  // x + n L: the position as if no boundary had wrapped it.
  Vec3 unwrapped(const Vec3& x, const Image& image) const {
    Vec3 u = x;
    double* c = &u.x;
    for (int a = 0; a < 3; ++a)
      if (periodic[a]) c[a] += static_cast<double>(image.n[a]) * length[a];
    return u;
  }
};

// The candidate pairs of the Verlet list (as find_pairs: CSR rows by the smaller index, partners
// ascending) in a periodic box, with pairs across the boundaries. Positions must lie in the box.
// Each pair is found once, through its minimum image, by searching the particles together with
// the images of those within reach of a periodic face. The same list for any thread count.
void find_pairs_periodic(const std::vector<Vec3>& position, const std::vector<double>& radius,
                         double skin, const PeriodicBox& box, std::vector<std::uint32_t>& start,
                         std::vector<std::uint32_t>& partner);

}  // namespace wetdem
