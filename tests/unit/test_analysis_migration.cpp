// The migration measures of analysis/migration.hpp on beds and maps whose answers are known by
// hand: liquid shells of rings with known liquid, ruptures between two frames, the weighted
// distance and correlation of map fields, the depth of a flowing layer of known thickness.
#include <gtest/gtest.h>

#include <cmath>

#include "wetdem/analysis/migration.hpp"
#include "wetdem/core/constants.hpp"

using namespace wetdem;

namespace {

// 5 rings of 200 particles around (0.01, -0.02), ring k at radius k+1 mm holding liquid q_k.
void rings(std::vector<Vec3>& x, std::vector<double>& liquid, const double (&q)[5]) {
  for (int k = 0; k < 5; ++k)
    for (int a = 0; a < 200; ++a) {
      const double phi = 2.0 * pi * (a + 0.5 * k) / 200.0, r = 1e-3 * (k + 1);
      x.push_back({0.01 + r * std::cos(phi), -0.02 + r * std::sin(phi), 1e-3 * (a % 7)});
      liquid.push_back(q[k]);
    }
}

Maps square_maps(int n, double h) {
  Maps m;
  m.grid.h = h;
  m.grid.nx = m.grid.ny = n;
  m.grid.x0 = m.grid.y0 = -h * (n / 2);
  for (const char* name : {"solid_fraction", "flow_speed", "a", "b"})
    m.fields.push_back({name, "-", 1, std::vector<double>(m.grid.nodes(), 0.0)});
  return m;
}

MapField& field(Maps& m, const std::string& name) {
  for (auto& f : m.fields)
    if (f.name == name) return f;
  throw std::logic_error(name);
}

}  // namespace

TEST(Migration, ShellsOfRingsGiveEachRingsLiquidOverTheMean) {
  std::vector<Vec3> x;
  std::vector<double> l;
  const double q[5] = {5e-10, 4e-10, 3e-10, 2e-10, 1e-10};  // wet core: mean 3e-10
  rings(x, l, q);
  const Vec3 c = bed_centre(x);
  EXPECT_NEAR(c.x, 0.01, 1e-12);
  EXPECT_NEAR(c.y, -0.02, 1e-12);
  const auto s = liquid_shells(x, l, 5);
  ASSERT_EQ(s.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(s[static_cast<std::size_t>(k)], q[k] / 3e-10, 1e-12) << k;
  // uniform liquid: 1 in every shell
  std::vector<double> same(l.size(), 7e-10);
  for (double v : liquid_shells(x, same, 5)) EXPECT_NEAR(v, 1.0, 1e-12);
  // 2 shells of 500 particles: the inner two rings and half of the third, then the rest
  const auto two = liquid_shells(x, l, 2);
  EXPECT_NEAR(two[0], (200 * 5 + 200 * 4 + 100 * 3) / 500.0 / 3.0, 1e-12);
  EXPECT_NEAR(two[1], (100 * 3 + 200 * 2 + 200 * 1) / 500.0 / 3.0, 1e-12);
}

TEST(Migration, RupturedBridgesAreThoseOfTheFirstFrameGoneInTheSecond) {
  Frame a;
  a.id = {0, 1, 2, 5};
  a.position = {{0, 0, 0}, {2e-3, 0, 0}, {2e-3, 2e-3, 0}, {4e-3, 2e-3, 2e-3}};
  a.bridge_a = {0, 1, 2, 2};
  a.bridge_b = {1, 2, 5, frame_wall_id(0)};
  a.bridge_volume = {1e-10, 1e-10, 1e-10, 1e-10};
  Frame b = a;
  b.bridge_a = {1};  // (0,1) and (2,5) ruptured; the wall bridge is not a pair bridge
  b.bridge_b = {2};
  b.bridge_volume = {1e-10};
  std::vector<double> volumes;
  const auto r = ruptured_between(a, b, &volumes);
  EXPECT_EQ(volumes, (std::vector<double>{1e-10, 1e-10}));
  ASSERT_EQ(r.size(), 2u);
  EXPECT_DOUBLE_EQ(r[0].x, 1e-3);
  EXPECT_DOUBLE_EQ(r[0].y, 0.0);
  EXPECT_DOUBLE_EQ(r[1].x, 3e-3);
  EXPECT_DOUBLE_EQ(r[1].y, 2e-3);
  EXPECT_DOUBLE_EQ(r[1].z, 1e-3);
  EXPECT_TRUE(ruptured_between(a, a).empty());
}

// With the engine's counts every rupture counts, also those of bridges no frame saw: here the
// frames hold the same bridges, but particle 0 took part in 3 ruptures, 1 in 1, 2 in 2 and 5 in
// none; particle 7 left between the frames and 9 came in. 3 ruptures in all: 1.5 at particle
// 0's place in the first frame, 0.5 at 1's, 1 at 2's, with the liquid each particle's ruptures
// released to it.
TEST(Migration, CountedRupturesAreHalfOfEachParticlesRiseAtItsPlace) {
  Frame a;
  a.id = {0, 1, 2, 5, 7};
  a.position = {{0, 0, 0}, {2e-3, 0, 0}, {2e-3, 2e-3, 0}, {4e-3, 2e-3, 2e-3}, {9e-3, 0, 0}};
  a.ruptures = {10, 4, 0, 6, 2};
  a.released_liquid = {5e-10, 1e-10, 0.0, 3e-10, 1e-10};
  a.bridge_a = {0};
  a.bridge_b = {1};
  a.bridge_volume = {1e-10};
  Frame b;
  b.id = {0, 1, 2, 5, 9};
  b.position = {{1e-3, 0, 0}, {3e-3, 0, 0}, {3e-3, 2e-3, 0}, {5e-3, 2e-3, 2e-3}, {0, 9e-3, 0}};
  b.ruptures = {13, 5, 2, 6, 4};
  b.released_liquid = {8e-10, 1.5e-10, 4e-10, 3e-10, 2e-10};
  b.bridge_a = a.bridge_a;
  b.bridge_b = a.bridge_b;
  b.bridge_volume = a.bridge_volume;
  const RuptureEvents r = ruptures_between(a, b);
  EXPECT_TRUE(r.counted);
  ASSERT_EQ(r.place.size(), 3u);
  EXPECT_EQ(r.weight, (std::vector<double>{1.5, 0.5, 1.0}));
  EXPECT_EQ(r.place[0], (Vec3{0, 0, 0}));
  EXPECT_EQ(r.place[2], (Vec3{2e-3, 2e-3, 0}));
  EXPECT_EQ(r.total(), 3.0);
  ASSERT_EQ(r.liquid.size(), 3u);
  EXPECT_DOUBLE_EQ(r.liquid[0], 3e-10);
  EXPECT_DOUBLE_EQ(r.liquid[1], 0.5e-10);
  EXPECT_DOUBLE_EQ(r.liquid[2], 4e-10);
  // without counts in either frame: the bridges gone, one each (none here)
  a.ruptures.clear();
  const RuptureEvents seen = ruptures_between(a, b);
  EXPECT_FALSE(seen.counted);
  EXPECT_EQ(seen.total(), 0.0);
}

TEST(Migration, WeightedDistanceAndCorrelationOfKnownMaps) {
  // a uniform disc of radius R: rms radius R / sqrt(2); a field on a thin ring at R/2 sits at
  // distance R/2, so the measure is (R/2) / (R/sqrt 2) = 1/sqrt 2
  Maps m = square_maps(201, 1e-4);
  const double R = 8e-3;
  for (int j = 0; j < m.grid.ny; ++j)
    for (int i = 0; i < m.grid.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * m.grid.nx + i);
      const double d = std::hypot(m.grid.x(i), m.grid.y(j));
      const bool in = d < R;
      field(m, "solid_fraction").data[k] = in ? 0.6 : 0.0;
      field(m, "flow_speed").data[k] = in ? 0.1 : NAN;
      field(m, "a").data[k] = in && std::fabs(d - R / 2) < 1.5e-4 ? 1.0 : 0.0;
      field(m, "b").data[k] = in ? d : NAN;
    }
  EXPECT_NEAR(weighted_distance(m, "a", {0, 0, 0}), 1.0 / std::sqrt(2.0), 0.01);
  // b and 3 b - 1 are perfectly correlated, b and -b anti-correlated
  Maps m2 = m;
  for (auto& v : field(m2, "a").data) v = 0.0;
  for (std::size_t k = 0; k < field(m2, "b").data.size(); ++k)
    field(m2, "a").data[k] = 3.0 * field(m2, "b").data[k] - 1.0;
  EXPECT_NEAR(map_correlation(m2, "a", "b"), 1.0, 1e-12);
  for (auto& v : field(m2, "a").data) v = -v;
  EXPECT_NEAR(map_correlation(m2, "a", "b"), -1.0, 1e-12);
  // the lower half's mean of b over a disc centred at 0 is the disc's mean distance, 2R/3
  EXPECT_NEAR(lower_half_mean(m, "b", {0, 0, 0}, {0, 1, 0}), 2.0 * R / 3.0, 1e-4);
}

