// The heap's angle (analysis/heap.hpp) on hand-built heaps: a simple cubic lattice of beads
// filling a cone of slope alpha = 25, 30 and 35 deg and base radius 80 mm (32 d) gives alpha
// within 0.5 deg (the staircase of the layers; at 16 d it is 2.6 deg); fixed beads, a bead in
// flight above the cone and one that rolled far away do not change it.
#include <gtest/gtest.h>

#include <cmath>

#include "wetdem/analysis/heap.hpp"
#include "wetdem/core/constants.hpp"

using namespace wetdem;

namespace {
constexpr double r = 1.25e-3, d = 2 * r;

struct Heap {
  std::vector<std::uint32_t> id;
  std::vector<Vec3> x;
  std::vector<double> radius;
  void add(const Vec3& p) {
    id.push_back(static_cast<std::uint32_t>(id.size()));
    x.push_back(p);
    radius.push_back(r);
  }
};

Heap cone(double alpha_deg, double base_radius) {
  Heap h;
  const double t = std::tan(alpha_deg * pi / 180.0);
  for (double y = r; y < base_radius * t; y += d)
    for (double px = -base_radius; px <= base_radius; px += d)
      for (double pz = -base_radius; pz <= base_radius; pz += d)
        if (y + r <= (base_radius - std::hypot(px, pz)) * t) h.add({px, y, pz});
  return h;
}
}  // namespace

TEST(HeapAngle, ConesGiveTheirSlope) {
  for (const double alpha : {25.0, 30.0, 35.0}) {
    const Heap h = cone(alpha, 0.08);
    const HeapResult res = heap_angle(h.id, h.x, h.radius, {}, 0.0, d);
    EXPECT_NEAR(res.angle, alpha, 0.5) << "alpha " << alpha;
    EXPECT_GE(res.rings_fitted, 15);
    EXPECT_NEAR(res.radius, 0.08, 3 * d);
    EXPECT_NEAR(res.height, 0.08 * std::tan(alpha * pi / 180.0), 3 * d);
  }
}

TEST(HeapAngle, FixedBeadsAndABeadInFlightAreNotTheSurface) {
  Heap h = cone(30.0, 0.04);
  const HeapResult plain = heap_angle(h.id, h.x, h.radius, {}, 0.0, d);
  const std::size_t n = h.id.size();
  for (double px = -0.06; px <= 0.06; px += 0.003) h.add({px, -r, 0.0});  // a base below
  h.add({0.01, 0.05, 0.0});                                               // one in flight
  h.add({3.0, r, 0.0});  // one that rolled far out on the floor
  std::vector<bool> fixed(h.id.size(), false);
  for (std::size_t i = n; i + 2 < h.id.size(); ++i) fixed[i] = true;
  const HeapResult res = heap_angle(h.id, h.x, h.radius, fixed, 0.0, d);
  EXPECT_NEAR(res.angle, plain.angle, 0.3);
  EXPECT_NEAR(res.radius, plain.radius, 1e-12);
}
