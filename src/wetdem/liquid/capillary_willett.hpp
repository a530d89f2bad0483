// Capillary bridge force and rupture distance.
//
// Willett et al. (2000), thesis Eq. 4-6, full-gap form (coefficients 1.05 and 2.5; the half-gap
// form has 2.1 and 10 and must not be mixed in):
//   F_max = 2 pi r gamma cos(theta)                  [N]   touching (delta >= 0): constant
//   S_bar = s sqrt(r / V_b),  s = -delta > 0          [-]   separation normalised
//   F     = F_max / (1 + 1.05 S_bar + 2.5 S_bar^2)    [N]   separated, bridge present
//   F     = 0                                               no liquid in the bridge
// r is the pair radius 2 r_i r_j / (r_i + r_j) (= r_p for equal spheres); for a sphere against a
// plane r = 2 r_i. The force is attractive, along -n on particle i.
// Rupture distance (Lian et al. 1993, thesis Eq. 7): S_c = (1 + theta/2) V_b^(1/3), theta in rad.
#pragma once

#include <cmath>

#include "wetdem/core/constants.hpp"

namespace wetdem {

// The parameters of one kind of bridge (particle-particle, or particle-wall with its own angle).
struct BridgeLaw {
  double contact_angle = 0.0;     // theta [rad]
  double force_per_radius = 0.0;  // 2 pi gamma cos(theta) [N/m]
  double rupture_factor = 1.0;    // 1 + theta/2 [-]

  static BridgeLaw make(double surface_tension, double contact_angle_rad) {
    BridgeLaw b;
    b.contact_angle = contact_angle_rad;
    // cos(pi/2) is 6e-17 in floating point: a 90 degree angle has no capillary force at all
    const double c = std::cos(contact_angle_rad);
    b.force_per_radius = 2.0 * pi * surface_tension * (std::fabs(c) < 1e-12 ? 0.0 : c);
    b.rupture_factor = 1.0 + 0.5 * contact_angle_rad;
    return b;
  }
};

// Pair radius r of Eq. 4-6 for two spheres.
inline double bridge_pair_radius(double r_i, double r_j) {
  return 2.0 * r_i * r_j / (r_i + r_j);
}

// Capillary force magnitude [N] (attractive). `separation` s = -delta [m], negative or zero when
// touching; `pair_radius` r [m]; `bridge_volume` V_b [m^3].
inline double capillary_force(const BridgeLaw& law, double pair_radius, double separation,
                              double bridge_volume) {
  if (!(bridge_volume > 0.0)) return 0.0;
  const double f_max = law.force_per_radius * pair_radius;
  if (separation <= 0.0) return f_max;
  const double s_bar = separation * std::sqrt(pair_radius / bridge_volume);
  return f_max / (1.0 + 1.05 * s_bar + 2.5 * s_bar * s_bar);
}

// Rupture distance S_c [m] of a bridge of volume V_b (Eq. 7).
inline double rupture_distance(const BridgeLaw& law, double bridge_volume) {
  return bridge_volume > 0.0 ? law.rupture_factor * std::cbrt(bridge_volume) : 0.0;
}

}  // namespace wetdem
