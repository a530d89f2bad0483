// Thesis Eq. 10 (corrected) against the check numbers of SPEC.md section 2.
#include <gtest/gtest.h>

#include <cmath>

#include "wetdem/contact/stiffness.hpp"
#include "wetdem/core/constants.hpp"

using namespace wetdem;

namespace {
const double r_p = 1.25e-3, rho = 2500.0;
const double m_p = rho * 4.0 / 3.0 * pi * r_p * r_p * r_p;
}  // namespace

TEST(Stiffness, Table1GlassParticleParticle) {
  const double ystar = effective_youngs_modulus(6.4e10, 0.2, 6.4e10, 0.2);
  const NormalStiffness s = stiffness_from_material(ystar, 0.5 * r_p, 0.5 * m_p, 0.9, 1.0);
  EXPECT_NEAR(s.stiffness, 1.4489e6, 1.4489e6 * 1e-4);
  EXPECT_NEAR(s.damping, 0.2580, 0.2580 * 2e-4);
  EXPECT_NEAR(collision_time(s.stiffness, s.damping, 0.5 * m_p), 8.35e-6, 8.35e-6 * 1e-3);
}

TEST(Stiffness, Table1GlassAgainstWoodWall) {
  const double ystar = effective_youngs_modulus(6.4e10, 0.2, 1.2e10, 0.3);
  const NormalStiffness s = stiffness_from_material(ystar, r_p, m_p, 0.9, 1.0);
  EXPECT_NEAR(collision_time(s.stiffness, s.damping, m_p), 1.49e-5, 1.49e-5 * 3e-3);
}

TEST(Stiffness, CollisionTimeAndRestitutionRoundTrip) {
  const double m = 0.5 * m_p;
  const NormalStiffness s = stiffness_from_collision_time(1e-5, 0.7, m);
  EXPECT_NEAR(collision_time(s.stiffness, s.damping, m), 1e-5, 1e-5 * 1e-12);
  EXPECT_NEAR(restitution_of(s.stiffness, s.damping, m), 0.7, 1e-12);
}

TEST(Stiffness, DampingGivesRestitution) {
  // gamma = sqrt(4 m* k / (1 + (pi/ln e)^2)) is exactly the damping of restitution e
  for (double e : {0.1, 0.5, 0.9, 0.99}) {
    const double g = damping_for_restitution(1e6, 1e-5, e);
    EXPECT_NEAR(restitution_of(1e6, g, 1e-5), e, 1e-12) << "e = " << e;
  }
}
