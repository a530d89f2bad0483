#include "wetdem/parallel/slabs.hpp"

#include <algorithm>
#include <cmath>

namespace wetdem {

int Slabs::owner(const Vec3& x) const {
  const double a = axis_of(x, axis);
  // the first boundary above a, less one (cut[0] = -inf lies below every a)
  const auto it = std::upper_bound(cut.begin() + 1, cut.end() - 1, a);
  return static_cast<int>(it - cut.begin()) - 1;
}

bool Slabs::reaches(int r, const Vec3& x) const {
  const double a = axis_of(x, axis);
  return a >= cut[r] - ghost && a < cut[r + 1] + ghost;
}

int longest_axis(const Vec3& lo, const Vec3& hi, const bool allowed[3]) {
  const double e[3] = {hi.x - lo.x, hi.y - lo.y, hi.z - lo.z};
  int a = -1;
  for (int k = 0; k < 3; ++k)
    if ((allowed == nullptr || allowed[k]) && (a < 0 || e[k] > e[a])) a = k;
  return a;
}

Slabs balanced_slabs(int axis, double lo, double hi, const std::vector<double>& count, int ranks,
                     double ghost) {
  Slabs s;
  s.axis = axis;
  s.ghost = ghost;
  s.cut.assign(static_cast<std::size_t>(ranks) + 1, 0.0);
  s.cut.front() = -INFINITY;
  s.cut.back() = INFINITY;
  double total = 0.0;
  for (const double c : count) total += c;
  const auto bins = static_cast<double>(count.size());
  double below = 0.0;
  std::size_t b = 0;
  for (int k = 1; k < ranks; ++k) {
    const double want = total * k / ranks;
    while (b < count.size() && below < want) below += count[b++];
    // (a cut never goes below the one before: slabs may be empty, never reversed)
    s.cut[k] = std::max(s.cut[k - 1], lo + (hi - lo) * (static_cast<double>(b) / bins));
  }
  return s;
}

}  // namespace wetdem
