#include "wetdem/case/config.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "wetdem/contact/contact_laws.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/liquid/bridge_laws.hpp"
#include "wetdem/liquid/migration_rules.hpp"

namespace wetdem {

namespace {

constexpr double inf = INFINITY;

KeySpec make_spec(std::string key, KeyType type, ConfigValue def, std::string unit,
                  std::string doc) {
  KeySpec s;
  s.key = std::move(key);
  s.type = type;
  s.default_value = std::move(def);
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  return s;
}

// A value as the user wrote it, for messages. Arrays and tables are joined here: toml++ 3.3's
// formatter converts a negative log10 to size_t when it lays out an array of numbers below 1
// (undefined behaviour, found by fuzz_case_file).
std::string show(const toml::node& node) {
  if (const auto* a = node.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + show(*a->get(i));
    return out + "]";
  }
  if (const auto* t = node.as_table()) {
    std::string out = "{";
    bool first = true;
    for (const auto& [k, v] : *t) {
      out += (first ? " " : ", ") + std::string(k.str()) + " = " + show(v);
      first = false;
    }
    return out + (first ? "}" : " }");
  }
  // a number as the shortest text that reads back the same (-0.3, not -0.29999999999999999)
  if (const auto* f = node.as_floating_point()) return fmt::format("{}", f->get());
  return node.visit([](auto&& n) {
    std::ostringstream os;
    os << n;
    return os.str();
  });
}

KeySpec num(std::string key, double def, std::string unit, std::string doc, double lo, double hi,
            bool lo_open = false, bool hi_open = false) {
  KeySpec s = make_spec(std::move(key), KeyType::Float, def, std::move(unit), std::move(doc));
  s.min = lo;
  s.max = hi;
  s.min_open = lo_open;
  s.max_open = hi_open;
  return s;
}
KeySpec integer(std::string key, std::int64_t def, std::string unit, std::string doc, double lo,
                double hi) {
  KeySpec s = make_spec(std::move(key), KeyType::Integer, def, std::move(unit), std::move(doc));
  s.min = lo;
  s.max = hi;
  return s;
}
KeySpec boolean(std::string key, bool def, std::string doc) {
  return make_spec(std::move(key), KeyType::Boolean, def, "-", std::move(doc));
}
KeySpec choice(std::string key, std::string def, std::vector<std::string> choices,
               std::string doc) {
  KeySpec s = make_spec(std::move(key), KeyType::String, std::move(def), "-", std::move(doc));
  s.choices = std::move(choices);
  return s;
}
KeySpec text(std::string key, std::string def, std::string doc) {
  return make_spec(std::move(key), KeyType::String, std::move(def), "-", std::move(doc));
}
KeySpec vec(std::string key, Vec3 def, std::string unit, std::string doc) {
  return make_spec(std::move(key), KeyType::Vector, def, std::move(unit), std::move(doc));
}
KeySpec list(std::string key, std::vector<double> def, std::string unit, std::string doc, double lo,
             double hi, bool lo_open = false) {
  KeySpec s = make_spec(std::move(key), KeyType::FloatList, std::move(def), std::move(unit),
                        std::move(doc));
  s.min = lo;
  s.max = hi;
  s.min_open = lo_open;
  return s;
}

std::vector<KeySpec> contact_keys(const std::string& sec, double youngs, double poisson,
                                  bool wall) {
  const std::string partner = wall ? "particle-wall" : "particle-particle";
  std::vector<KeySpec> k;
  k.push_back(choice(sec + ".law", "linear", contact_law_names(),
                     "contact law of " + partner +
                         " contacts: linear = spring-dashpot, f_n = k delta - gamma v_n (thesis "
                         "Eq. 2; k and gamma by `model`); hertz_mindlin = Hertz, f_n = 4/3 E* "
                         "sqrt(R*) delta^3/2 with the damping of a restitution e at every impact "
                         "speed, Mindlin's k_t = 8 G* sqrt(R* delta); E*, G* from Young's modulus "
                         "and the Poisson ratio (contact/hertz_mindlin.hpp)"));
  k.push_back(choice(sec + ".model", "material", {"material", "collision_time", "stiffness"},
                     "how k and gamma of " + partner +
                         " contacts are given (law = linear): material = (Y, nu, e, v) by thesis "
                         "Eq. 10; collision_time = (t_c, e); stiffness = (k, gamma)"));
  if (wall) {
    k.push_back(num(sec + ".youngs_modulus", youngs, "Pa",
                    "Young's modulus of the walls (wood-like cylinder: 1.2e10)", 0, inf, true));
    k.push_back(num(sec + ".poisson_ratio", poisson, "-", "Poisson ratio of the walls", -1, 0.5,
                    true, true));
  }
  k.push_back(num(sec + ".restitution", 0.9, "-",
                  "restitution coefficient e of a head-on " + partner + " collision", 0, 1, true));
  k.push_back(num(sec + ".characteristic_speed", 1.0, "m/s",
                  "impact speed v of Eq. 10 (t_c ~ v^-1/5); law = hertz_mindlin: the fastest "
                  "expected impact, whose collision time the time step is checked against",
                  0, inf, true));
  k.push_back(num(sec + ".collision_time", 1e-5, "s", "t_c, used when model = collision_time", 0,
                  inf, true));
  k.push_back(num(sec + ".stiffness", 1e6, "N/m", "normal stiffness k, used when model = stiffness",
                  0, inf, true));
  k.push_back(num(sec + ".damping", 0.2, "kg/s",
                  "normal damping gamma, used when model = stiffness", 0, inf));
  k.push_back(num(sec + ".friction_static", 0.3, "-",
                  "static sliding friction mu_s (Coulomb limit of the tangential spring)", 0, 10));
  k.push_back(num(sec + ".friction_dynamic", 0.3, "-",
                  "dynamic sliding friction mu_d, must not exceed friction_static", 0, 10));
  k.push_back(num(sec + ".tangential_stiffness_ratio", 2.0 / 7.0, "-",
                  "k_t / k (law = linear; hertz_mindlin: Mindlin's k_t)", 0, 10));
  k.push_back(num(sec + ".tangential_damping_ratio", 2.0 / 7.0, "-",
                  "gamma_t / gamma (law = linear; hertz_mindlin: gamma_t of k_t and e)", 0, 10));
  k.push_back(num(sec + ".rolling_friction", 0.0, "-",
                  "rolling friction mu_r; 0 switches rolling resistance off", 0, 10));
  k.push_back(num(sec + ".rolling_stiffness_ratio", 2.0 / 7.0, "-",
                  "k_r / k (hertz_mindlin: k the secant stiffness 4/3 E* sqrt(R* delta))", 0, 10));
  k.push_back(num(sec + ".rolling_damping_ratio", 2.0 / 7.0, "-", "gamma_r / gamma", 0, 10));
  return k;
}

std::vector<KeySpec> build_schema() {
  std::vector<KeySpec> s;
  auto add = [&](KeySpec k) { s.push_back(std::move(k)); };
  // --- simulation
  add(num("simulation.time_step", 2.5e-6, "s",
          "time step dt; refused when >= t_c/2, a warning above 0.4 t_c", 0, 1e-2, true));
  add(num("simulation.end_time", 10.0, "s", "simulated time at which the run ends", 0, 1e7, true));
  add(vec("simulation.gravity", {0.0, -9.81, 0.0}, "m/s^2",
          "gravitational acceleration (perpendicular to the drum axis z)"));
  add(num("simulation.max_speed", 100.0, "m/s",
          "a particle faster than this stops the run as a numeric blow-up", 0, inf, true));
  add(integer("simulation.seed", 1, "-",
              "seed of the random numbers used at setup (radii; places of fill, pour and the "
              "rough base). Drum grid: seed 1: the thesis' unperturbed grid; any other seed: "
              "another realisation, every grid place jittered uniformly by up to +-5 % of the gap "
              "between neighbouring beads along x, y and z, and the axially offset particle's "
              "column and axial slot drawn",
              0, 9.0e18));
  // --- output
  add(num("output.interval", 0.01, "s",
          "interval of timeseries.csv rows and analysis frames (thesis: 0.01 s)", 0, inf, true));
  add(num("output.vtu_interval", 0.5, "s", "interval of ParaView snapshots; 0 = none", 0, inf));
  add(boolean("output.contacts", true, "write contact/bridge VTU files with the snapshots"));
  add(choice("output.vtu_compression", "zlib", {"zlib", "none"},
             "VTU snapshots' appended data compressed with zlib (vtkZLibDataCompressor, read by "
             "ParaView), or raw"));
  add(num("output.progress_interval", 5.0, "s",
          "wall-clock seconds between progress lines when not on a terminal", 0, inf, true));
  // --- particles
  add(choice("particles.source", "drum_grid", {"drum_grid", "file", "fill", "none"},
             "drum_grid: square grid inside the drum (thesis 2.5); file: particles.file; fill: "
             "random non-overlapping positions in the [fill] region, clear of the walls (a drum's "
             "lifters too); none: no particles at the "
             "start (a rough base and pouring only)"));
  add(text("particles.file", "",
           "CSV particle list: id,x,y,z,vx,vy,vz,wx,wy,wz,radius[,film_volume] (SI units)"));
  add(choice("particles.radius_distribution", "single", {"single", "normal", "list"},
             "single: all particles.radius; normal: mean radius, std radius_std (cut at 3 "
             "std); list: drawn uniformly from radius_list"));
  add(num("particles.radius", 1.25e-3, "m", "particle radius r_p (mean for 'normal')", 0, 1, true));
  add(num("particles.radius_std", 0.0, "m", "standard deviation of the radius for 'normal'", 0, 1));
  add(list("particles.radius_list", {}, "m", "radii for 'list'", 0, 1, true));
  add(num("particles.density", 2500.0, "kg/m^3", "particle density rho_p", 0, inf, true));
  add(num("particles.youngs_modulus", 6.4e10, "Pa", "Young's modulus Y of the particles", 0, inf,
          true));
  add(num("particles.poisson_ratio", 0.2, "-", "Poisson ratio nu of the particles", -1, 0.5, true,
          true));
  add(num("particles.total_mass", 0.125, "kg",
          "total particle mass m_T; sets the count (6112 for Table 1) when count = 0", 0, inf,
          true));
  add(integer("particles.count", 0, "-", "number of particles; 0 = from total_mass", 0, 5e7));
  // --- fill (particles.source = "fill"; scene/random_placement.hpp)
  add(choice("fill.shape", "box", {"box", "cylinder"},
             "region filled: the box [fill.lower, fill.upper], or the cylinder inscribed in it "
             "along fill.axis"));
  add(vec("fill.lower", {0.0, 0.0, 0.0}, "m", "lower corner of the fill region"));
  add(vec("fill.upper", {0.0, 0.0, 0.0}, "m", "upper corner of the fill region"));
  add(choice("fill.axis", "y", {"x", "y", "z"}, "axis of a cylindrical fill region"));
  add(num("fill.packing_fraction", 0.0, "-",
          "fill the region to this solid fraction; 0 = particles.count or total_mass particles "
          "(random placement jams near 0.38)",
          0, 0.38));
  add(vec("fill.velocity", {0.0, 0.0, 0.0}, "m/s", "initial velocity of the filled particles"));
  // --- outflow (removal through an outlet; engine/model.hpp OutflowModel)
  add(boolean("outflow.enabled", false,
              "particles whose centre is in the box [outflow.lower, outflow.upper] at a list build "
              "leave (written to outflow.csv; their liquid leaves with them and is kept in the "
              "audit)"));
  add(vec("outflow.lower", {0.0, 0.0, 0.0}, "m", "lower corner of the outlet box"));
  add(vec("outflow.upper", {0.0, 0.0, 0.0}, "m", "upper corner of the outlet box"));
  add(boolean("outflow.reinsert", false,
              "put leaving particles back at a random free place in [reinsert_lower, "
              "reinsert_upper] with their liquid (a steady silo) instead of removing them"));
  add(vec("outflow.reinsert_lower", {0.0, 0.0, 0.0}, "m", "lower corner of the reinsertion box"));
  add(vec("outflow.reinsert_upper", {0.0, 0.0, 0.0}, "m", "upper corner of the reinsertion box"));
  add(vec("outflow.reinsert_velocity", {0.0, 0.0, 0.0}, "m/s",
          "velocity of a reinserted particle"));
  // --- pour (insertion during the run; engine/model.hpp PourModel)
  add(boolean("pour.enabled", false,
              "pour particles during the run: pour.count of them at pour.rate from pour.start, at "
              "random free places in the box [pour.lower, pour.upper]"));
  add(vec("pour.lower", {0.0, 0.0, 0.0}, "m", "lower corner of the pouring box"));
  add(vec("pour.upper", {0.0, 0.0, 0.0}, "m", "upper corner of the pouring box"));
  add(num("pour.rate", 1000.0, "1/s", "particles poured per second", 0, 1e9, true));
  add(integer("pour.count", 0, "-", "how many particles to pour in all", 0, 5e7));
  add(num("pour.start", 0.0, "s", "time the pouring starts", 0, inf));
  add(vec("pour.velocity", {0.0, 0.0, 0.0}, "m/s", "velocity of a poured particle"));
  // --- base (a rough base of fixed particles)
  add(boolean("base.enabled", false,
              "a rough base: a random layer of fixed particles with their centres on the plane "
              "y = base.height, over domain.lower to domain.upper in x and z"));
  add(num("base.height", 0.0, "m", "height y of the base particles' centres", -1e6, 1e6));
  add(num("base.radius", 0.0, "m", "radius of the base particles; 0 = particles.radius", 0, 1));
  add(num("base.coverage", 0.45, "-",
          "area fraction of the plane covered by base particles (random placement jams near "
          "0.547)",
          0, 0.54, true));
  // --- contacts
  for (auto& k : contact_keys("particle_particle", 0, 0, false)) add(k);
  for (auto& k : contact_keys("particle_wall", 1.2e10, 0.3, true)) add(k);
  // --- drum
  add(boolean("drum.enabled", true,
              "the rotating drum of thesis 2.4 (cylinder + two end plates, axis z through 0)"));
  add(num("drum.diameter", 0.121, "m", "inner diameter D", 0, inf, true));
  add(num("drum.length", 0.022, "m", "axial length L between the end plates", 0, inf, true));
  add(num("drum.rpm", 25.0, "1/min", "rotation speed Omega", 0, 1000));
  add(num("drum.rotation_start", 0.5, "s", "the drum rests until t_rot while the bed settles", 0,
          inf));
  add(num("drum.grid_spacing", 1.1, "-",
          "spacing of the initial square grid, in particle diameters", 1.0, 10.0, true));
  add(boolean("drum.axial_offset", true,
              "place one particle offset in the axial direction (thesis Figure 5b)"));
  add(num("drum.packing_fraction", 0.58, "-",
          "bulk packing fraction assumed for the expected fill height in `wetdem info`", 0, 0.75,
          true));
  add(boolean("drum.end_plates", true,
              "the two end plates at z = 0 and z = L; false for a drum slice periodic along its "
              "axis (domain.periodic = \"z\", the period [0, L]), free of end-wall effects"));
  add(boolean("drum.cylinder", true,
              "the analytic cylinder wall; false where a [[wall]] stands for it (a mesh with "
              "turns_with_drum = true: the drum as a rotating STL mesh)"));
  add(boolean("drum.cylinder_bridges", true, "capillary bridges form with the cylinder wall"));
  add(boolean("drum.plate_bridges", false,
              "capillary bridges form with the end plates (FEP coated: false)"));
  add(num("drum.bridge_force_factor", 0.25, "-",
          "alpha: wall bridge F_max = alpha F_ref, F_ref by liquid.wall_bridge_reference", 0, 2));
  // --- domain (boundary/periodic.hpp)
  add(choice("domain.periodic", "", {"", "x", "y", "z", "xy", "xz", "yz", "xyz"},
             "axes along which the domain repeats (periodic boundaries): contacts, friction "
             "springs and capillary bridges act across them; \"\" = none"));
  add(vec("domain.lower", {0.0, 0.0, 0.0}, "m",
          "lower corner of the domain; along a periodic axis the period starts here (a drum "
          "slice takes [0, drum.length] along z)"));
  add(vec("domain.upper", {0.0, 0.0, 0.0}, "m",
          "upper corner of the domain; along a periodic axis the period is upper - lower"));
  // --- liquid
  add(boolean("liquid.enabled", true, "liquid films and capillary bridges (thesis 2.2)"));
  add(num("liquid.total_volume", 4e-6, "m^3",
          "total liquid V_liq, shared evenly by every particle without a film of its own, "
          "initial and poured (Table 1: 4 ml)",
          0, inf));
  add(num("liquid.surface_tension", 0.038, "N/m", "surface tension gamma (case 4: 38 mN/m)", 0,
          10));
  add(num("liquid.contact_angle", 61.5, "deg", "contact angle theta (case 4: 61.5)", 0, 90));
  add(choice("liquid.bridge_law", "willett", bridge_law_names(),
             "capillary bridge force against separation (walls: the same law, sphere-plane): "
             "willett = Willett et al. 2000 (thesis Eq. 4-6); rabinovich = Rabinovich et al. 2005 "
             "(Langmuir 21, 10992: fixed volume, separation-dependent immersion); lian_seville = "
             "Lian & Seville 2016 (Adv. Colloid Interface Sci. 227, 53: closed-form fits, small "
             "bridges); rupture at S_c = (1 + theta/2) V_b^1/3 for all (liquid/bridge_laws.hpp)"));
  add(num("liquid.beta", 0.6, "-", "maximum bridge volume V_max = beta r^3 (thesis Eq. 3)", 0, 100,
          true));
  add(num("liquid.max_bridge_volume", 0.0, "m^3", "absolute V_max; 0 = from beta", 0, inf));
  add(choice("liquid.migration_rule", "thesis", migration_rule_names(),
             "where the liquid goes when a bridge forms and when it ruptures: thesis = Hagen 2020 "
             "section 2.2 (formation: both films up to V_max, drawn in proportion; rupture: V_b/2 "
             "to each particle, C_D of it shared evenly over its other bridges up to their V_max, "
             "the rest to its film; liquid/migration_thesis.hpp)"));
  add(num("liquid.distribution_coefficient", 0.5, "-",
          "C_D: share of a ruptured half-bridge that goes to the particle's other bridges", 0, 1));
  add(choice("liquid.wall_bridge_reference", "pair", {"pair", "sphere_plane"},
             "what a wall bridge's alpha scales: pair: a pair bridge's F_c = 2 pi r_p gamma "
             "cos(theta) (alpha <= 2); sphere_plane: the sphere-plane bridge's 2 F_c, as "
             "MercuryDPM's wall law (alpha <= 1; alpha 0.25 there is 0.5 under pair)"));
  add(boolean("liquid.count_empty_contacts", true,
              "thesis' altered rule: empty contacts count as bridges that receive liquid"));
  add(num("liquid.viscosity", 1.0e-3, "Pa s",
          "liquid viscosity mu_l, for the capillary number and the lubrication force", 0, inf));
  add(boolean("liquid.lubrication", false,
              "viscous lubrication force -6 pi mu_l r*^2 v_n / s on bridges (not in the thesis)"));
  // --- run until steady (a layer flow; run/steady.hpp, docs/scenes.md)
  add(boolean("steady.enabled", false,
              "a layer flow (domain.periodic along x: a chute) also ends when steady: when the "
              "depth-averaged velocity of timeseries.csv changed by at most steady.tolerance over "
              "the last steady.window, from steady.min_time on (checked at every output)"));
  add(num("steady.window", 0.5, "s",
          "the change is that of a straight line fitted to the rows of the last ... seconds "
          "(at least two output intervals)",
          0, inf, true));
  add(num("steady.tolerance", 0.01, "-",
          "largest relative change of the depth-averaged velocity over the window that counts "
          "as steady: |slope| window / |mean|",
          0, inf, true));
  add(num("steady.min_time", 0.0, "s", "the run is not steady before this simulated time", 0, inf));
  // --- checkpoints
  add(num("checkpoint.interval", 300.0, "s",
          "wall-clock seconds between checkpoints (one is always written at the end)", 0, inf,
          true));
  add(num("checkpoint.every", 0.0, "s", "also checkpoint every this much simulated time; 0 = off",
          0, inf));
  add(integer("checkpoint.keep", 2, "-", "how many checkpoints to keep", 1, 1000));
  // --- neighbour search
  add(num("neighbor.skin", 0.1, "-",
          "Verlet skin in particle diameters; the list is rebuilt when a particle moved half of it",
          0, 10, true));
  add(integer("neighbor.sort_interval", 20, "-",
              "re-sort particles for memory locality every n list rebuilds; 0 = never", 0, 1e9));
  add(choice("neighbor.sort_order", "cells", {"cells", "morton"},
             "order of the re-sort: cells = by linked cell, rows along the axis with the fewest "
             "cells (neighbours within one plane of cells; faster), morton = along a Morton "
             "space-filling curve"));
  // --- analysis (thesis 2.7; docs/analysis.md)
  add(integer("analysis.repose_bins", 20, "-",
              "angle of repose: horizontal bins over the bed, highest bed particle in each", 3,
              1000));
  add(num("analysis.repose_fit_from", 0.1, "-",
          "angle of repose: the line is fitted through the bins whose centres lie between "
          "repose_fit_from and repose_fit_to of the surface's extent, counted from its upper end",
          0, 1, false, true));
  add(num("analysis.repose_fit_to", 0.6, "-", "angle of repose: end of the fit window (see above)",
          0, 1, true));
  add(num("analysis.repose_max_gap", 4.0, "-",
          "angle of repose: a particle more than this many radii above the next lower one in its "
          "bin is not bed surface (in flight, or stuck to the wall)",
          0, 1000, true));
  add(num("analysis.mean_window", 6.0, "s",
          "mean and std of the angle of repose over the last ... seconds (after the drum starts)",
          0, inf, true));
  add(num("analysis.temperature_radius", 3.0, "-",
          "granular temperature (Eq. 12): neighbours within this many particle radii", 0, 100,
          true));
  add(num("analysis.strain_radius", 3.0, "-",
          "strain rate (Eq. 13): search radius r_s in particle radii", 0, 100, true));
  add(num("analysis.cell_size", 1e-3, "m", "grid spacing of the 2D maps", 0, inf, true));
  add(num("analysis.cg_width", 1.0, "-",
          "coarse-graining: standard deviation w of the Gaussian, in particle radii", 0, 100,
          true));
  add(num("analysis.cg_cutoff", 3.0, "-", "coarse-graining: the Gaussian is cut off at ... w", 1,
          10));
  add(num("analysis.map_window", 0.3, "s", "maps are averaged over the frames of this window", 0,
          inf, true));
  add(num("analysis.map_end", 0.0, "s", "end time of the map window; 0 = the last frame", 0, inf));
  add(num("analysis.map_min_solid_fraction", 0.05, "-",
          "map averages are NaN where the solid fraction is below this (outside the bed)", 0, 1));
  add(integer("analysis.pdf_bins", 50, "-", "bins of the bridge-volume PDF", 1, 100000));
  add(num("analysis.pdf_window", 6.0, "s",
          "the bridge-volume PDF pools the frames of the last ... seconds (after the drum starts)",
          0, inf, true));
  add(integer("analysis.pdf_stride", 10, "-", "... taking every n-th frame of that window", 1,
              1e9));
  add(list("analysis.pdf_times", {}, "s",
           "pool the frames nearest to these times instead; empty = pdf_window and pdf_stride", 0,
           inf));
  add(boolean("analysis.pdf_wall_bridges", false, "pool wall bridges into the PDF too"));
  add(boolean("analysis.save_frames", true,
              "save a frame (positions, velocities, radii, liquid, bridges) to frames.bin at every "
              "output interval, for `wetdem analyze`"));
  add(choice("analysis.frame_precision", "float32", {"float32", "float64"},
             "value type of frames.bin (float32: half the size, ~7 significant digits)"));
  add(choice("analysis.frame_compression", "zstd", {"zstd", "none"},
             "frames.bin compressed with zstd, each frame coded against the frames before it "
             "(lossless: the same values read back), or raw"));
  add(boolean("analysis.vtu_fields", true,
              "add flow_speed, flow_velocity, granular_temperature, strain_rate to the VTU "
              "snapshots"));
  add(boolean(
      "analysis.at_end", true,
      "`wetdem run` runs `wetdem analyze` on its directory at the end (--no-analyze: not)"));
  return s;
}

std::string type_name(KeyType t) {
  switch (t) {
    case KeyType::Float:
      return "a number";
    case KeyType::Integer:
      return "an integer";
    case KeyType::Boolean:
      return "true or false";
    case KeyType::String:
      return "a string";
    case KeyType::Vector:
      return "a list of 3 numbers";
    case KeyType::FloatList:
      return "a list of numbers";
  }
  return "";
}

std::string range_text(const KeySpec& s) {
  if (!s.choices.empty()) {
    std::string out = "one of ";
    for (size_t i = 0; i < s.choices.size(); ++i)
      out += (i ? ", " : "") + std::string("\"") + s.choices[i] + "\"";
    return out;
  }
  if (s.type != KeyType::Float && s.type != KeyType::Integer && s.type != KeyType::FloatList)
    return type_name(s.type);
  std::string lo = std::isinf(s.min) ? "(-inf" : fmt::format("{}{}", s.min_open ? "(" : "[", s.min);
  std::string hi = std::isinf(s.max) ? "inf)" : fmt::format("{}{}", s.max, s.max_open ? ")" : "]");
  return lo + ", " + hi;
}

bool in_range(const KeySpec& s, double v) {
  if (!std::isfinite(v)) return false;
  if (s.min_open ? !(v > s.min) : !(v >= s.min)) return false;
  if (s.max_open ? !(v < s.max) : !(v <= s.max)) return false;
  return true;
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string format_value(const ConfigValue& v) {
  struct V {
    std::string operator()(double d) const {
      std::string s = fmt::format("{}", d);
      if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
      return s;
    }
    std::string operator()(std::int64_t i) const { return fmt::format("{}", i); }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(const std::string& s) const {
      std::ostringstream os;
      os << toml::value<std::string>(s);
      return os.str();
    }
    std::string operator()(const Vec3& a) const {
      return "[" + (*this)(a.x) + ", " + (*this)(a.y) + ", " + (*this)(a.z) + "]";
    }
    std::string operator()(const std::vector<double>& l) const {
      std::string out = "[";
      for (size_t i = 0; i < l.size(); ++i) out += (i ? ", " : "") + (*this)(l[i]);
      return out + "]";
    }
  };
  return std::visit(V{}, v);
}

// toml++ 3.3 reaches __builtin_unreachable (undefined behaviour) when it asks whether a non-ASCII
// character such as U+00B0 or U+0422 is whitespace, which it does outside strings and comments,
// in keys and in multi-line strings (found by fuzz_case_file; fixed upstream in 3.4). Before
// parsing, non-ASCII text is therefore refused outside comments and single-line strings, and
// inside single-line strings written as \u escapes (a literal '...' string becomes the equal
// "..." string), so the parser only ever sees ASCII outside comments. Same values, no UB.
std::string toml_safe_text(const std::string& text, const std::string& origin) {
  bool ascii = true;
  for (const char ch : text) ascii = ascii && static_cast<unsigned char>(ch) < 0x80;
  if (ascii) return text;
  std::size_t line = 1;
  auto refuse = [&](const std::string& why) {
    throw InputError(fmt::format("{}:{}: not a valid case file: {}", origin, line, why));
  };
  // decodes one UTF-8 sequence at i (i advanced past it); refuses invalid ones
  auto code_point = [&](std::size_t& i) {
    const auto b = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
    const unsigned c0 = b(i);
    const std::size_t len = c0 >= 0xF0 ? 4 : c0 >= 0xE0 ? 3 : c0 >= 0xC0 ? 2 : 0;
    if (len == 0 || c0 >= 0xF8 || i + len > text.size()) refuse("it is not valid UTF-8");
    char32_t cp = c0 & (0x7Fu >> len);
    for (std::size_t k = 1; k < len; ++k) {
      if ((b(i + k) & 0xC0) != 0x80) refuse("it is not valid UTF-8");
      cp = (cp << 6) | (b(i + k) & 0x3Fu);
    }
    i += len;
    return cp;
  };
  auto escaped = [&](char32_t cp) {
    return cp > 0xFFFF ? fmt::format("\\U{:08X}", static_cast<std::uint32_t>(cp))
                       : fmt::format("\\u{:04X}", static_cast<std::uint32_t>(cp));
  };
  const char* where_allowed =
      "characters beyond ASCII are allowed only in comments and in single-line strings";
  std::string out;
  out.reserve(text.size() + 64);
  std::size_t i = 0;
  while (i < text.size()) {
    const char ch = text[i];
    if (ch == '\n') ++line;
    if (ch == '#') {  // a comment: verbatim to the end of the line
      const std::size_t e = std::min(text.find('\n', i), text.size());
      out.append(text, i, e - i);
      i = e;
    } else if (ch == '"' || ch == '\'') {
      const std::string quote(3, ch);
      if (text.compare(i, 3, quote) == 0) {  // multi-line string: ASCII only
        const std::size_t e = text.find(quote, i + 3);
        const std::size_t end = e == std::string::npos ? text.size() : e + 3;
        for (std::size_t k = i; k < end; ++k) {
          if (static_cast<unsigned char>(text[k]) >= 0x80) refuse(where_allowed);
          if (text[k] == '\n') ++line;
        }
        out.append(text, i, end - i);
        i = end;
        continue;
      }
      std::string body;
      bool changed = false;
      std::size_t k = i + 1;
      while (k < text.size() && text[k] != ch && text[k] != '\n') {
        const char c = text[k];
        if (static_cast<unsigned char>(c) >= 0x80) {
          body += escaped(code_point(k));
          changed = true;
          continue;
        }
        if (ch == '\'' && (c == '\\' || c == '"')) {
          body += '\\';  // only used if the literal string is rewritten as a basic one
          body += c;
        } else if (ch == '"' && c == '\\' && k + 1 < text.size()) {
          if (static_cast<unsigned char>(text[k + 1]) >= 0x80)
            refuse("a backslash before a non-ASCII character is not an escape sequence");
          body += c;
          body += text[++k];
        } else {
          body += c;
        }
        ++k;
      }
      if (ch == '\'' && !changed) {
        out.append(text, i, k - i);
      } else {
        out += '"';
        out += body;
      }
      if (k < text.size() && text[k] == ch) {
        out += '"';
        if (ch == '\'' && !changed) out.back() = '\'';
        ++k;
      }
      i = k;
    } else {
      if (static_cast<unsigned char>(ch) >= 0x80) refuse(where_allowed);
      out += ch;
      ++i;
    }
  }
  return out;
}

std::string where(const toml::node& node, const std::string& origin) {
  const auto& src = node.source();
  if (src.begin.line == 0) return origin;
  return fmt::format("{}:{}", origin, src.begin.line);
}

double number_of(const toml::node& n, bool& ok) {
  ok = true;
  if (auto f = n.as_floating_point()) return f->get();
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  ok = false;
  return 0.0;
}

}  // namespace

const std::vector<KeySpec>& case_schema() {
  static const std::vector<KeySpec> schema = build_schema();
  return schema;
}

const KeySpec* find_key(const std::string& key) {
  for (const auto& s : case_schema())
    if (s.key == key) return &s;
  return nullptr;
}

std::string nearest_key(const std::string& key) {
  std::string best;
  size_t best_d = SIZE_MAX;
  for (const auto& s : case_schema()) {
    // compare with the whole key and with the part after the section
    size_t d = edit_distance(key, s.key);
    const auto dot = s.key.find('.');
    const auto kdot = key.find('.');
    if (kdot == std::string::npos) d = std::min(d, edit_distance(key, s.key.substr(dot + 1)) + 1);
    if (d < best_d) {
      best_d = d;
      best = s.key;
    }
  }
  return best;
}

Config::Config() {
  for (const auto& s : case_schema()) values_[s.key] = s.default_value;
}

Config Config::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("cannot read the case file '{}'", path));
  std::stringstream ss;
  ss << in.rdbuf();
  Config c = from_string(ss.str(), path);
  c.base_dir_ = std::filesystem::path(path).parent_path().string();
  if (c.base_dir_.empty()) c.base_dir_ = ".";
  return c;
}

