// Synthetic particle beds for the analysis tests: columns of touching particles under a given
// surface v = h(u) inside a drum of radius R and length L, the top particle of each column moved
// by a uniform noise in [-noise, noise].
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem::test_beds {

inline std::vector<Vec3> bed_under(const std::function<double(double)>& h, double r_p, double R,
                                   double L, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(-1.0, 1.0);
  const double d = 2.0 * r_p, inner = R - r_p;
  std::vector<Vec3> out;
  for (double z = r_p; z <= L - r_p + 1e-12; z += d)
    for (double u = -inner; u <= inner; u += d) {
      const double half = std::sqrt(std::max(0.0, inner * inner - u * u));
      const double top = h(u) + noise * u01(rng);
      for (double v = top; v >= -half; v -= d)
        if (v <= half) out.push_back({u, v, z});
    }
  return out;
}

}  // namespace wetdem::test_beds
