// Coarse-grained maps: the liquid map integrates to the total liquid; uniform fields stay uniform;
// the VTI file is well formed.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "wetdem/analysis/fields.hpp"
#include "wetdem/analysis/maps.hpp"

using namespace wetdem;

namespace {
const double r_p = 1.25e-3, R = 0.0605, L = 0.022;

struct Bed {
  std::vector<Vec3> x, v;
  std::vector<double> radius, liquid;
};
Bed random_bed(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-R, R), z(0, L), liq(0.0, 1.3e-9), rad(0.9, 1.1);
  Bed b;
  while (b.x.size() < n) {
    const double r = r_p * rad(rng);
    const Vec3 p{u(rng), u(rng), z(rng)};
    if (p.x * p.x + p.y * p.y >= (R - r) * (R - r)) continue;
    b.x.push_back(p);
    b.v.push_back({0.2, -0.1, 0.0});
    b.radius.push_back(r);
    b.liquid.push_back(liq(rng));
  }
  return b;
}
std::string fmt_extent(const MapGrid& g) {
  return "WholeExtent=\"0 " + std::to_string(g.nx - 1) + " 0 " + std::to_string(g.ny - 1) +
         " 0 0\"";
}
}  // namespace

TEST(AnalysisMaps, LiquidMapIntegratesToTheTotalLiquid) {
  const MapGrid g = MapGrid::around_drum(R, 1e-3, 3.0 * r_p, 0.5 * L);
  MapAccumulator acc(g, r_p, 3.0, L);
  double total = 0;
  const int frames = 3;
  for (int f = 0; f < frames; ++f) {
    const Bed b = random_bed(4000, 11u + static_cast<unsigned>(f));
    const auto phi = flow_velocity(b.x, b.v, 0.0);
    acc.add_frame(b.x, b.radius, phi, flow_speed(phi), b.liquid, {}, 0.01 * f);
    for (double l : b.liquid) total += l;
  }
  total /= frames;
  const Maps m = acc.finish(0.05);
  double integral = 0;
  for (double l : m.find("liquid")->data) integral += l;
  integral *= g.h * g.h * L;
  EXPECT_NEAR(integral, total, 0.01 * total);  // the bound; the kernel is normalised:
  EXPECT_NEAR(integral, total, 1e-9 * total);  // it holds to round-off
}

// The rupture maps integrate to the ruptures, and to the liquid they released, per second:
// h^2 L sum_r rupture_rate = sum_e c_e / T and h^2 L sum_r liquid_release_rate = sum_e V_e / T
// (the kernel is normalised; nodes outside the bed hold NaN only where no event spread).
TEST(AnalysisMaps, RuptureMapsIntegrateToTheRupturesAndReleasedLiquidPerSecond) {
  const MapGrid g = MapGrid::around_drum(R, 1e-3, 3.0 * r_p, 0.5 * L);
  MapAccumulator acc(g, r_p, 3.0, L);
  const Bed b = random_bed(4000, 5u);
  const auto phi = flow_velocity(b.x, b.v, 0.0);
  acc.add_frame(b.x, b.radius, phi, flow_speed(phi), b.liquid, {}, 0.0);
  std::vector<Vec3> at(b.x.begin(), b.x.begin() + 300);
  std::vector<double> count(300), liquid(300);
  double ruptures = 0, released = 0;
  for (std::size_t e = 0; e < 300; ++e) {
    count[e] = 0.5 * static_cast<double>(1 + e % 4);
    liquid[e] = 1e-11 * static_cast<double>(e % 7);
    ruptures += count[e];
    released += liquid[e];
  }
  acc.add_events(at, count, liquid, 0.02);
  acc.add_events(at, count, liquid, 0.03);  // the same again: twice the events over 0.05 s
  const Maps m = acc.finish(0.05);
  double rate = 0, release = 0;
  for (double v : m.find("rupture_rate")->data)
    if (std::isfinite(v)) rate += v;
  for (double v : m.find("liquid_release_rate")->data)
    if (std::isfinite(v)) release += v;
  EXPECT_NEAR(rate * g.h * g.h * L, 2 * ruptures / 0.05, 1e-9 * ruptures / 0.05);
  EXPECT_NEAR(release * g.h * g.h * L, 2 * released / 0.05, 1e-9 * released / 0.05);
}

TEST(AnalysisMaps, UniformTranslationGivesAUniformVelocityAndNoStrain) {
  const Bed b = random_bed(20000, 4);
  const MapGrid g = MapGrid::around_drum(R, 1e-3, 3.0 * r_p, 0.5 * L);
  MapAccumulator acc(g, r_p, 3.0, L);
  const auto phi = flow_velocity(b.x, b.v, 0.0);
  acc.add_frame(b.x, b.radius, phi, flow_speed(phi), b.liquid, {}, 0.0);
  const Maps m = acc.finish(0.05);
  const auto& vel = m.find("flow_velocity")->data;
  const auto& cg = m.find("strain_rate_cg")->data;
  int inside = 0;
  for (std::size_t k = 0; k < g.nodes(); ++k) {
    if (std::isnan(cg[k])) continue;
    ++inside;
    EXPECT_NEAR(vel[3 * k], 0.2, 1e-12);
    EXPECT_NEAR(vel[3 * k + 1], -0.1, 1e-12);
    EXPECT_LT(cg[k], 1e-9);
  }
  EXPECT_GT(inside, 5000);
}

TEST(AnalysisMaps, VtiFileIsImageDataWithEveryFieldAsFloat64) {
  const Bed b = random_bed(500, 2);
  const MapGrid g = MapGrid::around_drum(R, 2e-3, 3.0 * r_p, 0.5 * L);
  MapAccumulator acc(g, r_p, 3.0, L);
  const auto phi = flow_velocity(b.x, b.v, 0.0);
  acc.add_frame(b.x, b.radius, phi, flow_speed(phi), b.liquid, {}, 0.0);
  acc.set_temperature(b.x, std::vector<double>(b.x.size(), 1e-4), 0.0);
  const Maps m = acc.finish(0.05);
  const auto path = std::filesystem::temp_directory_path() /
                    ("wetdem_test_maps_" + std::to_string(getpid()) + ".vti");
  write_vti(path.string(), m);
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  EXPECT_NE(s.find("<VTKFile type=\"ImageData\""), std::string::npos);
  EXPECT_NE(s.find(fmt_extent(g)), std::string::npos);
  for (const auto& f : m.fields)
    EXPECT_NE(s.find("type=\"Float64\" Name=\"" + f.name + "\""), std::string::npos) << f.name;
  // appended data: 8-byte size + nodes * components doubles per field
  std::size_t bytes = 0;
  for (const auto& f : m.fields) bytes += 8 + 8 * f.data.size();
  const auto start = s.find("<AppendedData encoding=\"raw\">\n_") + 31;
  const auto end = s.rfind("\n</AppendedData>");
  EXPECT_EQ(end - start, bytes);
  std::filesystem::remove(path);
}