Config Config::from_string(const std::string& text, const std::string& origin) {
  Config c;
  toml::table table;
  try {
    table = toml::parse(std::string_view(toml_safe_text(text, origin)), std::string_view(origin));
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: not a valid TOML case file: {}", origin,
                                 e.source().begin.line, e.source().begin.column, e.description()));
  }
  c.merge_toml(&table, origin);
  return c;
}

void Config::set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("--set '{}': expected key=value, e.g. drum.rpm=45", assignment));
  std::string key = assignment.substr(0, eq);
  std::string value = assignment.substr(eq + 1);
  key.erase(std::remove_if(key.begin(), key.end(),
                           [](char ch) { return std::isspace(static_cast<unsigned char>(ch)); }),
            key.end());
  if (key.rfind("wall.", 0) == 0 && std::count(key.begin(), key.end(), '.') == 2) {
    set_wall_key(key, value);  // (its own messages for a wall or key that is not there)
    return;
  }
  if (key.rfind("species.", 0) == 0 && std::count(key.begin(), key.end(), '.') == 2) {
    set_species_key(key, value);  // (likewise for a species)
    return;
  }
  if (!find_key(key))
    throw InputError(
        fmt::format("--set: unknown key '{}'; did you mean '{}'?", key, nearest_key(key)));
  toml::table table;
  bool parsed = false;
  try {
    table = toml::parse(std::string_view(toml_safe_text(key + " = " + value, "--set")),
                        std::string_view("--set"));
    parsed = true;
  } catch (const toml::parse_error&) {
  } catch (const InputError&) {
  }
  if (!parsed) {
    // a bare word: take it as a string, without the blanks around it
    const auto b = value.find_first_not_of(" \t");
    value = b == std::string::npos ? "" : value.substr(b, value.find_last_not_of(" \t") - b + 1);
    try {
      table = toml::parse(
          std::string_view(toml_safe_text(key + " = " + format_value(ConfigValue{value}), "--set")),
          std::string_view("--set"));
    } catch (const toml::parse_error& e) {
      throw InputError(
          fmt::format("--set '{}': cannot read the value: {}", assignment, e.description()));
    }
  }
  merge_toml(&table, "--set " + key);
}

