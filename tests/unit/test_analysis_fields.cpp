// Per-particle fields of thesis Eq. 11-13 and the coarse-grained strain rate (Appendix B):
// rigid rotation with the drum, uniform translation, simple shear of dense lattices.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "wetdem/analysis/fields.hpp"
#include "wetdem/analysis/maps.hpp"

using namespace wetdem;

namespace {
const double r_p = 1.25e-3;

std::vector<Vec3> random_in_drum(std::size_t n, double R, double L, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-R, R), z(0, L);
  std::vector<Vec3> x;
  while (x.size() < n) {
    const Vec3 p{u(rng), u(rng), z(rng)};
    if (p.x * p.x + p.y * p.y < (R - r_p) * (R - r_p)) x.push_back(p);
  }
  return x;
}

// Simple cubic (spacing 2 r_p) or fcc (nearest neighbours at 2 r_p, cube axes along x, y, z)
// lattice filling [0, n a]^2 x [0, depth].
std::vector<Vec3> lattice(bool fcc, int n, double depth) {
  std::vector<Vec3> x;
  const double a = fcc ? std::sqrt(2.0) * r_p : 2.0 * r_p;  // layer spacing
  const int nz = static_cast<int>(depth / a);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        if (!fcc || (i + j + k) % 2 == 0) x.push_back({a * i, a * j, a * k});
  return x;
}
}  // namespace

TEST(AnalysisFields, RigidRotationWithTheDrumHasNoFlowSpeedNoTemperatureNoStrain) {
  const double omega = 25.0 * 2.0 * 3.141592653589793 / 60.0;
  const auto x = random_in_drum(3000, 0.0605, 0.022, 3);
  std::vector<Vec3> v(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) v[i] = cross(Vec3{0, 0, omega}, x[i]);
  const ParticleAnalysis a = particle_analysis(x, v, omega, r_p, 3.0, 3.0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_LT(a.flow_speed[i], 1e-9);
    EXPECT_LT(a.granular_temperature[i], 1e-18);
    EXPECT_LT(a.strain_rate[i], 1e-9);
  }
}

TEST(AnalysisFields, UniformTranslationHasZeroGranularTemperature) {
  const auto x = random_in_drum(3000, 0.0605, 0.022, 5);
  const std::vector<Vec3> v(x.size(), Vec3{0.31, -0.17, 0.05});
  const auto phi = flow_velocity(x, v, 0.0);
  const auto t = granular_temperature(x, phi, 3.0 * r_p);
  const auto s = flow_speed(phi);
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_LT(t[i], 1e-30);  // 0 up to the round-off of a mean of equal numbers
    EXPECT_NEAR(s[i], std::hypot(0.31, 0.17), 1e-15);
  }
  EXPECT_LT(strain_rate_eq13(x, phi, 3.0 * r_p)[0], 1e-15);
}

TEST(AnalysisFields, GranularTemperatureOfAKnownFluctuation) {
  // two particles within 3 r_p: phi = +-u gives phi_av = 0 and T = u^2 / 2 for both
  const std::vector<Vec3> x{{0, 0, 0}, {2 * r_p, 0, 0}};
  const std::vector<Vec3> phi{{0.2, 0, 0}, {-0.2, 0, 0}};
  const auto t = granular_temperature(x, phi, 3.0 * r_p);
  EXPECT_NEAR(t[0], 0.02, 1e-15);
  EXPECT_NEAR(t[1], 0.02, 1e-15);
}

// Eq. 13 on a lattice reads G times the largest height span inside the search sphere over
// 2 r_s: 2 (2 r_p) / (6 r_p) = 2/3 for simple cubic, 2 (2 sqrt2 r_p) / (6 r_p) = 0.943 for fcc.
// The bias is the thesis definition's, kept as it is; the coarse-grained rate below is unbiased.
TEST(AnalysisFields, Eq13OnShearedLatticesReadsTheLatticeSpanOverTheSearchDiameter) {
  const double G = 10.0;
  for (bool fcc : {false, true}) {
    const auto x = lattice(fcc, 24, 12 * r_p);
    std::vector<Vec3> v(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) v[i] = {G * x[i].y, 0, 0};
    const auto e = strain_rate_eq13(x, flow_velocity(x, v, 0.0), 3.0 * r_p);
    const double expect = fcc ? G * 2.0 * std::sqrt(2.0) / 3.0 : G * 2.0 / 3.0;
    const double side = fcc ? 24 * std::sqrt(2.0) * r_p : 48 * r_p;
    int checked = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const Vec3& p = x[i];
      if (p.x < 4 * r_p || p.y < 4 * r_p || p.x > side - 4 * r_p || p.y > side - 4 * r_p ||
          p.z < 4 * r_p || p.z > 8 * r_p)
        continue;
      EXPECT_NEAR(e[i], expect, 1e-9 * G);
      ++checked;
    }
    EXPECT_GT(checked, 50);
  }
}

TEST(AnalysisFields, CoarseGrainedStrainRateOfADenseLatticeInSimpleShearIsG) {
  const double G = 7.5;
  const int n = 40;
  const double depth = 10 * r_p;
  const auto x = lattice(true, n, depth);
  const double side = n * std::sqrt(2.0) * r_p;
  std::vector<Vec3> v(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) v[i] = {G * x[i].y, 0, 0};
  const auto phi = flow_velocity(x, v, 0.0);
  const auto speed = flow_speed(phi);
  const std::vector<double> radius(x.size(), r_p), liquid(x.size(), 0.0);
  MapGrid g;
  g.h = 1e-3;
  g.x0 = g.y0 = -5e-3;
  g.nx = g.ny = static_cast<int>((side + 10e-3) / g.h) + 1;
  MapAccumulator acc(g, r_p, 3.0, depth);
  acc.add_frame(x, radius, phi, speed, liquid, {}, 0.0);
  const Maps m = acc.finish(0.05);
  const MapField* cg = m.find("strain_rate_cg");
  const MapField* vel = m.find("flow_velocity");
  ASSERT_NE(cg, nullptr);
  const double margin = 3.0 * r_p + 2.0 * r_p;
  int checked = 0;
  double sum = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      if (g.x(i) < margin || g.y(j) < margin || g.x(i) > side - margin || g.y(j) > side - margin)
        continue;
      const auto k = static_cast<std::size_t>(j * g.nx + i);
      EXPECT_NEAR(cg->data[k], G, 0.05 * G) << "node " << g.x(i) << ", " << g.y(j);
      EXPECT_NEAR(vel->data[3 * k], G * g.y(j), 0.05 * G * 2 * r_p);
      sum += cg->data[k];
      ++checked;
    }
  ASSERT_GT(checked, 100);
  EXPECT_NEAR(sum / checked, G, 0.01 * G);
}
