// Per-particle analysis fields of the thesis (section 2.7, SPEC section 5), all in the drum's
// cross-section (x, y):
//   flow velocity   phi_i = (v_i - omega x x_i)_(x,y), drum axis = z through the origin   [m/s]
//   flow speed      |phi_i|                                       thesis Eq. 11            [m/s]
//   temperature     T_i = 1/2 |phi_i - phi_av,i|^2, phi_av,i the mean flow velocity of the
//                   particles within r_T = 3 r_p of i (i included)  thesis Eq. 12        [m^2/s^2]
//   strain rate     eps_i = max |phi_a - phi_b| / (2 r_s) over the particles a, b within
//                   r_s = 3 r_p of i (i included)                   thesis Eq. 13          [1/s]
// Eq. 13 is taken on the flow velocities (drum frame), so a bed turning rigidly with the drum has
// zero strain rate (on lab velocities it would read about omega there). For a lattice it reads
// G * (largest height span of particles inside the search sphere) / (2 r_s) in a simple shear
// v_x = G y, i.e. biased low (2/3 G for a simple cubic lattice, 0.943 G for fcc); the
// coarse-grained strain rate of maps.hpp is the unbiased measure (thesis Appendix B).
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

// A uniform cell list over a point set, for the fixed-radius searches of Eq. 12 and Eq. 13.
class NeighbourGrid {
 public:
  NeighbourGrid(std::span<const Vec3> points, double cell);
  // Calls f(j) for every point j within `radius` (<= cell) of x, i itself included.
  void for_each_within(const Vec3& x, double radius,
                       const std::function<void(std::uint32_t)>& f) const;
  // The same, into `out` (cleared), in ascending index order.
  void within(const Vec3& x, double radius, std::vector<std::uint32_t>& out) const;

 private:
  std::span<const Vec3> points_;
  double cell_ = 1.0;
  Vec3 lo_;
  std::int64_t nx_ = 1, ny_ = 1, nz_ = 1;
  std::vector<std::uint32_t> start_, items_;
  std::int64_t coord(double v, double lo, std::int64_t n) const;
};

// Eq. 11: the in-plane velocity relative to the drum wall velocity omega_z z x x.
std::vector<Vec3> flow_velocity(std::span<const Vec3> positions, std::span<const Vec3> velocities,
                                double omega_z);
std::vector<double> flow_speed(std::span<const Vec3> flow_velocities);
// Eq. 12 with neighbours within `radius` [m].
std::vector<double> granular_temperature(std::span<const Vec3> positions,
                                         std::span<const Vec3> flow_velocities, double radius);
// Eq. 13 with search radius r_s [m].
std::vector<double> strain_rate_eq13(std::span<const Vec3> positions,
                                     std::span<const Vec3> flow_velocities, double r_s);

struct ParticleAnalysis {
  std::vector<Vec3> flow_velocity;
  std::vector<double> flow_speed, granular_temperature, strain_rate;
};
// All of them, with radii in multiples of the mean radius r_p.
ParticleAnalysis particle_analysis(std::span<const Vec3> positions,
                                   std::span<const Vec3> velocities, double omega_z,
                                   double particle_radius, double temperature_radii,
                                   double strain_radii, bool with_temperature = true);

}  // namespace wetdem