namespace {

// One key of a [[wall]] table (or of --set wall.NAME.KEY) into the wall.
void apply_wall_key(WallSpec& w, const std::string& k, const toml::node& wv,
                    const std::string& loc) {
  auto get_num = [&](double lo, double hi) {
    bool ok;
    const double v = number_of(wv, ok);
    if (!ok || !std::isfinite(v) || v < lo || v > hi)
      throw InputError(fmt::format("{}: wall.{} must be a number in [{}, {}], got {}", loc, k, lo,
                                   hi, show(wv)));
    return v;
  };
  auto get_vec = [&]() {
    const auto* a = wv.as_array();
    Vec3 out;
    bool ok = a && a->size() == 3;
    double c[3] = {0, 0, 0};
    for (size_t i = 0; ok && i < 3; ++i) {
      c[i] = number_of(*a->get(i), ok);
      ok = ok && std::isfinite(c[i]);
    }
    if (!ok)
      throw InputError(fmt::format("{}: wall.{} must be a list of 3 finite numbers", loc, k));
    out = {c[0], c[1], c[2]};
    return out;
  };
  if (k == "name") {
    if (!wv.is_string()) throw InputError(fmt::format("{}: wall.name must be a string", loc));
    w.name = *wv.value<std::string>();
    // (a name is a key in --set wall.NAME.KEY and a column value of walls.csv)
    const bool plain = !w.name.empty() && std::all_of(w.name.begin(), w.name.end(), [](char ch) {
      return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-';
    });
    if (!plain)
      throw InputError(fmt::format(
          "{}: wall.name = \"{}\" is not allowed (allowed: letters, digits, '_' and '-')", loc,
          w.name));
  } else if (k == "type") {
    auto t = wv.value<std::string>();
    if (!t || (*t != "plane" && *t != "cylinder" && *t != "orifice" && *t != "cone" &&
               *t != "box" && *t != "mesh"))
      throw InputError(
          fmt::format("{}: wall.type = {} is not allowed (allowed: \"plane\", \"cylinder\", "
                      "\"orifice\", \"cone\", \"box\" or \"mesh\")",
                      loc, show(wv)));
    w.type = *t;
  } else if (k == "point") {
    w.point = get_vec();
    w.point_given = true;
  } else if (k == "file") {
    const auto f = wv.value<std::string>();
    if (!f || f->empty())
      throw InputError(fmt::format(
          "{}: wall.file = {} is not allowed (allowed: the path of an STL file in quotes, "
          "relative to the case file's directory)",
          loc, show(wv)));
    w.file = *f;
  } else if (k == "scale") {
    bool ok;
    const double v = number_of(wv, ok);
    if (!ok || !std::isfinite(v) || !(v > 0.0) || v > 1e6)
      throw InputError(fmt::format(
          "{}: wall.scale = {} is not allowed (allowed: (0, 1e6] m per file unit; 0.001 for a "
          "file in millimetres)",
          loc, show(wv)));
    w.scale = v;
  } else if (k == "translate") {
    w.translate = get_vec();
  } else if (k == "rotation_axis") {
    w.rotation_axis = get_vec();
  } else if (k == "rotation_angle") {
    w.rotation_angle = get_num(-360, 360);
  } else if (k == "smooth_angle") {
    w.smooth_angle = get_num(0, 89);
  } else if (k == "closed") {
    if (!wv.is_boolean())
      throw InputError(fmt::format("{}: wall.closed must be true or false", loc));
    w.closed = *wv.value<bool>();
  } else if (k == "normal" || k == "axis") {
    w.normal = get_vec();
  } else if (k == "radius") {
    w.radius = get_num(0, 1e6);
  } else if (k == "velocity") {
    w.velocity = get_vec();
  } else if (k == "angular_velocity") {
    w.angular_velocity = get_vec();
  } else if (k == "bridges") {
    if (!wv.is_boolean())
      throw InputError(fmt::format("{}: wall.bridges must be true or false", loc));
    w.bridges = *wv.value<bool>();
  } else if (k == "bridge_force_factor") {
    w.bridge_force_factor = get_num(0, 2);
  } else if (k == "angle") {
    w.angle = get_num(0, 90);
  } else if (k == "size") {
    w.size = get_vec();
  } else if (k == "motion_velocity") {
    w.motion_velocity = get_vec();
  } else if (k == "motion_amplitude") {
    w.motion_amplitude = get_vec();
  } else if (k == "motion_frequency") {
    w.motion_frequency = get_num(0, 1e6);
  } else if (k == "motion_start") {
    w.motion_start = get_num(0, 1e9);
  } else if (k == "motion_end") {
    w.motion_end = get_num(0, 1e9);
  } else if (k == "motion_table") {
    const auto f = wv.value<std::string>();
    if (!f || f->empty())
      throw InputError(fmt::format(
          "{}: wall.motion_table = {} is not allowed (allowed: the path of a CSV file in quotes, "
          "relative to the case file's directory)",
          loc, show(wv)));
    w.motion_table = *f;
  } else if (k == "motion_axis") {
    w.motion_axis = get_vec();
  } else if (k == "motion_angular_velocity") {
    w.motion_angular_velocity = get_num(-1e6, 1e6);
  } else if (k == "motion_angle_amplitude") {
    w.motion_angle_amplitude = get_num(-360, 360);
  } else if (k == "servo_force") {
    w.servo_force = get_num(0, 1e9);
  } else if (k == "servo_axis") {
    w.servo_axis = get_vec();
  } else if (k == "servo_max_speed") {
    w.servo_max_speed = get_num(0, 1e3);
  } else if (k == "servo_gain") {
    w.servo_gain = get_num(0, 1e9);
  } else if (k == "turns_with_drum") {
    if (!wv.is_boolean())
      throw InputError(fmt::format("{}: wall.turns_with_drum must be true or false", loc));
    w.turns_with_drum = *wv.value<bool>();
  } else {
    throw InputError(fmt::format(
        "{}: unknown wall key '{}'; allowed: name, type, point, normal (or axis), radius, "
        "angle, size, velocity, angular_velocity, bridges, bridge_force_factor, motion_velocity, "
        "motion_amplitude, motion_frequency, motion_start, motion_end; a mesh's file, scale, "
        "translate, rotation_axis, rotation_angle, closed, smooth_angle, motion_axis, "
        "motion_angular_velocity, motion_angle_amplitude, motion_table, turns_with_drum, "
        "servo_force, servo_axis, servo_max_speed, servo_gain",
        loc, k));
  }
}

// The checks of a whole wall, once its keys are read.
void check_wall(const WallSpec& w, const std::string& origin) {
  if (w.motion_end <= w.motion_start)
    throw InputError(fmt::format(
        "{}: wall '{}' has motion_end = {} s, not after motion_start = {} s (allowed: a later "
        "time, or no motion_end: it moves on)",
        origin, w.name, w.motion_end, w.motion_start));
  const bool turns = w.motion_angular_velocity != 0.0 ||
                     (w.motion_angle_amplitude != 0.0 && w.motion_frequency > 0.0);
  if (turns && w.type != "mesh")
    throw InputError(fmt::format(
        "{}: wall '{}' is a {}: only a mesh's geometry turns (motion_angular_velocity, "
        "motion_angle_amplitude); an analytic wall's surface may turn (angular_velocity), exact "
        "for a cylinder, cone or orifice about its own axis, or describe it as a mesh",
        origin, w.name, w.type));
  if (turns && norm(w.motion_axis) == 0.0)
    throw InputError(fmt::format("{}: wall '{}' has a zero motion_axis", origin, w.name));
  if (turns && norm2(w.angular_velocity) > 0.0)
    throw InputError(fmt::format(
        "{}: wall '{}' turns (motion_angular_velocity, motion_angle_amplitude) and has an "
        "angular_velocity: a turning mesh's surface moves with its turn; leave angular_velocity "
        "out",
        origin, w.name));
  if (w.turns_with_drum && !w.motion_table.empty())
    throw InputError(fmt::format(
        "{}: wall '{}' turns with the drum and has a motion_table; allowed: one of them", origin,
        w.name));
  if (w.turns_with_drum && (turns || norm2(w.angular_velocity) > 0.0))
    throw InputError(fmt::format(
        "{}: wall '{}' turns with the drum and has its own turn (motion_angular_velocity, "
        "motion_angle_amplitude or angular_velocity); allowed: one of them",
        origin, w.name));
  if (w.servo_force > 0.0) {
    if (!(w.servo_max_speed > 0.0))
      throw InputError(fmt::format(
          "{}: wall '{}' has servo_force = {} N and servo_max_speed = {} m/s; allowed: "
          "servo_max_speed in (0, 1e3] m/s (the servo's top speed, which sets the list's build "
          "interval)",
          origin, w.name, w.servo_force, w.servo_max_speed));
    if (norm(w.servo_axis) == 0.0)
      throw InputError(fmt::format("{}: wall '{}' has a zero servo_axis", origin, w.name));
    const bool moves = norm2(w.motion_velocity) > 0.0 ||
                       (norm2(w.motion_amplitude) > 0.0 && w.motion_frequency > 0.0) ||
                       !w.motion_table.empty();
    if (moves || turns || w.turns_with_drum)
      throw InputError(fmt::format(
          "{}: wall '{}' is a servo wall (servo_force) and has a prescribed motion (motion_* or "
          "turns_with_drum); allowed: one of them",
          origin, w.name));
  }
  if (w.turns_with_drum && w.point_given && w.type == "mesh")
    throw InputError(fmt::format(
        "{}: wall '{}' turns with the drum, about the drum's axis (z through the origin): leave "
        "its point out",
        origin, w.name));
  if (norm(w.normal) == 0.0)
    throw InputError(fmt::format("{}: wall '{}' has a zero normal/axis", origin, w.name));
  if (w.type == "cylinder" && !(w.radius > 0.0))
    throw InputError(fmt::format("{}: cylinder wall '{}' needs radius > 0", origin, w.name));
  if (w.type == "cone" && !(w.angle > 0.0 && w.angle < 90.0))
    throw InputError(
        fmt::format("{}: cone wall '{}' needs angle in (0, 90) deg (the half-opening), got {}",
                    origin, w.name, w.angle));
  if (w.type == "box" && !(w.size.x > 0.0 && w.size.y > 0.0 && w.size.z > 0.0))
    throw InputError(fmt::format(
        "{}: box wall '{}' needs size = [lx, ly, lz] with every edge > 0 m, got [{}, {}, {}]",
        origin, w.name, w.size.x, w.size.y, w.size.z));
  if (w.type == "orifice" && !(w.radius > 0.0))
    throw InputError(
        fmt::format("{}: orifice wall '{}' needs radius > 0 (the hole's radius)", origin, w.name));
  if (w.type == "mesh" && w.file.empty())
    throw InputError(fmt::format(
        "{}: mesh wall '{}' needs file = \"part.stl\" (an STL file, ASCII or binary, relative "
        "to the case file's directory)",
        origin, w.name));
  if (w.type != "mesh" && !w.file.empty())
    throw InputError(fmt::format(
        "{}: wall '{}' has file = \"{}\" but type = \"{}\"; a file is read only by type = "
        "\"mesh\"",
        origin, w.name, w.file, w.type));
  if (w.type != "mesh" && w.smooth_angle > 0.0)
    throw InputError(fmt::format(
        "{}: wall '{}' has smooth_angle = {} but type = \"{}\"; it applies to the faces of a "
        "type = \"mesh\" wall only",
        origin, w.name, w.smooth_angle, w.type));
  if (w.type == "mesh" && norm(w.rotation_axis) == 0.0)
    throw InputError(fmt::format(
        "{}: mesh wall '{}' has rotation_axis = [0, 0, 0] (allowed: any direction of length > 0)",
        origin, w.name));
}

}  // namespace

