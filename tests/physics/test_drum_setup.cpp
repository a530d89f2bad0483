// The built-in case (thesis Table 1 drum, 25 RPM, wet case 4) as `build_system(Config())` sets
// it up, against the numbers of SPEC.md sections 1-4 and issues 2 and 3:
//   N = m_T / m_p = 0.125 kg / 2.045e-5 kg -> 6112 particles, one of them offset axially
//   k_pp = 1.449e6 N/m, t_c,pp = 8.35e-6 s, t_c,pw = 1.49e-5 s, dt = 2.5e-6 s = 0.30 t_c
//   Fr = sqrt(omega^2 D / (2 g)): 5, 25, 45 RPM -> 0.041, 0.206, 0.370
//   35 % circular segment of R = 60.5 mm: 46.1 mm; the expected fill height within one diameter
//   V_max = beta r_p^3 (Table 2: beta = 0.03 ... 2 -> 59, 113, 391, 1172, 3906 nl)
//   V_f = 4 ml / 6112 = 6.545e-10 m^3, F_max = 2 pi r_p gamma cos(theta) = 1.424e-4 N,
//   Bo = 3 gamma cos(theta) / (2 r_p^2 rho_p g) = 0.71, Ca = 2 m/s * 1e-3 Pa s / (gamma cos theta)
//   S_c(V_max) = (1 + theta/2) V_max^(1/3) = 1.30 r_p at beta = 0.6
// and the time-step guard: dt >= t_c/2 refused naming simulation.time_step, dt > 0.4 t_c warned.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "scene.hpp"
#include "wetdem/core/error.hpp"

using namespace wetdem;
using namespace wetdem::test;

TEST(DrumSetup, Table1Gives6112ParticlesOneOffsetAxially) {
  const System s = build_system(Config());
  ASSERT_EQ(s.particles.size(), 6112u);
  const double R = 0.0605, L = 0.022;
  std::map<double, int> layers;  // particles per axial position
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const Vec3 x = s.particles.position[i];
    EXPECT_LE(std::hypot(x.x, x.y) + r_p, R) << "particle " << s.particles.id[i];
    EXPECT_GE(x.z - r_p, 0.0);
    EXPECT_LE(x.z + r_p, L);
    ++layers[x.z];
  }
  int singles = 0;
  for (const auto& [z, count] : layers) singles += count == 1;
  EXPECT_EQ(singles, 1) << "exactly one particle off the axial grid layers (thesis Figure 5b)";
  // liquid split evenly: 4 ml / 6112
  for (double vf : s.particles.film_volume) EXPECT_DOUBLE_EQ(vf, 4e-6 / 6112.0);
}

TEST(DrumSetup, DerivedNumbersOfTheBuiltInCase) {
  const System s = build_system(Config());
  const DerivedNumbers& d = s.model.derived;
  EXPECT_NEAR(d.particle_mass, 2.045e-5, 0.001e-5);
  EXPECT_NEAR(d.stiffness_pp, 1.449e6, 0.001e6);
  EXPECT_NEAR(d.collision_time_pp, 8.35e-6, 0.01e-6);
  EXPECT_NEAR(d.collision_time_pw, 1.49e-5, 0.01e-5);
  EXPECT_NEAR(d.dt_over_tc, 0.30, 0.005);
  EXPECT_NEAR(d.froude, 0.206, 0.0005);
  EXPECT_NEAR(d.fill_height, 46.1e-3, 2.0 * r_p);
  EXPECT_NEAR(d.v_max, 1.172e-9, 0.001e-9);
  EXPECT_NEAR(d.film_volume_initial, 6.545e-10, 0.001e-10);
  EXPECT_NEAR(d.capillary_force_max, 1.424e-4, 0.001e-4);
  EXPECT_NEAR(d.bond, 0.71, 0.005);
  const double cos_t = std::cos(61.5 * pi / 180.0);
  EXPECT_NEAR(d.capillary_number, 2.0 * 1e-3 / (0.038 * cos_t), 1e-6);  // 0.1103
  EXPECT_NEAR(d.rupture_distance_max / r_p, 1.30, 0.005);
  EXPECT_TRUE(s.model.warnings.empty());
}

TEST(DrumSetup, SegmentHeightOf35Percent) {
  const double R = 0.0605;
  EXPECT_NEAR(segment_height(R, 0.35 * pi * R * R), 46.1e-3, 0.05e-3);
  EXPECT_NEAR(segment_height(R, 0.5 * pi * R * R), R, 1e-9);  // half full: the axis
}

TEST(DrumSetup, FroudeNumbersOfTheStudiedSpeeds) {
  for (auto [rpm, fr] : {std::pair{5.0, 0.041}, {25.0, 0.206}, {45.0, 0.370}}) {
    Config c;
    c.set(fmt::format("drum.rpm={}", rpm));
    EXPECT_NEAR(build_model(c).derived.froude, fr, 0.0005) << rpm << " RPM";
  }
}

TEST(DrumSetup, MaximumBridgeVolumesOfTable2) {
  for (auto [beta, nl_expected] :
       {std::pair{0.03, 59.0}, {0.058, 113.0}, {0.2, 391.0}, {0.6, 1172.0}, {2.0, 3906.0}}) {
    Config c;
    c.set(fmt::format("liquid.beta={}", beta));
    EXPECT_NEAR(build_model(c).derived.v_max / nl, nl_expected, 0.5) << "beta = " << beta;
  }
}

TEST(DrumSetup, TimeStepAtHalfCollisionTimeIsRefused) {
  // t_c,pp = 8.35e-6 s: t_c/2 = 4.18e-6 s
  for (const char* dt : {"4.2e-6", "5e-6", "1e-4"}) {
    Config c;
    c.set(std::string("simulation.time_step=") + dt);
    try {
      build_model(c);
      ADD_FAILURE() << "dt = " << dt << " was accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("simulation.time_step"), std::string::npos) << m;
      EXPECT_NE(m.find("t_c/2"), std::string::npos) << m;
    }
  }
}

TEST(DrumSetup, TimeStepAboveFourTenthsCollisionTimeWarns) {
  Config c;
  c.set("simulation.time_step=3.5e-6");  // 0.42 t_c
  const Model m = build_model(c);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("simulation.time_step"), std::string::npos) << m.warnings[0];
  EXPECT_NE(m.warnings[0].find("3.5e-06"), std::string::npos) << m.warnings[0];    // dt
  EXPECT_NE(m.warnings[0].find("8.351e-06"), std::string::npos) << m.warnings[0];  // t_c
  Config ok;
  ok.set("simulation.time_step=3.3e-6");  // 0.395 t_c
  EXPECT_TRUE(build_model(ok).warnings.empty());
}
