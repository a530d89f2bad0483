// The domain decomposition: slabs of space along one axis, one per rank, cut so that each owns
// about the same number of particles, and the ghost layer around each (the particles within the
// longest interaction of its owned ones). Ownership and ghosts follow the positions at the last
// list build, so they hold until the next (the Verlet list's own guarantee: no pair forms
// between builds that was not in the list).
#pragma once

#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

struct Slabs {
  int axis = 0;             // 0, 1, 2: x, y, z
  std::vector<double> cut;  // ranks + 1 boundaries, the first -inf, the last +inf
  double ghost = 0.0;       // the ghost layer's width [m]

  int ranks() const { return static_cast<int>(cut.size()) - 1; }
  // the rank whose slab holds x: cut[r] <= x_axis < cut[r + 1]
  int owner(const Vec3& x) const;
  // whether rank r holds a particle at x: owned, or a ghost within `ghost` of its slab
  bool reaches(int r, const Vec3& x) const;
};

inline double axis_of(const Vec3& x, int axis) {
  return axis == 0 ? x.x : axis == 1 ? x.y : x.z;
}

// The axis along which [lo, hi] is longest (ties: x before y before z), among the `allowed` ones
// (all by default); -1 where none is allowed.
int longest_axis(const Vec3& lo, const Vec3& hi, const bool allowed[3] = nullptr);

// Cuts for `ranks` slabs from the histogram `count` of the particles' coordinates along `axis`
// over [lo, hi] (bin b: [lo + b w, lo + (b + 1) w), w = (hi - lo) / bins): cut k at the first bin
// edge below which lie at least k/ranks of them.
Slabs balanced_slabs(int axis, double lo, double hi, const std::vector<double>& count, int ranks,
                     double ghost);

}  // namespace wetdem