const std::vector<std::pair<std::string, std::string>>& species_keys() {
  static const std::vector<std::pair<std::string, std::string>> keys = {
      {"density", "particles.density"},
      {"youngs_modulus", "particles.youngs_modulus"},
      {"poisson_ratio", "particles.poisson_ratio"},
      {"radius", "particles.radius"},
      {"radius_std", "particles.radius_std"},
      {"fraction", ""},
      {"restitution", "particle_particle.restitution"},
      {"friction_static", "particle_particle.friction_static"},
      {"friction_dynamic", "particle_particle.friction_dynamic"},
      {"rolling_friction", "particle_particle.rolling_friction"},
      {"contact_angle", "liquid.contact_angle"}};
  return keys;
}

namespace {
// One [[species]] table, checked: its name (letters, digits, '_', '-', unique), each key known
// and in the range of the case key it stands for (fraction: (0, 1]).
SpeciesSpec read_species(const toml::table& t, const std::vector<SpeciesSpec>& before,
                         const std::string& origin) {
  SpeciesSpec sp;
  sp.name = fmt::format("species{}", before.size());
  for (const auto& [k_entry, v_entry] : t) {
    const std::string k(k_entry.str());
    const toml::node& v = v_entry;
    const std::string loc = where(v, origin);
    if (k == "name") {
      const auto name = v.value<std::string>();
      const bool plain =
          name && !name->empty() && std::all_of(name->begin(), name->end(), [](char ch) {
            return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-';
          });
      if (!plain)
        throw InputError(fmt::format(
            "{}: species.name = {} is not allowed (allowed: a string of letters, digits, '_' and "
            "'-')",
            loc, show(v)));
      sp.name = *name;
      continue;
    }
    const auto& keys = species_keys();
    const auto it =
        std::find_if(keys.begin(), keys.end(), [&](const auto& e) { return e.first == k; });
    if (it == keys.end()) {
      std::string allowed = "name";
      for (const auto& e : keys) allowed += ", " + e.first;
      throw InputError(
          fmt::format("{}: unknown key '{}' in [[species]] (allowed: {})", loc, k, allowed));
    }
    bool ok;
    const double x = number_of(v, ok);
    if (it->second.empty()) {  // fraction
      if (!ok || !(x > 0.0 && x <= 1.0))
        throw InputError(fmt::format(
            "{}: species.fraction = {} is not allowed (allowed: (0, 1], the share of the "
            "particles a scene creates)",
            loc, show(v)));
    } else {
      const KeySpec* spec = find_key(it->second);
      if (!ok || !std::isfinite(x) || !in_range(*spec, x))
        throw InputError(fmt::format("{}: species.{} = {} is not allowed (allowed: {}{}{}, as {})",
                                     loc, k, show(v), range_text(*spec),
                                     spec->unit == "-" ? "" : " ",
                                     spec->unit == "-" ? "" : spec->unit, it->second));
    }
    sp.values[k] = x;
  }
  for (const auto& other : before)
    if (other.name == sp.name)
      throw InputError(fmt::format("{}: two [[species]] are named '{}' (each needs its own name)",
                                   origin, sp.name));
  return sp;
}
}  // namespace

