// Species of particles ([[species]] in the case file): each particle is of one species, and the
// parameters of a contact come from the species of its two bodies by the mixing rules below
// (pure functions; scene/setup.cpp applies them once per species pair and per species at the
// walls, Model::species_pairs and species_walls). Without [[species]] a run has one species, the
// material of particles.*, and every number is as it was before species existed.
//
// Mixing rules for species a and b (as MercuryDPM's mixed species and LIGGGHTS' per-type-pair
// coefficients are used for glass and steel beads; an explicit value per pair is not yet a key):
//   effective modulus (Hertz):     1/E*_ab = (1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b
//   effective shear modulus (Mindlin): 1/G*_ab = 2(2 - nu_a)(1 + nu_a)/E_a + 2(2 - nu_b)(1 +
//   nu_b)/E_b reduced radius and mass of the reference pair (the linear law's material model,
//   thesis Eq. 10):  r*_ab = r_a r_b / (r_a + r_b),  m*_ab = m_a m_b / (m_a + m_b)  (r_a/2, m_a/2
//   for a = b) restitution, sliding and rolling friction: the geometric mean, x_ab = sqrt(x_a x_b)
//     (x_aa = x_a)
//   contact angle of a bridge between them: cos theta_ab = (cos theta_a + cos theta_b) / 2, the
//     mean of the two solid-liquid contacts of a symmetric bridge (Willett et al. 2000 treat
//     one angle; the mean of the cosines is the first-order form for two)
// At a wall: E* and G* of the species with the wall's material (particle_wall.youngs_modulus,
// poisson_ratio); restitution and friction are the wall's (particle_wall.*); r* = r_a, m* = m_a.
//
// Which particle is of which species: the k-th particle a scene creates (drum grid, fill, pour;
// k from 0 in the order of creation) is of the species whose cumulative fraction first exceeds
// u_k, a uniform number in [0, 1) hashed from (simulation.seed, k), with the fractions scaled to
// sum to 1. A particle file's `species` column names the index (0-based, in [[species]] order).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "wetdem/engine/model.hpp"

namespace wetdem {

class Config;

namespace mixing {
// geometric mean sqrt(x_a x_b) [-]; exactly x where both are x
inline double geometric_mean(double a, double b) {
  return a == b ? a : std::sqrt(a * b);
}
// r*_ab or m*_ab of two bodies; half of x where both are x (as one species)
inline double reduced(double a, double b) {
  return a == b ? 0.5 * a : a * b / (a + b);
}
// the contact angle [rad] of a bridge between species of angles a and b
inline double contact_angle(double a, double b) {
  return a == b ? a : std::acos(0.5 * (std::cos(a) + std::cos(b)));
}
}  // namespace mixing

// The species of a case: [[species]] resolved against the case's keys (SpeciesSpec::get), in
// their order; one species from particles.* where there is no [[species]].
std::vector<SpeciesModel> resolve_species(const Config& c);

// The species of the k-th particle a scene creates (see above).
std::uint8_t draw_species(const std::vector<SpeciesModel>& species, std::uint64_t seed,
                          std::uint64_t k);

// The mass [kg] of a species' bead of its mean radius.
double species_mass(const SpeciesModel& s);

}  // namespace wetdem
