// Insertion at setup (particles.source = "fill", base.enabled; scene/random_placement.hpp):
//  * the filled particles overlap nothing (each other, the rough base, across the periodic
//    boundaries by the minimum image) and lie inside the region and clear of the walls; their
//    count is the packing fraction's; the rough base is fixed, on its plane, at its coverage;
//  * the same positions on one and two threads and for the same seed, others for another seed;
//  * a region too full for random placement is refused, naming the key and the jamming limit.
#include <gtest/gtest.h>
#include <omp.h>

#include "../support/messages.hpp"
#include "scene.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

// A chute bed: periodic in x and z over 30 x 15 mm, a floor, a rough base, a fill above it.
Config chute(std::vector<std::string> more = {}) {
  Config c = Config::from_string(plane_wall("floor", {0, 0, 0}, {0, 1, 0}, false), "<chute>");
  for (const char* s :
       {"drum.enabled=false", "particles.source=\"fill\"", "domain.periodic=\"xz\"",
        "domain.lower=[0.0, 0.0, 0.0]", "domain.upper=[0.03, 0.0, 0.015]", "base.enabled=true",
        "fill.lower=[0.0, 0.0025, 0.0]", "fill.upper=[0.03, 0.03, 0.015]",
        "fill.packing_fraction=0.3", "fill.velocity=[0.1, 0.0, 0.0]"})
    c.set(s);
  for (const auto& s : more) c.set(s);
  return c;
}

}  // namespace

TEST(Fill, NoOverlapInsideTheRegionAtThePackingFraction) {
  const Config c = chute();
  const System s = build_system(c);
  const Particles& p = s.particles;
  const PeriodicBox& box = s.model.periodic;
  std::size_t free = 0, fixed = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed(i)) {
      ++fixed;
      EXPECT_EQ(p.position[i].y, 0.0);
      EXPECT_EQ(p.velocity[i], Vec3{});
      EXPECT_EQ(p.film_volume[i], 0.0);
      EXPECT_GE(p.id[i], 0u);
      continue;
    }
    ++free;
    const Vec3& x = p.position[i];
    EXPECT_GE(x.y, 0.0025 + p.radius[i]);
    EXPECT_LE(x.y, 0.03 - p.radius[i]);
    EXPECT_GE(x.x, 0.0);
    EXPECT_LT(x.x, 0.03);
    EXPECT_EQ(p.velocity[i], (Vec3{0.1, 0.0, 0.0}));
  }
  // the fill: 0.3 of 30 x 27.5 x 15 mm^3 in beads of 1.25 mm; the base: 0.45 of 30 x 15 mm^2
  const double v_bead = 4.0 / 3.0 * pi * r_p * r_p * r_p;
  EXPECT_EQ(free, static_cast<std::size_t>(std::llround(0.3 * 0.03 * 0.0275 * 0.015 / v_bead)));
  EXPECT_EQ(fixed, static_cast<std::size_t>(std::llround(0.45 * 0.03 * 0.015 / (pi * r_p * r_p))));
  // ids: the fill 0.., then the base
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p.fixed(i), p.id[i] >= free);
  std::size_t across = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const Vec3 d = p.position[i] - p.position[j];
      const Vec3 shift = box.shift_of(d);
      across += norm2(shift) > 0.0 && norm(d + shift) < 3.0 * r_p;
      EXPECT_GE(norm(d + shift), p.radius[i] + p.radius[j]) << p.id[i] << " " << p.id[j];
    }
  EXPECT_GT(across, 0u) << "no neighbours across the boundaries: the check checks nothing";
}

TEST(Fill, SameForAnyThreadCountAndSeedReproducible) {
  std::vector<Vec3> one, two, other;
  {
    ThreadCount tc(1);
    one = build_system(chute()).particles.position;
  }
  {
    ThreadCount tc(2);
    two = build_system(chute()).particles.position;
  }
  other = build_system(chute({"simulation.seed=2"})).particles.position;
  EXPECT_TRUE(one == two);
  EXPECT_FALSE(one == other);
}

TEST(Fill, CylinderRegionAndCountFromTheCase) {
  const Config c = chute({"base.enabled=false", "domain.periodic=\"\"", "fill.shape=\"cylinder\"",
                          "fill.axis=\"y\"", "fill.packing_fraction=0.0", "particles.count=100"});
  const System s = build_system(c);
  ASSERT_EQ(s.particles.size(), 100u);
  for (const Vec3& x : s.particles.position) {
    const double rho = std::hypot(x.x - 0.015, x.z - 0.0075);  // axis through the box's centre
    EXPECT_LE(rho, 0.0075 - r_p);
  }
}

TEST(Fill, ARegionTooFullIsRefused) {
  const Config c = chute({"fill.packing_fraction=0.38", "fill.upper=[0.03, 0.008, 0.015]"});
  expect_has(input_error([&] { build_system(c); }),
             {"fill:", "no free place", "packing fraction", "0.38"});
  const Config d = chute({"fill.upper=[0.03, 0.0025, 0.015]"});
  expect_has(input_error([&] { build_system(d); }), {"fill.upper.y > fill.lower.y"});
  Config e = chute({"domain.periodic=\"\""});
  e.set("drum.enabled=true");
  expect_has(input_error([&] { build_system(e); }), {"drum.enabled = false"});
}