namespace {
// One [[species_pair]] table, checked: two species names, each number in the range of the case
// key it stands for (the names are checked against the [[species]] at setup).
SpeciesPairSpec read_species_pair(const toml::table& t, const std::string& origin) {
  SpeciesPairSpec sp;
  sp.origin = origin;
  bool named = false;
  for (const auto& [k_entry, v_entry] : t) {
    const std::string k(k_entry.str());
    const toml::node& v = v_entry;
    const std::string loc = where(v, origin);
    if (k == "species") {
      const auto* a = v.as_array();
      if (!a || a->size() != 2 || !a->get(0)->is_string() || !a->get(1)->is_string())
        throw InputError(fmt::format(
            "{}: species_pair.species = {} is not allowed (allowed: the names of two [[species]], "
            "e.g. [\"glass\", \"steel\"])",
            loc, show(v)));
      sp.a = *a->get(0)->value<std::string>();
      sp.b = *a->get(1)->value<std::string>();
      sp.origin = loc;
      named = true;
      continue;
    }
    static const std::vector<std::pair<std::string, std::string>> keys = {
        {"restitution", "particle_particle.restitution"},
        {"friction_static", "particle_particle.friction_static"},
        {"friction_dynamic", "particle_particle.friction_dynamic"},
        {"rolling_friction", "particle_particle.rolling_friction"},
        {"contact_angle", "liquid.contact_angle"}};
    const auto it =
        std::find_if(keys.begin(), keys.end(), [&](const auto& e) { return e.first == k; });
    if (it == keys.end())
      throw InputError(
          fmt::format("{}: unknown key '{}' in [[species_pair]] (allowed: species, restitution, "
                      "friction_static, friction_dynamic, rolling_friction, contact_angle)",
                      loc, k));
    bool ok;
    const double x = number_of(v, ok);
    const KeySpec* spec = find_key(it->second);
    if (!ok || !std::isfinite(x) || !in_range(*spec, x))
      throw InputError(
          fmt::format("{}: species_pair.{} = {} is not allowed (allowed: {}{}{}, as {})", loc, k,
                      show(v), range_text(*spec), spec->unit == "-" ? "" : " ",
                      spec->unit == "-" ? "" : spec->unit, it->second));
    sp.values[k] = x;
  }
  if (!named)
    throw InputError(fmt::format(
        "{}: a [[species_pair]] needs species = [\"a\", \"b\"], the names of its two species",
        origin));
  return sp;
}
}  // namespace

