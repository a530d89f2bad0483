// Hertz-Mindlin contact law: Hertzian normal force with the damping of a restitution independent
// of impact speed, Mindlin's tangential stiffness; the Coulomb limit, the sliding spring and the
// rolling resistance of contact/contact_law.hpp. `particle_particle.law = "hertz_mindlin"` (and
// `particle_wall.law`). A wall is a partner of infinite mass and radius: m* = m_i, R* = r_i.
//
// Normal (Hertz 1882; damping: Tsuji et al. 1992, in the form of LIGGGHTS' `model hertz` and
// Antypov & Elliott 2011, EPL 94, 50004), applied while delta > 0, unclipped like the linear law:
//   1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j                             [Pa]
//   f_n  = 4/3 E* sqrt(R*) delta^(3/2) - gamma_n v_n                        [N]  (v_n = v_c . n)
//   S_n  = 2 E* sqrt(R* delta)                                              [N/m] (df/d delta)
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  beta = ln e / sqrt(ln^2 e + pi^2)   [kg/s]
// With gamma_n ~ delta^(1/4) the equation of motion has no velocity scale, so the restitution of a
// head-on collision is the same at every impact speed; for this coefficient it is e itself
// (measured: within 2e-6 for e = 0.1 ... 0.99, tests/physics/test_hertz_mindlin.cpp).
// Tangential (Mindlin 1949, without micro-slip history; LIGGGHTS' `tangential history`):
//   1/G* = 2 (2 - nu_i)(1 + nu_i)/E_i + 2 (2 - nu_j)(1 + nu_j)/E_j          [Pa]
//   k_t  = 8 G* sqrt(R* delta),  gamma_t = -2 sqrt(5/6) beta sqrt(k_t m*)    [N/m], [kg/s]
//   and the spring xi of contact/contact_law.hpp: rotated into the tangent plane, xi += v_t dt,
//   F_t = -k_t xi - gamma_t v_t, capped at mu_d |f_n| where |F_t| > mu_s |f_n| (xi reset).
// Rolling (Luding 2008, as the linear law): k_r = rolling_stiffness_ratio 4/3 E* sqrt(R* delta)
//   (the secant normal stiffness f_el / delta), gamma_r = rolling_damping_ratio gamma_n.
// Collision time of an undamped head-on impact at speed v (Hertz; from the energy integral,
// 4/5 B(2/5, 1/2) (15/16)^(2/5) = 2.8683, the 2.87 of the literature):
//   t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5)                                  [s]
// Damping lengthens it (e = 0.9: by 1.1 %): the time-step check (scene/setup.cpp) takes this one,
// at the case's `characteristic_speed`.
// Valid: E*, G* > 0; 0 < e <= 1; m* > 0 (a pair of two fixed particles gets no damping).
//
// One file for the law (docs/architecture.md, "Adding a contact law"): the plain part below for
// setup; the lane part (WETDEM_LAW_LANES) is the law as the kernels evaluate it, included by
// engine/pair_lanes-inl.h inside its namespace once per vector target and once portable.
#ifndef WETDEM_CONTACT_HERTZ_MINDLIN_HPP_
#define WETDEM_CONTACT_HERTZ_MINDLIN_HPP_

#include <cmath>

#include "wetdem/core/constants.hpp"

namespace wetdem {

// The law's parameters, of number type F: double, or (HertzMindlinOf<VD>, in the kernels of
// several species) a vector of each lane's pair's (its fields in this order, F only:
// contact/contact_laws.hpp, LawFields).
template <class F = double>
struct HertzMindlinOf {
  static constexpr const char* name = "hertz_mindlin";
  static constexpr bool needs_mass = true;  // the kernels gather m* for the damping
  template <class G>
  using Of = HertzMindlinOf<G>;
  F youngs_star{};  // E* [Pa]
  F shear_star{};   // G* [Pa]
  F beta{};         // ln e / sqrt(ln^2 e + pi^2) [-], <= 0
  // the lane form's factors (make)
  F normal_factor{};            // 4/3 E* [Pa]: f_el = normal_factor sqrt(R* delta) delta
  F normal_stiffness_factor{};  // 2 E* [Pa]: S_n = factor sqrt(R* delta)
  F tangential_factor{};        // 8 G* [Pa]: k_t = factor sqrt(R* delta)
  F damping_factor{};           // -2 sqrt(5/6) beta [-] >= 0
  F rolling_stiffness_ratio{};  // k_r / (4/3 E* sqrt(R* delta)) [-]
  F rolling_damping_ratio{};    // gamma_r / gamma_n [-]

