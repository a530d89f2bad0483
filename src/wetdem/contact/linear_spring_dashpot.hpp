// The linear spring-dashpot contact law (the default, `particle_particle.law = "linear"`): constant
// normal stiffness k and damping gamma (thesis Eq. 2; k and gamma from material data by Eq. 10 or
// from (t_c, e): contact/stiffness.hpp), tangential k_t = ratio k, gamma_t = ratio gamma, rolling
// k_r = ratio k, gamma_r = ratio gamma; the Coulomb limit, the sliding spring and the rolling
// resistance of contact/contact_law.hpp.
//   f_n = k delta - gamma v_n        [N],  v_n = v_c . n,  while delta > 0, unclipped
// so a head-on collision has restitution e = exp(-gamma t_c / (2 m*)) exactly and
// t_c = pi / sqrt(k/m* - (gamma/(2 m*))^2) at every impact speed.
//
// One file for the law (docs/architecture.md, "Adding a contact law"): the plain part for setup;
// the lane part (WETDEM_LAW_LANES) is the law as the kernels evaluate it, included by
// engine/pair_lanes-inl.h inside its namespace once per vector target and once portable.
#ifndef WETDEM_CONTACT_LINEAR_SPRING_DASHPOT_HPP_
#define WETDEM_CONTACT_LINEAR_SPRING_DASHPOT_HPP_

#include "wetdem/contact/stiffness.hpp"

namespace wetdem {

// The law's parameters, of number type F: double, or (LinearSpringDashpotOf<VD>, in the kernels
// of several species) a vector of each lane's pair's (its fields in this order, F only:
// contact/contact_laws.hpp, LawFields).
template <class F = double>
struct LinearSpringDashpotOf {
  static constexpr const char* name = "linear";
  static constexpr bool needs_mass = false;
  template <class G>
  using Of = LinearSpringDashpotOf<G>;
  F stiffness{};             // k [N/m]
  F damping{};               // gamma [kg/s]
  F tangential_stiffness{};  // k_t [N/m]
  F tangential_damping{};    // gamma_t [kg/s]
  F rolling_stiffness{};     // k_r [N/m]
  F rolling_damping{};       // gamma_r [kg/s]
  // -1/k_t and -1/k_r, or 0 where the spring is off
  F minus_inverse_tangential_stiffness{};
  F minus_inverse_rolling_stiffness{};

  static LinearSpringDashpotOf make(double k, double gamma, double k_t, double gamma_t, double k_r,
                                    double gamma_r) {
    return {k,
            gamma,
            k_t,
            gamma_t,
            k_r,
            gamma_r,
            k_t > 0.0 ? -1.0 / k_t : 0.0,
            k_r > 0.0 ? -1.0 / k_r : 0.0};
  }

  // The numbers `wetdem info` gives and the time-step check reads for a pair (m*, R*) at impact
  // speed v: k, gamma and t_c, the same at every speed (contact/stiffness.hpp).
  void reference(double reduced_mass, double /*radius*/, double /*speed*/, double& k, double& gamma,
                 double& tc) const {
    k = stiffness;
    gamma = damping;
    tc = wetdem::collision_time(stiffness, damping, reduced_mass);
  }
};
using LinearSpringDashpot = LinearSpringDashpotOf<double>;

}  // namespace wetdem

#endif  // WETDEM_CONTACT_LINEAR_SPRING_DASHPOT_HPP_

#ifdef WETDEM_LAW_LANES
// The lane form (engine/pair_lanes-inl.h): constants, and k delta (the same product for every
// target, so the same bits as before the laws were split). F = T: each lane its pair's numbers.
template <class T, class F>
[[gnu::always_inline]] inline void contact_coefficients(
    const ::wetdem::LinearSpringDashpotOf<F>& law, const T& overlap, const T& /*radius*/,
    const T& /*mass*/, LawCoefficients<T>& c) {
  c.elastic = T(law.stiffness) * overlap;
  c.damping = T(law.damping);
  c.tangential_stiffness = T(law.tangential_stiffness);
  c.tangential_damping = T(law.tangential_damping);
  c.minus_inverse_tangential_stiffness = T(law.minus_inverse_tangential_stiffness);
  c.rolling_stiffness = T(law.rolling_stiffness);
  c.rolling_damping = T(law.rolling_damping);
  c.minus_inverse_rolling_stiffness = T(law.minus_inverse_rolling_stiffness);
}
#endif  // WETDEM_LAW_LANES