bool is_wall_key(const std::string& key) {
  if (key.rfind("wall.", 0) != 0 || std::count(key.begin(), key.end(), '.') != 2) return false;
  const std::string k = key.substr(key.rfind('.') + 1);
  for (const char* allowed : {"point",
                              "normal",
                              "axis",
                              "radius",
                              "angle",
                              "size",
                              "velocity",
                              "angular_velocity",
                              "bridges",
                              "bridge_force_factor",
                              "file",
                              "scale",
                              "translate",
                              "rotation_axis",
                              "rotation_angle",
                              "closed",
                              "smooth_angle",
                              "motion_velocity",
                              "motion_amplitude",
                              "motion_frequency",
                              "motion_start",
                              "motion_end",
                              "motion_axis",
                              "motion_angular_velocity",
                              "motion_angle_amplitude",
                              "motion_table",
                              "turns_with_drum",
                              "servo_force",
                              "servo_axis",
                              "servo_max_speed",
                              "servo_gain"})
    if (k == allowed) return key.rfind('.') > 5;
  return false;
}

bool is_species_key(const std::string& key) {
  if (key.rfind("species.", 0) != 0 || std::count(key.begin(), key.end(), '.') != 2) return false;
  const std::string k = key.substr(key.rfind('.') + 1);
  for (const auto& [name, unused] : species_keys())
    if (k == name) return key.rfind('.') > 8;
  return false;
}

