#include "wetdem/run/info.hpp"

namespace wetdem {

nlohmann::ordered_json derived_numbers(const System& s) {
  const auto& d = s.model.derived;
  const auto& m = s.model;
  nlohmann::ordered_json j;
  j["particles"] = s.particles.size();
  j["particle_mass"] = d.particle_mass;
  j["particle_radius"] = d.particle_radius;
  j["contact_law_pp"] = d.contact_law_pp;
  j["contact_law_pw"] = d.contact_law_pw;
  j["stiffness_pp"] = d.stiffness_pp;
  j["damping_pp"] = d.damping_pp;
  j["collision_time_pp"] = d.collision_time_pp;
  j["stiffness_pw"] = d.stiffness_pw;
  j["damping_pw"] = d.damping_pw;
  j["collision_time_pw"] = d.collision_time_pw;
  j["time_step"] = m.dt;
  j["dt_over_tc"] = d.dt_over_tc;
  j["froude"] = d.froude;
  j["fill_height"] = d.fill_height;
  j["neighbour_range"] = d.neighbour_range;
  j["periodic"] = m.periodic.axes();  // the periodic axes ("" = none)
  j["liquid"] = m.liquid.enabled;
  j["bridge_law"] = m.liquid.bridge_law;
  j["migration_rule"] = m.liquid.migration_rule;
  j["v_max"] = d.v_max;
  j["film_volume_initial"] = d.film_volume_initial;
  j["liquid_initial"] = d.liquid_initial;
  j["liquid_poured"] = d.liquid_poured;
  j["capillary_force_max"] = d.capillary_force_max;
  j["rupture_distance_max"] = d.rupture_distance_max;
  j["bond"] = d.bond;
  j["capillary_number"] = d.capillary_number;
  if (m.species.size() > 1) {  // each species, with its share of the particles
    std::vector<std::size_t> count(m.species.size(), 0);
    for (const std::uint8_t a : s.particles.species) ++count[a];
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (std::size_t a = 0; a < m.species.size(); ++a)
      list.push_back({{"name", m.species[a].name},
                      {"particles", count[a]},
                      {"density", m.species[a].density},
                      {"radius", m.species[a].radius},
                      {"youngs_modulus", m.species[a].youngs_modulus}});
    j["species"] = list;
  }
  j["particle_steps"] = static_cast<double>(s.particles.size()) * (m.end_time / m.dt);
  j["warnings"] = m.warnings;
  return j;
}

}  // namespace wetdem