  static HertzMindlinOf make(double youngs_star, double shear_star, double restitution,
                             double rolling_stiffness_ratio, double rolling_damping_ratio) {
    HertzMindlinOf h;
    h.youngs_star = youngs_star;
    h.shear_star = shear_star;
    const double ln_e = std::log(restitution);
    h.beta = ln_e / std::sqrt(ln_e * ln_e + pi * pi);
    h.normal_factor = 4.0 / 3.0 * youngs_star;
    h.normal_stiffness_factor = 2.0 * youngs_star;
    h.tangential_factor = 8.0 * shear_star;
    h.damping_factor = -2.0 * std::sqrt(5.0 / 6.0) * h.beta;
    h.rolling_stiffness_ratio = rolling_stiffness_ratio;
    h.rolling_damping_ratio = rolling_damping_ratio;
    return h;
  }

  // Duration [s] of an undamped head-on collision at impact speed v of bodies with m* and R*.
  double collision_time(double reduced_mass, double reduced_radius, double speed) const {
    return hertz_collision_constant *
           std::pow(
               reduced_mass * reduced_mass / (reduced_radius * youngs_star * youngs_star * speed),
               0.2);
  }
  // Largest overlap [m] of that collision: delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
  double largest_overlap(double reduced_mass, double reduced_radius, double speed) const {
    return std::pow(
        15.0 * reduced_mass * speed * speed / (16.0 * youngs_star * std::sqrt(reduced_radius)),
        0.4);
  }
  // The numbers `wetdem info` gives and the time-step check reads for a pair (m*, R*) at impact
  // speed v: the secant stiffness and the damping at the impact's largest overlap, and its
  // (undamped) collision time, the shortest of all impacts up to v (t_c ~ v^-1/5).
  void reference(double reduced_mass, double reduced_radius, double speed, double& k, double& gamma,
                 double& tc) const {
    const double a =
        std::sqrt(reduced_radius * largest_overlap(reduced_mass, reduced_radius, speed));
    k = normal_factor * a;
    gamma = damping_factor * std::sqrt(normal_stiffness_factor * a * reduced_mass);
    tc = collision_time(reduced_mass, reduced_radius, speed);
  }
  // 4/5 B(2/5, 1/2) (15/16)^(2/5) = 4 Gamma(2/5) Gamma(1/2) / (5 Gamma(9/10)) (15/16)^(2/5)
  static constexpr double hertz_collision_constant = 2.8682656991953315;
};
using HertzMindlin = HertzMindlinOf<double>;

// Effective shear modulus G* [Pa] of two bodies (Mindlin): 1/G* = 2(2 - nu)(1 + nu)/E summed.
inline double effective_shear_modulus(double y_i, double nu_i, double y_j, double nu_j) {
  return 1.0 / (2.0 * (2.0 - nu_i) * (1.0 + nu_i) / y_i + 2.0 * (2.0 - nu_j) * (1.0 + nu_j) / y_j);
}

}  // namespace wetdem

#endif  // WETDEM_CONTACT_HERTZ_MINDLIN_HPP_

#ifdef WETDEM_LAW_LANES
// The lane form (engine/pair_lanes-inl.h): the coefficients of one touching contact, for T = double
// or a vector of pairs. overlap <= 0 (lanes that do not touch) gives zeros, never NaN.
template <class T, class F>
[[gnu::always_inline]] inline void contact_coefficients(const ::wetdem::HertzMindlinOf<F>& law,
                                                        const T& overlap, const T& reduced_radius,
                                                        const T& reduced_mass,
                                                        LawCoefficients<T>& c) {
  const T zero(0.0);
  const T delta = select(overlap > zero, overlap, zero);
  const T a = sqrt_(reduced_radius * delta);  // sqrt(R* delta), the contact radius [m]
  const T secant = T(law.normal_factor) * a;  // 4/3 E* sqrt(R* delta) [N/m]
  c.elastic = secant * delta;                 // 4/3 E* sqrt(R*) delta^(3/2) [N]
  const T damping(law.damping_factor);
  c.damping = damping * sqrt_((T(law.normal_stiffness_factor) * a) * reduced_mass);
  const T kt = T(law.tangential_factor) * a;
  c.tangential_stiffness = kt;
  c.tangential_damping = damping * sqrt_(kt * reduced_mass);
  const auto springs = kt > zero;
  c.minus_inverse_tangential_stiffness =
      select(springs, T(-1.0) / select(springs, kt, T(1.0)), zero);
  const T kr = T(law.rolling_stiffness_ratio) * secant;
  c.rolling_stiffness = kr;
  c.rolling_damping = T(law.rolling_damping_ratio) * c.damping;
  const auto rolls = kr > zero;
  c.minus_inverse_rolling_stiffness = select(rolls, T(-1.0) / select(rolls, kr, T(1.0)), zero);
}
#endif  // WETDEM_LAW_LANES