// --set species.NAME.KEY=VALUE: one key of the [[species]] named NAME (a study axis may vary a
// species' contact angle or radius by its name), checked as in the case file.
void Config::set_species_key(const std::string& key, const std::string& value) {
  const auto dot = key.find('.', 8);
  const std::string name = key.substr(8, dot - 8), k = key.substr(dot + 1);
  auto it = std::find_if(species_.begin(), species_.end(),
                         [&](const SpeciesSpec& s) { return s.name == name; });
  if (it == species_.end()) {
    std::string names;
    for (const auto& s : species_) names += (names.empty() ? "'" : ", '") + s.name + "'";
    throw InputError(fmt::format("--set {}: the case has no species named '{}' (its species: {})",
                                 key, name, names.empty() ? "none" : names));
  }
  if (k == "name")
    throw InputError(fmt::format("--set {}: a species' name cannot be changed by --set", key));
  toml::table table;
  try {
    table = toml::parse(std::string_view(toml_safe_text(k + " = " + value, "--set")),
                        std::string_view("--set"));
  } catch (const toml::parse_error& e) {
    throw InputError(
        fmt::format("--set '{}={}': cannot read the value: {}", key, value, e.description()));
  }
  // (the one key read and checked as a [[species]] table's, then put in place)
  const SpeciesSpec one = read_species(table, {}, "--set " + key);
  for (const auto& [kk, v] : one.values) it->values[kk] = v;
}

// --set wall.NAME.KEY=VALUE: one key of the wall named NAME (a study axis or Case.set may vary
// an orifice's radius or a wall's friction factor by the wall's name).
void Config::set_wall_key(const std::string& key, const std::string& value) {
  const auto dot = key.find('.', 5);
  const std::string name = key.substr(5, dot - 5), k = key.substr(dot + 1);
  auto it =
      std::find_if(walls_.begin(), walls_.end(), [&](const WallSpec& w) { return w.name == name; });
  if (it == walls_.end()) {
    std::string names;
    for (const auto& w : walls_) names += (names.empty() ? "'" : ", '") + w.name + "'";
    throw InputError(fmt::format("--set {}: the case has no wall named '{}' (its walls: {})", key,
                                 name, names.empty() ? "none" : names));
  }
  if (k == "name" || k == "type")
    throw InputError(fmt::format(
        "--set {}: a wall's {} cannot be changed by --set (allowed: point, normal, radius, angle, "
        "size, velocity, angular_velocity, bridges, bridge_force_factor, motion_*, file, scale, "
        "translate, rotation_axis, rotation_angle, closed, smooth_angle, turns_with_drum, servo_*)",
        key, k));
  toml::table table;
  try {
    table = toml::parse(std::string_view(toml_safe_text("v = " + value, "--set")),
                        std::string_view("--set"));
  } catch (const toml::parse_error& e) {
    throw InputError(
        fmt::format("--set '{}={}': cannot read the value: {}", key, value, e.description()));
  }
  WallSpec w = *it;
  apply_wall_key(w, k, *table.get("v"), "--set " + key);
  check_wall(w, "--set " + key);
  *it = w;
}

void Config::merge_toml(const void* table_ptr, const std::string& origin) {
  const auto& root = *static_cast<const toml::table*>(table_ptr);
  for (const auto& [sec_key, sec_node] : root) {
    const std::string sec(sec_key.str());
    if (sec == "wall") {
      const auto* arr = sec_node.as_array();
      if (!arr)
        throw InputError(fmt::format("{}: 'wall' must be an array of tables ([[wall]])",
                                     where(sec_node, origin)));
      for (const auto& wnode : *arr) {
        const auto* wt = wnode.as_table();
        if (!wt) throw InputError(fmt::format("{}: each [[wall]] must be a table", origin));
        WallSpec w;
        w.name = fmt::format("wall{}", walls_.size());
        for (const auto& [wk, wv_entry] : *wt) {
          const toml::node& wv = wv_entry;  // clang < 16 cannot capture a structured binding
          apply_wall_key(w, std::string(wk.str()), wv, where(wv, origin));
        }
        check_wall(w, origin);
        walls_.push_back(w);
      }
      continue;
    }
    if (sec == "species_pair") {
      const auto* arr = sec_node.as_array();
      if (!arr)
        throw InputError(
            fmt::format("{}: 'species_pair' must be an array of tables ([[species_pair]])",
                        where(sec_node, origin)));
      for (const auto& snode : *arr) {
        const auto* st = snode.as_table();
        if (!st) throw InputError(fmt::format("{}: each [[species_pair]] must be a table", origin));
        species_pairs_.push_back(read_species_pair(*st, origin));
      }
      continue;
    }
    if (sec == "species") {
      const auto* arr = sec_node.as_array();
      if (!arr)
        throw InputError(fmt::format("{}: 'species' must be an array of tables ([[species]])",
                                     where(sec_node, origin)));
      for (const auto& snode : *arr) {
        const auto* st = snode.as_table();
        if (!st) throw InputError(fmt::format("{}: each [[species]] must be a table", origin));
        species_.push_back(read_species(*st, species_, origin));
        if (species_.size() > 255)
          throw InputError(
              fmt::format("{}: more than 255 [[species]] (allowed: 1 to 255)", origin));
      }
      continue;
    }
    const auto* sec_table = sec_node.as_table();
    if (!sec_table) {
      throw InputError(fmt::format("{}: '{}' is not a section; did you mean '{}'?",
                                   where(sec_node, origin), sec, nearest_key(sec)));
    }
    for (const auto& [k, node] : *sec_table) {
      const std::string key = sec + "." + std::string(k.str());
      const KeySpec* spec = find_key(key);
      if (!spec)
        throw InputError(fmt::format("{}: unknown key '{}'; did you mean '{}'?",
                                     where(node, origin), key, nearest_key(key)));
      assign(*spec, &node, origin);
    }
  }
}

