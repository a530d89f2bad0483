// Normal stiffness k and damping gamma of the linear spring-dashpot, and its collision time.
//
// Thesis Eq. 10 (Hagen 2020, after Luding et al. 2005 and Brilliantov et al. 1996), with the
// misprints fixed as in SPEC.md section 2:
//   1/Y*  = (1 - nu_i^2)/Y_i + (1 - nu_j^2)/Y_j                        [Pa]
//   k     = 16/15 sqrt(r*) Y* (15 m* v^2 / (16 sqrt(r*) Y*))^(1/5)     [N/m]
//   gamma = sqrt(4 m* k / (1 + (pi / ln e)^2))                          [kg/s]
//   omega = sqrt(k/m* - (gamma/(2 m*))^2),  t_c = pi / omega            [s]
// v is a characteristic impact speed (1 m/s in the thesis; t_c ~ v^(-1/5) depends little on it).
// Given (t_c, e) directly: gamma = -2 m* ln e / t_c, k = m* ((pi/t_c)^2 + (gamma/(2 m*))^2).
#pragma once

#include <cmath>

#include "wetdem/core/constants.hpp"

namespace wetdem {

struct NormalStiffness {
  double stiffness = 0.0;  // k [N/m]
  double damping = 0.0;    // gamma [kg/s]
};

// Effective Young's modulus Y* [Pa] of two bodies (a wall is a body with its own Y and nu).
inline double effective_youngs_modulus(double y_i, double nu_i, double y_j, double nu_j) {
  return 1.0 / ((1.0 - nu_i * nu_i) / y_i + (1.0 - nu_j * nu_j) / y_j);
}

// Damping that gives restitution e for stiffness k and reduced mass m*.
inline double damping_for_restitution(double k, double reduced_mass, double restitution) {
  const double q = pi / std::log(restitution);
  return std::sqrt(4.0 * reduced_mass * k / (1.0 + q * q));
}

// Corrected thesis Eq. 10.
inline NormalStiffness stiffness_from_material(double youngs_star, double reduced_radius,
                                               double reduced_mass, double restitution,
                                               double characteristic_speed) {
  const double s = std::sqrt(reduced_radius) * youngs_star;
  const double k =
      16.0 / 15.0 * s *
      std::pow(15.0 * reduced_mass * characteristic_speed * characteristic_speed / (16.0 * s), 0.2);
  return {k, damping_for_restitution(k, reduced_mass, restitution)};
}

// (t_c, e) given: the spring-dashpot that has exactly this collision time and restitution.
inline NormalStiffness stiffness_from_collision_time(double collision_time, double restitution,
                                                     double reduced_mass) {
  const double gamma = -2.0 * reduced_mass * std::log(restitution) / collision_time;
  const double w = pi / collision_time;
  const double h = gamma / (2.0 * reduced_mass);
  return {reduced_mass * (w * w + h * h), gamma};
}

// Collision time t_c = pi / omega of a linear spring-dashpot; +inf when over-damped.
inline double collision_time(double k, double gamma, double reduced_mass) {
  const double h = gamma / (2.0 * reduced_mass);
  const double w2 = k / reduced_mass - h * h;
  if (w2 <= 0.0) return INFINITY;
  return pi / std::sqrt(w2);
}

// Restitution of a head-on collision of the (unclipped) linear spring-dashpot.
inline double restitution_of(double k, double gamma, double reduced_mass) {
  const double h = gamma / (2.0 * reduced_mass);
  return std::exp(-h * collision_time(k, gamma, reduced_mass));
}

}  // namespace wetdem
