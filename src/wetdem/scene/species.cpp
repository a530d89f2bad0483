#include "wetdem/scene/species.hpp"

#include "wetdem/case/config.hpp"
#include "wetdem/core/constants.hpp"

namespace wetdem {

std::vector<SpeciesModel> resolve_species(const Config& c) {
  auto one = [&](const SpeciesSpec* sp) {
    auto get = [&](const std::string& key, const std::string& fallback) {
      const double v = c.get_float(fallback);
      return sp != nullptr ? sp->get(key, v) : v;
    };
    SpeciesModel s;
    s.name = sp != nullptr ? sp->name : "particles";
    s.density = get("density", "particles.density");
    s.youngs_modulus = get("youngs_modulus", "particles.youngs_modulus");
    s.poisson_ratio = get("poisson_ratio", "particles.poisson_ratio");
    s.radius = get("radius", "particles.radius");
    s.radius_std = get("radius_std", "particles.radius_std");
    s.fraction = sp != nullptr ? sp->get("fraction", 1.0) : 1.0;
    s.restitution = get("restitution", "particle_particle.restitution");
    s.friction_static = get("friction_static", "particle_particle.friction_static");
    s.friction_dynamic = get("friction_dynamic", "particle_particle.friction_dynamic");
    s.rolling_friction = get("rolling_friction", "particle_particle.rolling_friction");
    s.contact_angle = radians(get("contact_angle", "liquid.contact_angle"));
    return s;
  };
  std::vector<SpeciesModel> out;
  if (c.species().empty()) {
    out.push_back(one(nullptr));
    return out;
  }
  for (const SpeciesSpec& sp : c.species()) out.push_back(one(&sp));
  return out;
}

std::uint8_t draw_species(const std::vector<SpeciesModel>& species, std::uint64_t seed,
                          std::uint64_t k) {
  if (species.size() <= 1) return 0;
  // SplitMix64's finaliser (Steele, Lea, Flood 2014) of the seed and the number: a stream of
  // its own, apart from the radii's and the places'
  std::uint64_t z = seed * 0x9e3779b97f4a7c15ULL + (k + 1) * 0xd1b54a32d192ed03ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  const double u = static_cast<double>(z >> 11) * 0x1.0p-53;  // [0, 1)
  double total = 0.0;
  for (const auto& s : species) total += s.fraction;
  double cumulative = 0.0;
  for (std::size_t a = 0; a < species.size(); ++a) {
    cumulative += species[a].fraction;
    if (u * total < cumulative) return static_cast<std::uint8_t>(a);
  }
  return static_cast<std::uint8_t>(species.size() - 1);
}

double species_mass(const SpeciesModel& s) {
  return s.density * (4.0 / 3.0 * pi * s.radius * s.radius * s.radius);
}

}  // namespace wetdem