void Config::assign(const KeySpec& spec, const void* node_ptr, const std::string& origin) {
  const auto& node = *static_cast<const toml::node*>(node_ptr);
  const std::string loc = where(node, origin);
  const std::string shown_text = show(node);
  auto fail = [&](const std::string& why) {
    throw InputError(fmt::format("{}: {} = {} is not allowed: {} (allowed: {}{}{})", loc, spec.key,
                                 shown_text, why, range_text(spec), spec.unit == "-" ? "" : " ",
                                 spec.unit == "-" ? "" : spec.unit));
  };
  switch (spec.type) {
    case KeyType::Float: {
      bool ok;
      const double v = number_of(node, ok);
      if (!ok) fail("expected a number");
      if (!in_range(spec, v)) fail("out of range");
      values_[spec.key] = v;
      break;
    }
    case KeyType::Integer: {
      const auto* i = node.as_integer();
      if (!i) fail("expected an integer");
      if (!in_range(spec, static_cast<double>(i->get()))) fail("out of range");
      values_[spec.key] = i->get();
      break;
    }
    case KeyType::Boolean: {
      const auto* b = node.as_boolean();
      if (!b) fail("expected true or false");
      values_[spec.key] = b->get();
      break;
    }
    case KeyType::String: {
      const auto* s = node.as_string();
      if (!s) fail("expected a string in quotes");
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), s->get()) == spec.choices.end())
        fail("not a known choice");
      values_[spec.key] = s->get();
      break;
    }
    case KeyType::Vector: {
      const auto* a = node.as_array();
      if (!a || a->size() != 3) fail("expected a list of 3 numbers");
      Vec3 v;
      double c[3];
      for (size_t i = 0; i < 3; ++i) {
        bool ok;
        c[i] = number_of(*a->get(i), ok);
        if (!ok || !std::isfinite(c[i])) fail("expected a list of 3 finite numbers");
      }
      v = {c[0], c[1], c[2]};
      values_[spec.key] = v;
      break;
    }
    case KeyType::FloatList: {
      const auto* a = node.as_array();
      if (!a) fail("expected a list of numbers");
      std::vector<double> l;
      for (const auto& e : *a) {
        bool ok;
        const double v = number_of(e, ok);
        if (!ok) fail("expected a list of numbers");
        if (!in_range(spec, v)) fail(fmt::format("entry {} out of range", v));
        l.push_back(v);
      }
      values_[spec.key] = l;
      break;
    }
  }
  user_set_[spec.key] = true;
}

namespace {
template <class T>
const T& typed(const std::map<std::string, ConfigValue>& values, const std::string& key) {
  const auto it = values.find(key);
  if (it == values.end()) throw std::logic_error("wetdem: no case key " + key);
  const T* v = std::get_if<T>(&it->second);
  if (!v) throw std::logic_error("wetdem: case key " + key + " read with the wrong type");
  return *v;
}
}  // namespace

double Config::get_float(const std::string& key) const {
  return typed<double>(values_, key);
}
std::int64_t Config::get_int(const std::string& key) const {
  return typed<std::int64_t>(values_, key);
}
bool Config::get_bool(const std::string& key) const {
  return typed<bool>(values_, key);
}
const std::string& Config::get_string(const std::string& key) const {
  return typed<std::string>(values_, key);
}
Vec3 Config::get_vec3(const std::string& key) const {
  return typed<Vec3>(values_, key);
}
const std::vector<double>& Config::get_list(const std::string& key) const {
  return typed<std::vector<double>>(values_, key);
}
bool Config::is_set(const std::string& key) const {
  return user_set_.count(key) > 0;
}

void Config::write(std::ostream& os, bool with_comments) const {
  if (with_comments) {
    os << "# wetdem case file. Every key is shown with its default; delete what you do not\n"
          "# change. Units are SI unless stated; angles in degrees.\n"
          "# Generic scenes: set drum.enabled = false, particles.source = \"file\" and add\n"
          "# planar or cylindrical walls as [[wall]] tables, e.g.\n"
          "#   [[wall]]\n"
          "#   name = \"floor\"\n"
          "#   type = \"plane\"            # or \"cylinder\" (particles inside, axis = normal)\n"
          "#   point = [0.0, 0.0, 0.0]    # m\n"
          "#   normal = [0.0, 1.0, 0.0]   # into the domain\n"
          "#   velocity = [0.0, 0.0, 0.0] # surface velocity, m/s\n"
          "#   angular_velocity = [0.0, 0.0, 0.0]  # surface rotation about point, rad/s\n"
          "#   bridges = false            # capillary bridges with this wall\n"
          "#   bridge_force_factor = 0.25 # alpha\n";
  }
  std::string section;
  for (const auto& spec : case_schema()) {
    const auto dot = spec.key.find('.');
    const std::string sec = spec.key.substr(0, dot);
    if (sec != section) {
      os << (section.empty() ? "" : "\n") << "[" << sec << "]\n";
      section = sec;
    }
    if (with_comments) {
      os << "# " << spec.doc << "\n#   unit: " << spec.unit << "; allowed: " << range_text(spec)
         << "\n";
    }
    os << spec.key.substr(dot + 1) << " = " << format_value(values_.at(spec.key)) << "\n";
  }
  for (const auto& w : walls_) {
    os << "\n[[wall]]\nname = " << format_value(ConfigValue{w.name})
       << "\ntype = " << format_value(ConfigValue{w.type});
    // (a mesh's point, the centre of its surface rotation, defaults to translate: written only
    // where given, so that a case read back means the same)
    if (w.type != "mesh" || w.point_given) os << "\npoint = " << format_value(ConfigValue{w.point});
    if (w.type != "mesh")
      os << "\nnormal = " << format_value(ConfigValue{w.normal})
         << "\nradius = " << format_value(ConfigValue{w.radius});
    if (w.type == "cone") os << "\nangle = " << format_value(ConfigValue{w.angle});
    if (w.type == "box") os << "\nsize = " << format_value(ConfigValue{w.size});
    if (w.type == "mesh") {
      os << "\nfile = " << format_value(ConfigValue{w.file})
         << "\nscale = " << format_value(ConfigValue{w.scale})
         << "\ntranslate = " << format_value(ConfigValue{w.translate})
         << "\nrotation_axis = " << format_value(ConfigValue{w.rotation_axis})
         << "\nrotation_angle = " << format_value(ConfigValue{w.rotation_angle})
         << "\nclosed = " << (w.closed ? "true" : "false");
      if (w.smooth_angle > 0.0)
        os << "\nsmooth_angle = " << format_value(ConfigValue{w.smooth_angle});
    }
    const bool moves = norm2(w.motion_velocity) > 0.0 || norm2(w.motion_amplitude) > 0.0 ||
                       w.motion_frequency > 0.0 || w.motion_start > 0.0 ||
                       std::isfinite(w.motion_end) || w.motion_angular_velocity != 0.0 ||
                       w.motion_angle_amplitude != 0.0 || !w.motion_table.empty();
    if (moves) {
      if (!w.motion_table.empty())
        os << "\nmotion_table = " << format_value(ConfigValue{w.motion_table});
      os << "\nmotion_velocity = " << format_value(ConfigValue{w.motion_velocity})
         << "\nmotion_amplitude = " << format_value(ConfigValue{w.motion_amplitude})
         << "\nmotion_frequency = " << format_value(ConfigValue{w.motion_frequency})
         << "\nmotion_start = " << format_value(ConfigValue{w.motion_start});
      if (w.type == "mesh")
        os << "\nmotion_axis = " << format_value(ConfigValue{w.motion_axis})
           << "\nmotion_angular_velocity = " << format_value(ConfigValue{w.motion_angular_velocity})
           << "\nmotion_angle_amplitude = " << format_value(ConfigValue{w.motion_angle_amplitude});
      if (std::isfinite(w.motion_end))
        os << "\nmotion_end = " << format_value(ConfigValue{w.motion_end});
    }
    if (w.servo_force > 0.0)
      os << "\nservo_force = " << format_value(ConfigValue{w.servo_force})
         << "\nservo_axis = " << format_value(ConfigValue{w.servo_axis})
         << "\nservo_max_speed = " << format_value(ConfigValue{w.servo_max_speed})
         << "\nservo_gain = " << format_value(ConfigValue{w.servo_gain});
    os << "\nvelocity = " << format_value(ConfigValue{w.velocity})
       << "\nangular_velocity = " << format_value(ConfigValue{w.angular_velocity})
       << "\nturns_with_drum = " << (w.turns_with_drum ? "true" : "false")
       << "\nbridges = " << (w.bridges ? "true" : "false")
       << "\nbridge_force_factor = " << format_value(ConfigValue{w.bridge_force_factor}) << "\n";
  }
  for (const auto& sp : species_pairs_) {
    os << "\n[[species_pair]]\nspecies = [" << format_value(ConfigValue{sp.a}) << ", "
       << format_value(ConfigValue{sp.b}) << "]\n";
    for (const auto& [k, v] : sp.values) os << k << " = " << format_value(ConfigValue{v}) << "\n";
  }
  for (const auto& sp : species_) {
    os << "\n[[species]]\nname = " << format_value(ConfigValue{sp.name}) << "\n";
    for (const auto& [k, unused] : species_keys()) {
      (void)unused;
      const auto it = sp.values.find(k);
      if (it != sp.values.end()) os << k << " = " << format_value(ConfigValue{it->second}) << "\n";
    }
  }
}

std::string Config::to_string(bool with_comments) const {
  std::ostringstream os;
  write(os, with_comments);
  return os.str();
}

}  // namespace wetdem
