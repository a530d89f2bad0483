// The dry contact law `evaluate_contact` (contact/contact_law.hpp) on hand-worked numbers:
// linear spring-dashpot normal force f_n = k delta + gamma v_n (thesis Eq. 2), Cundall-Strack
// sliding spring with the Coulomb limit: it sticks (F_t = -k_t xi - gamma_t v_t) while
// |F_t| <= mu_s f_n and slides with |F_t| = mu_d f_n, the spring then rescaled to
// xi = -(F_t + gamma_t v_t) / k_t; the spring is turned into the current tangent plane keeping
// its length; the rolling slider caps its force at mu_r f_n.
// Numbers: k = 1e6 N/m, delta = 1e-5 m -> f_n = 10 N; mu = 0.3 -> Coulomb limit 3 N;
// k_t = 2e5 N/m, dt = 1e-6 s.
#include <gtest/gtest.h>

#include <cmath>

#include "wetdem/contact/contact_law.hpp"

using namespace wetdem;

namespace {
ContactParams params(double gamma_t = 0.0, double mu_s = 0.3, double mu_d = 0.3) {
  ContactParams p;
  p.stiffness = 1e6;
  p.damping = 0.0;
  p.tangential_stiffness = 2e5;
  p.tangential_damping = gamma_t;
  p.friction_static = mu_s;
  p.friction_dynamic = mu_d;
  return p;
}
Kinematics kin(Vec3 vc) {
  return Kinematics{{0, 0, 1}, 1e-5, vc, {}, 0.625e-3, 1e-6};
}
}  // namespace

TEST(ContactLaw, NormalSpringDashpot) {
  ContactParams p = params();
  p.damping = 0.25;
  ContactHistory h;
  // approaching at 0.4 m/s (v_c . n = -0.4): f_n = 1e6 * 1e-5 + 0.25 * 0.4 = 10.1 N
  const ContactForce f = evaluate_contact(p, kin({0, 0, -0.4}), h);
  EXPECT_DOUBLE_EQ(f.normal_force, 10.1);
  // separating: the dashpot pulls, f_n = 10 - 0.1 = 9.9 N
  ContactHistory h2;
  EXPECT_DOUBLE_EQ(evaluate_contact(p, kin({0, 0, 0.4}), h2).normal_force, 9.9);
}

TEST(ContactLaw, SticksBelowCoulombLimit) {
  const ContactParams p = params();
  ContactHistory h;
  h.sliding_spring = {1e-5, 0, 0};  // 2 N of spring force
  // v_t = 1e-3 m/s along x: xi -> 1e-5 + 1e-9; F_t = -2e5 xi = -2.0002 N < 3 N: sticks
  const ContactForce f = evaluate_contact(p, kin({1e-3, 0, 0}), h);
  EXPECT_NEAR(h.sliding_spring.x, 1.0001e-5, 1e-20);
  EXPECT_NEAR(f.tangential_force.x, -2.0002, 1e-12);
  EXPECT_EQ(f.tangential_force.y, 0.0);
  EXPECT_EQ(f.tangential_force.z, 0.0);
}

TEST(ContactLaw, SlidesAtCoulombLimitAndRescalesSpring) {
  const ContactParams p = params();
  ContactHistory h;
  h.sliding_spring = {2e-5, 1e-5, 0};  // trial |F_t| = 2e5 * sqrt(5) * 1e-5 = 4.47 N > 3 N
  const ContactForce f = evaluate_contact(p, kin({}), h);
  EXPECT_NEAR(norm(f.tangential_force), 3.0, 1e-12);
  // direction kept: -(2, 1, 0)/sqrt(5)
  EXPECT_NEAR(f.tangential_force.x, -3.0 * 2.0 / std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(f.tangential_force.y, -3.0 * 1.0 / std::sqrt(5.0), 1e-12);
  // spring rescaled to the capped force: |xi| = 3 N / k_t = 1.5e-5 m
  EXPECT_NEAR(norm(h.sliding_spring), 1.5e-5, 1e-18);
  EXPECT_NEAR(h.sliding_spring.x, 1.5e-5 * 2.0 / std::sqrt(5.0), 1e-18);
  // exactly at the limit it still sticks (|F_t| > mu f_n is the slip condition)
  ContactHistory at;
  at.sliding_spring = {1.5e-5, 0, 0};
  const ContactForce g = evaluate_contact(p, kin({}), at);
  EXPECT_NEAR(g.tangential_force.x, -3.0, 1e-12);
  EXPECT_NEAR(at.sliding_spring.x, 1.5e-5, 1e-18);
}

TEST(ContactLaw, SlidingWithDashpotAndDynamicFriction) {
  // gamma_t = 100 kg/s, mu_s = 0.3, mu_d = 0.2: a sliding contact gives mu_d f_n = 2 N, and the
  // spring is reset so that -k_t xi - gamma_t v_t reproduces it
  const ContactParams p = params(100.0, 0.3, 0.2);
  ContactHistory h;
  h.sliding_spring = {0, 1e-5, 0};
  const Vec3 vt{0, 0.02, 0};  // trial F_t = -2e5 * (1e-5 + 2e-8) - 100 * 0.02 = -4.004 N
  const ContactForce f = evaluate_contact(p, kin(vt), h);
  EXPECT_NEAR(f.tangential_force.y, -2.0, 1e-12);
  EXPECT_NEAR(h.sliding_spring.y, -(-2.0 + 100 * 0.02) / 2e5, 1e-18);  // = 0: all dashpot
  // the static limit decides stick or slip: a trial of 2.5 N (> mu_d f_n, < mu_s f_n) sticks
  ContactHistory h2;
  h2.sliding_spring = {1.25e-5, 0, 0};
  EXPECT_NEAR(evaluate_contact(p, kin({}), h2).tangential_force.x, -2.5, 1e-12);
}

TEST(ContactLaw, SpringTurnsIntoTangentPlaneKeepingLength) {
  const ContactParams p = params();
  ContactHistory h;
  h.sliding_spring = {3e-6, 0, 4e-6};  // |xi| = 5e-6, partly along n = z
  evaluate_contact(p, kin({}), h);
  EXPECT_NEAR(h.sliding_spring.z, 0.0, 1e-22);
  EXPECT_NEAR(norm(h.sliding_spring), 5e-6, 1e-20);
  EXPECT_NEAR(h.sliding_spring.x, 5e-6, 1e-20);
}

TEST(ContactLaw, RollingSliderCappedAtRollingFriction) {
  ContactParams p = params();
  p.rolling = true;
  p.rolling_stiffness = 2e5;
  p.rolling_friction = 0.01;  // limit 0.1 N
  ContactHistory h;
  Kinematics k = kin({});
  k.angular_velocity = {0, 1000, 0};  // v_r = -r* w x n = -0.625e-3 (1000 y x z) = (-0.625, 0, 0)
  for (int i = 0; i < 100; ++i) evaluate_contact(p, k, h);  // spring 6.25e-5 m, trial 12.5 N
  const ContactForce f = evaluate_contact(p, k, h);
  EXPECT_NEAR(norm(f.rolling_force), 0.1, 1e-12);
  EXPECT_GT(f.rolling_force.x, 0.0);  // against v_r
  // off: no rolling force at all
  p.rolling = false;
  ContactHistory h2;
  EXPECT_EQ(norm(evaluate_contact(p, k, h2).rolling_force), 0.0);
}
