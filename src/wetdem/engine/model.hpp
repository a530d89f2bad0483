// Model: everything a run needs, resolved from the case file once at setup and validated there.
// Hot loops read only these typed numbers, never the case file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wetdem/boundary/periodic.hpp"
#include "wetdem/contact/contact_law.hpp"
#include "wetdem/liquid/bridge_laws.hpp"
#include "wetdem/liquid/migration_rule.hpp"
#include "wetdem/neighbor/linked_cells.hpp"
#include "wetdem/walls/wall.hpp"

namespace wetdem {

class Config;

struct LiquidModel {
  bool enabled = false;
  double surface_tension = 0.0;        // gamma [N/m]
  double contact_angle = 0.0;          // theta [rad]
  std::string bridge_law = "willett";  // liquid.bridge_law (liquid/bridge_laws.hpp)
  BridgeLaw pair_law;                  // particle-particle bridges
  // several species (Model::species): the bridges of the pair of species (a, b) at a S + b, and
  // of species a at wall w at a W + w (their contact angles: scene/species.hpp); else empty
  std::vector<BridgeLaw> species_pair_laws, species_wall_laws;
  double beta = 0.6;                      // V_max = beta r^3 [-]
  double max_bridge_volume = 0;           // absolute V_max [m^3]; 0 = from beta
  std::string migration_rule = "thesis";  // liquid.migration_rule (liquid/migration_rules.hpp)
  MigrationRule migration;                // the rule, its C_D and the thesis' altered rule
  double viscosity = 1e-3;                // mu_l [Pa s]
  bool lubrication = false;

  // Maximum bridge volume (thesis Eq. 3) for a bridge of radius r (pair radius, or r_i at a wall).
  double v_max(double r) const {
    return max_bridge_volume > 0.0 ? max_bridge_volume : beta * r * r * r;
  }
};

struct DrumModel {
  bool enabled = false;
  double radius = 0.0;          // R = D/2 [m]
  double length = 0.0;          // L [m]
  double angular_speed = 0.0;   // omega [rad/s] about +z
  double rotation_start = 0.0;  // t_rot [s]
  // Angular velocity [rad/s] about +z at time t: at rest before t_rot.
  double angular_velocity(double t) const {
    return enabled && t >= rotation_start ? angular_speed : 0.0;
  }
  // Drum angle [rad] at time t (for output and checkpoints).
  double angle(double t) const {
    return t > rotation_start ? angular_speed * (t - rotation_start) : 0.0;
  }
};

// Removal of particles through an outlet (outflow.*): those whose centre lies in the box
// [lower, upper] at a list build leave; their liquid leaves with them (the film, all of their
// wall bridges, half of each bridge with a particle, the other half to the partner's film: a
// rupture with C_D = 0). With `reinsert` they come back instead at a random free place in the
// box [reinsert_lower, reinsert_upper] with `reinsert_velocity` and all that liquid as their
// film (the classic steady silo: no mass or liquid leaves).
struct OutflowModel {
  bool enabled = false;
  Vec3 lower, upper;
  bool reinsert = false;
  Vec3 reinsert_lower, reinsert_upper, reinsert_velocity;
  std::uint64_t seed = 1;  // the reinsertion's random places: from the seed, id and count
};

// Pouring during the run (pour.*): from `start` on, at `rate` particles per second up to `count`,
// new particles appear at random free places in the box [lower, upper] with `velocity` and film
// `film_volume`, at the list builds (those that find no place wait for the next build). Radii as
// particles.radius_distribution, drawn per poured particle from the seed and its number.
struct PourModel {
  bool enabled = false;
  Vec3 lower, upper, velocity;
  double rate = 0.0, start = 0.0;  // [1/s], [s]
  std::uint64_t count = 0;
  double film_volume = 0.0;  // [m^3]
  double density = 0.0;      // [kg/m^3]
  // radii: "single" (radius), "normal" (radius, radius_std, cut at 3 std) or "list"
  std::string distribution = "single";
  double radius = 0.0, radius_std = 0.0;
  std::vector<double> radius_list;
  std::uint64_t seed = 1;
};

struct OutputModel {
  double interval = 0.01;
  double vtu_interval = 0.1;
  bool contacts = true;
  double progress_interval = 5.0;
};

// Numbers derived at setup, printed by `wetdem info`.
struct DerivedNumbers {
  double particle_mass = 0;    // mean [kg]
  double particle_radius = 0;  // mean [m]
  // the contact laws, and k, gamma, t_c of the reference pair (Hertz-Mindlin: the secant stiffness
  // and the damping at the largest overlap of an impact at characteristic_speed, and the undamped
  // collision time of that impact)
  std::string contact_law_pp = "linear", contact_law_pw = "linear";
  double stiffness_pp = 0, damping_pp = 0, collision_time_pp = 0;
  double stiffness_pw = 0, damping_pw = 0, collision_time_pw = 0;
  double dt_over_tc = 0;
  double froude = 0;
  double fill_height = 0;
  double neighbour_range = 0;  // list reach beyond contact (skin) [m]
  double v_max = 0, film_volume_initial = 0, capillary_force_max = 0, rupture_distance_max = 0;
  // the liquid the run holds in all: the initial films and what the pour brings [m^3]
  double liquid_initial = 0, liquid_poured = 0;
  double bond = 0, capillary_number = 0;
};

// One species of particles ([[species]], case/config.hpp SpeciesSpec): its material and its
// share of the particles a scene creates. A run without [[species]] has one, from particles.*.
struct SpeciesModel {
  std::string name;
  double density = 0.0;                   // rho_p [kg/m^3]
  double youngs_modulus = 0.0;            // Y [Pa]
  double poisson_ratio = 0.0;             // nu [-]
  double radius = 0.0, radius_std = 0.0;  // r (mean), its std (0: all r) [m]
  double fraction = 1.0;                  // share of the particles created by a scene [-]
  double restitution = 0.0;               // e with a particle of its own kind [-]
  double friction_static = 0.0, friction_dynamic = 0.0, rolling_friction = 0.0;  // [-]
  double contact_angle = 0.0;                                                    // theta [rad]
};

struct Model {
  double dt = 2.5e-6;
  double end_time = 10.0;
  Vec3 gravity{0, -9.81, 0};
  double max_speed = 100.0;
  ContactParams particle_particle;
  ContactParams particle_wall;
  // Several species (more than one entry; else one, the particles.* material, and the two
  // vectors below empty): the parameters of the pair of species (a, b) at a S + b and of
  // species a at the walls at a, by the mixing rules (scene/species.hpp). particle_particle and
  // particle_wall then hold the pass's law and flags (rolling: on where any type has it).
  std::vector<SpeciesModel> species;
  std::vector<ContactParams> species_pairs, species_walls;
  LiquidModel liquid;
  DrumModel drum;
  std::vector<Wall> walls;
  PeriodicBox periodic;  // domain.periodic: the periodic axes and their periods
  OutflowModel outflow;
  PourModel pour;
  double skin = 0.0;  // [m]
  int sort_interval = 20;
  SortOrder sort_order = SortOrder::Cells;
  // Moving walls (Wall::motion): the list is built at least every this many steps (0: no wall
  // moves; scene/setup.cpp)
  std::uint64_t wall_rebuild_every = 0;
  OutputModel output;
  DerivedNumbers derived;
  std::vector<std::string> warnings;  // said once at setup (e.g. dt close to the limit)
};

}  // namespace wetdem