TEST(Migration, FlowingLayerDepthOfALayerOfKnownThickness) {
  // bed below y = 0, flowing (speed 0.3) in its top 6 mm, at rest (0.01) below
  Maps m = square_maps(161, 2.5e-4);
  for (int j = 0; j < m.grid.ny; ++j)
    for (int i = 0; i < m.grid.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * m.grid.nx + i);
      const double y = m.grid.y(j);
      field(m, "solid_fraction").data[k] = y <= 0.0 ? 0.55 : 0.0;
      field(m, "flow_speed").data[k] = y > 0.0 ? NAN : (y > -6e-3 ? 0.3 : 0.01);
    }
  const double d = flowing_layer_depth(m, {0.0, -0.01, 0.0}, {0.0, 1.0, 0.0}, 0.25, 0.2);
  EXPECT_NEAR(d, 6e-3, 3e-4);
  // tilted by 30 degrees the line crosses the layer obliquely: 6 mm / cos 30
  const double t = radians(30.0);
  const double dt =
      flowing_layer_depth(m, {0.0, -0.01, 0.0}, {std::sin(t), std::cos(t), 0.0}, 0.25, 0.2);
  EXPECT_NEAR(dt, 6e-3 / std::cos(t), 4e-4);
}

TEST(Migration, LiquidWhereAFieldIsHighestOverTheBedsMean) {
  // a bed of 100 x 100 nodes; the field rises with x; the liquid is 2 in the highest tenth of
  // the field (the 10 columns of largest x) and 1 elsewhere: 2 / 1.1 over the mean
  Maps m = square_maps(100, 1e-3);
  m.fields.push_back({"liquid_per_particle", "m^3", 1, std::vector<double>(m.grid.nodes())});
  for (int j = 0; j < 100; ++j)
    for (int i = 0; i < 100; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * 100 + i);
      field(m, "solid_fraction").data[k] = 0.5;
      field(m, "flow_speed").data[k] = 0.1;
      field(m, "a").data[k] = i;
      field(m, "liquid_per_particle").data[k] = i >= 90 ? 2.0 : 1.0;
    }
  EXPECT_NEAR(liquid_where_highest(m, "a", 0.1), 2.0 / 1.1, 1e-12);
  EXPECT_NEAR(liquid_where_highest(m, "a", 1.0), 1.0, 1e-12);
}
