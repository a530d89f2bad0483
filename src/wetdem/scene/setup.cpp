#include "wetdem/scene/setup.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include "wetdem/contact/contact_laws.hpp"
#include "wetdem/contact/stiffness.hpp"
#include "wetdem/core/constants.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/io/particle_csv.hpp"
#include "wetdem/liquid/migration_rules.hpp"
#include "wetdem/neighbor/linked_cells.hpp"
#include "wetdem/scene/random_placement.hpp"
#include "wetdem/scene/scene_kind.hpp"
#include "wetdem/scene/species.hpp"
#include "wetdem/walls/mesh_wall.hpp"
#include "wetdem/walls/motion_table.hpp"

namespace wetdem {

namespace {

double sphere_volume(double r) {
  return 4.0 / 3.0 * pi * r * r * r;
}

// Contact parameters of one interaction type (`sec`.law, contact/contact_laws.hpp); youngs_star,
// shear_star and the reference pair (r*, m*) give Eq. 10 of the linear law, or Hertz-Mindlin.
// A species pair's own restitution and friction (scene/species.hpp), in place of `sec`'s.
struct PairMaterial {
  double restitution, friction_static, friction_dynamic, rolling_friction;
};

ContactParams resolve_contact(const Config& c, const std::string& sec, double youngs_star,
                              double shear_star, double r_star, double m_star,
                              const PairMaterial* material = nullptr) {
  ContactParams p;
  const std::string law = c.get_string(sec + ".law");
  const std::vector<std::string> laws = contact_law_names();
  p.law = static_cast<std::uint8_t>(std::find(laws.begin(), laws.end(), law) - laws.begin());
  const double e = material ? material->restitution : c.get_float(sec + ".restitution");
  p.friction_static = material ? material->friction_static : c.get_float(sec + ".friction_static");
  p.friction_dynamic =
      material ? material->friction_dynamic : c.get_float(sec + ".friction_dynamic");
  if (p.friction_dynamic > p.friction_static)
    throw InputError(fmt::format(
        "{}.friction_dynamic = {} must not exceed {}.friction_static = {} (allowed: [0, {}])", sec,
        p.friction_dynamic, sec, p.friction_static, p.friction_static));
  p.rolling_friction =
      material ? material->rolling_friction : c.get_float(sec + ".rolling_friction");
  p.rolling = p.rolling_friction > 0.0;
  if (p.law == contact_law_index<HertzMindlin>()) {
    // the keys of the linear law's k and gamma do not apply
    for (const char* key : {"model", "collision_time", "stiffness", "damping",
                            "tangential_stiffness_ratio", "tangential_damping_ratio"})
      if (c.is_set(sec + "." + key))
        throw InputError(fmt::format(
            "{0}.{1} is a key of the linear law; {0}.law = \"hertz_mindlin\" takes its stiffness "
            "from Young's modulus and the Poisson ratio (particles.youngs_modulus, "
            "particles.poisson_ratio{2}) and its damping from {0}.restitution: remove {0}.{1}",
            sec, key,
            sec == "particle_wall" ? ", particle_wall.youngs_modulus, particle_wall.poisson_ratio"
                                   : ""));
    std::get<HertzMindlin>(p.laws) = HertzMindlin::make(
        youngs_star, shear_star, e, c.get_float(sec + ".rolling_stiffness_ratio"),
        c.get_float(sec + ".rolling_damping_ratio"));
    return p;
  }
  const std::string model = c.get_string(sec + ".model");
  NormalStiffness ns;
  if (model == "material") {
    ns = stiffness_from_material(youngs_star, r_star, m_star, e,
                                 c.get_float(sec + ".characteristic_speed"));
  } else if (model == "collision_time") {
    ns = stiffness_from_collision_time(c.get_float(sec + ".collision_time"), e, m_star);
  } else {
    ns = {c.get_float(sec + ".stiffness"), c.get_float(sec + ".damping")};
  }
  p.stiffness = ns.stiffness;
  p.damping = ns.damping;
  p.tangential_stiffness = c.get_float(sec + ".tangential_stiffness_ratio") * p.stiffness;
  p.tangential_damping = c.get_float(sec + ".tangential_damping_ratio") * p.damping;
  p.rolling_stiffness = c.get_float(sec + ".rolling_stiffness_ratio") * p.stiffness;
  p.rolling_damping = c.get_float(sec + ".rolling_damping_ratio") * p.damping;
  std::get<LinearSpringDashpot>(p.laws) = p.linear();
  return p;
}

// The particles' radius distribution (particles.radius_distribution, radius, radius_std,
// radius_list), checked wherever it is drawn from: the drum's grid, a fill and a pour.
void check_radius_distribution(const Config& c, const std::string& source) {
  const std::string dist = c.get_string("particles.radius_distribution");
  const double r0 = c.get_float("particles.radius");
  const double sigma = c.get_float("particles.radius_std");
  if (dist == "list" && c.get_list("particles.radius_list").empty())
    throw InputError(fmt::format(
        "particles.radius_distribution = \"list\" ({}) needs particles.radius_list = [r1, r2, "
        "...] with radii in (0, 1] m, got an empty list",
        source));
  if (dist == "normal" && !(sigma < r0 / 3.0))
    throw InputError(fmt::format(
        "particles.radius_std = {} m ({}) must be below particles.radius / 3 = {} m (allowed: [0, "
        "{}) m) so that every radius (cut at 3 std) stays positive",
        sigma, source, r0 / 3.0, r0 / 3.0));
}

// The one rule for the liquid (docs/case-file.md, "Liquid"): liquid.total_volume is shared
// equally by every particle that does not bring a film of its own: the drum's grid, a fill, the
// rows of a particle file without a film_volume column, and the pour.count poured particles. A
// fixed base gets none; a file's film_volume column gives its rows their own films, on top.
// `initial_sharing` is the number of initial particles that share it.
double film_share(const Config& c, std::size_t initial_sharing) {
  if (!c.get_bool("liquid.enabled")) return 0.0;
  const double poured =
      c.get_bool("pour.enabled") ? static_cast<double>(c.get_int("pour.count")) : 0.0;
  const double sharing = static_cast<double>(initial_sharing) + poured;
  return sharing > 0.0 ? c.get_float("liquid.total_volume") / sharing : 0.0;
}

std::filesystem::path particle_file_path(const Config& c) {
  std::filesystem::path file = c.get_string("particles.file");
  if (file.empty())
    throw InputError("particles.source = \"file\" needs particles.file = \"particles.csv\"");
  if (file.is_relative()) file = std::filesystem::path(c.base_dir()) / file;
  return file;
}

// The radii of the particles: particles.count of them (or `count` when given), else as many as
// particles.total_mass holds.
// With several species (scene/species.hpp) each particle's species is drawn first (into
// `species` where given), then its radius from the species' radius and radius_std, its mass
// from the species' density.
std::vector<double> draw_radii(const Config& c, double density, std::int64_t count_given = 0,
                               std::vector<std::uint8_t>* species = nullptr) {
  const std::string dist = c.get_string("particles.radius_distribution");
  const double r0 = c.get_float("particles.radius");
  const double sigma = c.get_float("particles.radius_std");
  const auto& list = c.get_list("particles.radius_list");
  check_radius_distribution(
      c, fmt::format("particles.source = \"{}\"", c.get_string("particles.source")));
  const std::uint64_t seed = static_cast<std::uint64_t>(c.get_int("simulation.seed"));
  Random rng(seed);
  const std::vector<SpeciesModel> kinds = resolve_species(c);
  const bool typed = kinds.size() > 1;
  std::uint8_t kind = 0;  // the species of the particle drawn last
  std::uint64_t drawn = 0;
  if (species != nullptr) species->clear();
  auto next = [&]() {
    if (typed) {
      kind = draw_species(kinds, seed, drawn++);
      if (species != nullptr) species->push_back(kind);
      const SpeciesModel& k = kinds[kind];
      if (!(k.radius_std > 0.0)) return k.radius;
      for (;;) {
        const double z = rng.normal();
        if (std::fabs(z) <= 3.0) return k.radius + k.radius_std * z;
      }
    }
    if (dist == "single") return r0;
    if (dist == "list") {
      auto k = static_cast<std::size_t>(rng.uniform() * static_cast<double>(list.size()));
      return list[std::min(k, list.size() - 1)];
    }
    for (;;) {
      const double z = rng.normal();
      if (std::fabs(z) <= 3.0) return r0 + sigma * z;
    }
  };
  std::vector<double> radii;
  const std::int64_t count = count_given > 0 ? count_given : c.get_int("particles.count");
  if (count > 0) {
    for (std::int64_t i = 0; i < count; ++i) radii.push_back(next());
    return radii;
  }
  // from the total mass (thesis Eq. 9): keep a particle while at least half of its mass fits
  const double total = c.get_float("particles.total_mass");
  double mass = 0.0;
  for (;;) {
    const double r = next();
    const double m = (typed ? kinds[kind].density : density) * sphere_volume(r);
    if (mass + 0.5 * m > total) {
      if (species != nullptr && typed) species->pop_back();
      break;
    }
    radii.push_back(r);
    mass += m;
    if (radii.size() > 50000000)
      throw InputError("particles.total_mass gives more than 5e7 particles (allowed: at most 5e7)");
  }
  if (radii.empty())
    throw InputError(
        fmt::format("particles.total_mass = {} kg is less than half a particle (m_p = {} kg)",
                    total, density * sphere_volume(r0)));
  return radii;
}

// The seed of the drum grid's perturbation: simulation.seed through SplitMix64's finaliser
// (Steele, Lea, Flood 2014), so that its stream is not the one draw_radii takes from the same seed.
std::uint64_t grid_perturbation_seed(std::uint64_t seed) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Thesis 2.5: a square grid inside the drum, filled from the bottom row up, and one particle
// offset in the axial direction (placed above the grid, half-way between two axial layers) so the
// packing does not stay in 2D planes. simulation.seed = 1 is the thesis' grid as it is (the
// offset particle at x = 0, half-way between the first two layers). Any other seed is another
// realisation of the same start: the offset particle takes a column of the row above the grid
// and a slot between two axial layers drawn at random, then every place (the offset one too)
// moves by a jitter uniform in +-5 % of the gap s - 2 r_max along each of x, y and z. A place
// moves by at most sqrt(3) 0.05 of the gap, so two neighbours stay more than 2 r_max apart and
// every bead more than r_max from the walls (the places keep half a gap from them): no overlap
// is created. The fall from the jittered grid is chaotic; the beds that settle from two seeds
// differ bead by bead.
constexpr double drum_grid_jitter = 0.05;

// The density [kg/m^3] and species of particle k of a scene whose species are `species` (empty:
// one species, of `density`).
double density_of(const Model& m, const std::vector<std::uint8_t>& species, std::size_t k,
                  double density) {
  return species.empty() ? density : m.species[species[k]].density;
}
std::uint8_t species_of(const std::vector<std::uint8_t>& species, std::size_t k) {
  return species.empty() ? 0 : species[k];
}

void place_in_drum(Particles& ps, const std::vector<double>& radii,
                   const std::vector<std::uint8_t>& species, const Config& c, const Model& m,
                   double density) {
  const double r_max = *std::max_element(radii.begin(), radii.end());
  const double s = c.get_float("drum.grid_spacing") * 2.0 * r_max;
  const double R = m.drum.radius, L = m.drum.length;
  const bool offset = c.get_bool("drum.axial_offset") && radii.size() > 1;
  const double clearance = r_max + 0.5 * (s - 2.0 * r_max);
  const int nz = static_cast<int>(std::floor((L - 2.0 * clearance) / s)) + 1;
  if (L < 2.0 * r_max || nz < 1)
    throw InputError(
        fmt::format("drum.length = {} m is shorter than a particle diameter {} m", L, 2.0 * r_max));
  const double z0 = 0.5 * L - 0.5 * (nz - 1) * s;
  const int nxy = static_cast<int>(std::floor((R - clearance) / s));
  std::vector<Vec3> spots;
  for (int iy = -nxy; iy <= nxy; ++iy)
    for (int ix = -nxy; ix <= nxy; ++ix) {
      const double x = ix * s, y = iy * s;
      if (std::sqrt(x * x + y * y) > R - clearance) continue;
      for (int iz = 0; iz < nz; ++iz) spots.push_back({x, y, z0 + iz * s});
    }
  // bottom row first, then across, then along the axis
  std::stable_sort(spots.begin(), spots.end(), [](const Vec3& a, const Vec3& b) {
    if (a.y != b.y) return a.y < b.y;
    if (a.x != b.x) return a.x < b.x;
    return a.z < b.z;
  });
  const std::size_t on_grid = radii.size() - (offset ? 1 : 0);
  if (spots.size() < on_grid)
    throw InputError(fmt::format(
        "{} particles do not fit in the drum's grid of {} places (drum.diameter = {} m, "
        "drum.length = {} m, drum.grid_spacing = {}); lower particles.total_mass or "
        "drum.grid_spacing",
        radii.size(), spots.size(), 2.0 * R, L, c.get_float("drum.grid_spacing")));
  const bool perturbed = c.get_int("simulation.seed") != 1;
  Random rng(grid_perturbation_seed(static_cast<std::uint64_t>(c.get_int("simulation.seed"))));
  auto pick = [&](std::size_t n) {  // uniform in 0 .. n-1
    return std::min(static_cast<std::size_t>(rng.uniform() * static_cast<double>(n)), n - 1);
  };
  std::vector<Vec3> places(spots.begin(), spots.begin() + static_cast<std::ptrdiff_t>(on_grid));
  if (offset) {
    const double top = spots[on_grid - 1].y + s;
    const auto inside = [&](const Vec3& x) {
      return std::sqrt(x.x * x.x + x.y * x.y) <= R - clearance;
    };
    Vec3 x{0.0, top, nz > 1 ? z0 + 0.5 * s : 0.5 * L};
    if (!inside(x))
      throw InputError(
          "the drum is too full for the axially offset particle; set drum.axial_offset = false "
          "or lower particles.total_mass");
    if (perturbed) {
      std::vector<int> columns;  // the row above the grid, inside the drum (x = 0 always is)
      for (int ix = -nxy; ix <= nxy; ++ix)
        if (inside({ix * s, top, 0.0})) columns.push_back(ix);
      x.x = columns[pick(columns.size())] * s;
      if (nz > 1)
        x.z = z0 + (static_cast<double>(pick(static_cast<std::size_t>(nz - 1))) + 0.5) * s;
    }
    places.push_back(x);
  }
  if (perturbed) {
    const double a = drum_grid_jitter * (s - 2.0 * r_max);
    for (auto& x : places) {
      x.x += a * (2.0 * rng.uniform() - 1.0);
      x.y += a * (2.0 * rng.uniform() - 1.0);
      x.z += a * (2.0 * rng.uniform() - 1.0);
    }
  }
  const double film = m.liquid.enabled ? film_share(c, radii.size()) : 0.0;
  for (std::size_t k = 0; k < places.size(); ++k)
    ps.add(static_cast<std::uint32_t>(k), places[k], {}, {}, radii[k],
           density_of(m, species, k, density), film, false, species_of(species, k));
}

void place_from_file(Particles& ps, const Config& c, const Model& m, double density) {
  const std::filesystem::path file = particle_file_path(c);
  const ParticleList list = read_particle_csv(file.string());
  const double film = (m.liquid.enabled && !list.has_film) ? film_share(c, list.rows.size()) : 0.0;
  for (std::size_t k = 0; k < list.rows.size(); ++k) {
    const ParticleRow& r = list.rows[k];
    if (r.species >= m.species.size())
      throw InputError(fmt::format(
          "{}: particle {} has species = {}, but the case has {} species (allowed: 0 to {}{})",
          file.string(), r.id, r.species, m.species.size(), m.species.size() - 1,
          m.species.size() > 1 ? ", the index of its [[species]]" : "; add [[species]] tables"));
    const double rho = m.species.size() > 1 ? m.species[r.species].density : density;
    ps.add(r.id, r.position, r.velocity, r.angular_velocity, r.radius, rho,
           m.liquid.enabled ? (list.has_film ? r.film_volume : film) : 0.0, r.fixed,
           static_cast<std::uint8_t>(r.species));
  }
  // particles inside the walls, no deep initial overlaps
  for (std::size_t i = 0; i < ps.size(); ++i) {
    for (const auto& w : m.walls) {
      double gap;
      Vec3 n;
      w.gap(ps.position[i], ps.radius[i], gap, n);
      if (gap < -0.05 * ps.radius[i])
        throw InputError(fmt::format(
            "{}: particle {} at ({}, {}, {}) m lies {} m deep in wall '{}' (allowed: at most 5 % "
            "of its radius)",
            file.string(), ps.id[i], ps.position[i].x, ps.position[i].y, ps.position[i].z, -gap,
            w.name));
    }
  }
  // (periodic boundaries: into the box first, and overlaps across the boundaries count)
  const PeriodicBox& box = m.periodic;
  for (std::size_t i = 0; i < ps.size(); ++i) box.wrap(ps.position[i], ps.image[i]);
  std::vector<std::uint32_t> start, partner;
  find_pairs_periodic(ps.position, ps.radius, 0.0, box, start, partner);
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (std::uint32_t q = start[i]; q < start[i + 1]; ++q) {
      const std::uint32_t j = partner[q];
      const Vec3 d = ps.position[i] - ps.position[j];
      const double overlap = ps.radius[i] + ps.radius[j] - norm(d + box.shift_of(d));
      const double r_star = ps.radius[i] * ps.radius[j] / (ps.radius[i] + ps.radius[j]);
      if (overlap > 0.1 * r_star)
        throw InputError(fmt::format(
            "{}: particles {} and {} overlap by {} m (allowed: at most 10 % of their reduced "
            "radius, {} m)",
            file.string(), ps.id[i], ps.id[j], overlap, 0.1 * r_star));
    }
}

// The [fill] region, and the count fill.packing_fraction asks of it (0: not given).
PlacementRegion fill_region(const Config& c) {
  PlacementRegion region;
  region.shape = c.get_string("fill.shape") == "cylinder" ? PlacementRegion::Shape::Cylinder
                                                          : PlacementRegion::Shape::Box;
  region.lower = c.get_vec3("fill.lower");
  region.upper = c.get_vec3("fill.upper");
  region.axis = c.get_string("fill.axis")[0] - 'x';
  return region;
}
std::int64_t fill_count_of_packing_fraction(const Config& c, const PlacementRegion& region) {
  const double phi = c.get_float("fill.packing_fraction");
  if (!(phi > 0.0)) return 0;
  return std::max<std::int64_t>(
      1, std::llround(phi * region.volume() / sphere_volume(c.get_float("particles.radius"))));
}

// The initial particles that share liquid.total_volume (film_share), from the case alone, so
// that a resumed run's pour gives the films the fresh run gave.
std::size_t initial_sharing_count(const Config& c, double density) {
  const std::string source = c.get_string("particles.source");
  if (source == "drum_grid") return draw_radii(c, density).size();
  if (source == "fill")
    return draw_radii(c, density, fill_count_of_packing_fraction(c, fill_region(c))).size();
  if (source == "file") {
    const std::filesystem::path file = particle_file_path(c);
    if (!std::filesystem::exists(file))
      throw InputError(
          fmt::format("particles.file = \"{}\" is needed to share liquid.total_volume between its "
                      "particles and the poured ones (pour.enabled), but it does not exist",
                      file.string()));
    const ParticleList list = read_particle_csv(file.string());
    return list.has_film ? 0 : list.rows.size();
  }
  return 0;
}

// particles.source = "fill": particles.count (or total_mass, or fill.packing_fraction of the
// region) particles at random non-overlapping positions in the [fill] region, clear of the walls
// and of `scene`'s particles, numbered from `first_id`.
Particles place_by_fill(PlacementScene& scene, const Config& c, const Model& m, double density,
                        Random& rng, std::uint32_t first_id) {
  const PlacementRegion region = fill_region(c);
  const double* lo = &region.lower.x;
  const double* hi = &region.upper.x;
  for (int a = 0; a < 3; ++a)
    if (!(hi[a] > lo[a]))
      throw InputError(fmt::format(
          "particles.source = \"fill\" needs fill.upper.{0} > fill.lower.{0} (the region); got "
          "lower {1} m, upper {2} m",
          static_cast<char>('x' + a), lo[a], hi[a]));
  const std::int64_t count = fill_count_of_packing_fraction(c, region);
  std::vector<std::uint8_t> species;
  const std::vector<double> radii = draw_radii(c, density, count, &species);
  scene.walls = &m.walls;
  const std::vector<Vec3> x = place_randomly(radii, region, scene, rng, "fill");
  const double film = m.liquid.enabled ? film_share(c, radii.size()) : 0.0;
  const Vec3 v = c.get_vec3("fill.velocity");
  Particles ps;
  for (std::size_t k = 0; k < x.size(); ++k)
    ps.add(first_id + static_cast<std::uint32_t>(k), x[k], v, {}, radii[k],
           density_of(m, species, k, density), film, false, species_of(species, k));
  return ps;
}

// base.enabled: a layer of fixed particles (films 0) with centres on y = base.height, covering
// base.coverage of the plane over the domain's x and z, clear of `scene`'s particles (not of the
// walls: a glued base may sit in its floor), numbered from `first_id`.
Particles place_rough_base(PlacementScene& scene, const Config& c, double density, Random& rng,
                           std::uint32_t first_id) {
  const Vec3 lo = c.get_vec3("domain.lower"), hi = c.get_vec3("domain.upper");
  for (const char a : {'x', 'z'}) {
    const int k = a - 'x';
    if (!((&hi.x)[k] > (&lo.x)[k]))
      throw InputError(fmt::format(
          "base.enabled = true needs domain.upper.{0} > domain.lower.{0}: the base covers the "
          "domain in x and z; got lower {1} m, upper {2} m",
          a, (&lo.x)[k], (&hi.x)[k]));
  }
  const double rb = c.get_float("base.radius") > 0.0 ? c.get_float("base.radius")
                                                     : c.get_float("particles.radius");
  const double h = c.get_float("base.height");
  PlacementRegion region;
  region.centre_plane = true;
  region.lower = {lo.x, h, lo.z};
  region.upper = {hi.x, h, hi.z};
  const auto count = static_cast<std::size_t>(std::max<long long>(
      1, std::llround(c.get_float("base.coverage") * region.volume() / (pi * rb * rb))));
  scene.walls = nullptr;
  const std::vector<Vec3> x =
      place_randomly(std::vector<double>(count, rb), region, scene, rng, "base");
  Particles ps;
  for (std::size_t k = 0; k < x.size(); ++k)
    ps.add(first_id + static_cast<std::uint32_t>(k), x[k], {}, {}, rb, density, 0.0, true);
  return ps;
}

// Geometry that defeats itself (docs/case-file.md, "Generic scenes"): an orifice at least as wide
// as the cylinder (the silo) it lies in is refused, one whose hole reaches past that cylinder's
// wall is warned about; an orifice or a cone's outlet no wider than the smallest particle lets
// none pass: refused in a scene with an outlet box (outflow.enabled: a discharge that cannot
// happen), warned about otherwise (a plate that only holds particles, as the hopper validation
// scene's). r_min: the smallest radius the case's particles can have.
void check_outlets(const Config& c, Model& m, double r_min) {
  const bool discharge = c.get_bool("outflow.enabled");
  for (const Wall& w : m.walls) {
    const bool orifice = w.shape == WallShape::Orifice;
    if (!orifice && !(w.shape == WallShape::Cone && w.radius > 0.0)) continue;
    const char* what = orifice ? "orifice" : "cone";
    const char* hole = orifice ? "the hole" : "the outlet";
    double r_silo = INFINITY;  // the narrowest cylinder around the hole's centre, along its axis
    const Wall* silo = nullptr;
    if (orifice)
      for (const Wall& cyl : m.walls) {
        if (cyl.shape != WallShape::CylinderInner) continue;
        if (std::fabs(std::fabs(dot(cyl.normal, w.normal)) - 1.0) > 1e-9) continue;
        const Vec3 d = w.point - cyl.point;
        const double off = norm(d - dot(d, cyl.normal) * cyl.normal);
        if (off >= cyl.radius || cyl.radius >= r_silo) continue;
        r_silo = cyl.radius;
        silo = &cyl;
      }
    if (silo && w.radius >= silo->radius)
      throw InputError(fmt::format(
          "orifice wall '{}': radius = {} m is not smaller than the radius {} m of the cylinder "
          "wall '{}' it lies in: the hole takes the silo's whole floor (allowed: radius in ({}, "
          "{}) m)",
          w.name, w.radius, silo->radius, silo->name,
          discharge && std::isfinite(r_min) ? r_min : 0.0, silo->radius));
    if (std::isfinite(r_min) && w.radius <= r_min) {
      const std::string msg = fmt::format(
          "{} wall '{}': radius = {} m is not larger than the smallest particle radius {} m: "
          "no particle can pass {}",
          what, w.name, w.radius, r_min, hole);
      if (discharge)
        throw InputError(fmt::format(
            "{}, and the outlet box (outflow.enabled = true) would never see one (allowed: "
            "radius in ({}, {}) m)",
            msg, r_min, silo ? fmt::format("{}", silo->radius) : std::string("inf")));
      m.warnings.push_back(msg + " (it holds them as a closed plate would)");
    }
    if (silo) {
      const Vec3 d = w.point - silo->point;
      const double off = norm(d - dot(d, silo->normal) * silo->normal);
      if (off + w.radius > silo->radius)
        m.warnings.push_back(fmt::format(
            "orifice wall '{}': the hole (radius {} m, its centre {} m off the axis) reaches "
            "past the wall of the cylinder '{}' (radius {} m): particles along that wall fall "
            "by the rim",
            w.name, w.radius, off, silo->name, silo->radius));
    }
  }
}

// The steady.* keys (run until steady, run/steady.hpp): a layer flow only, a window of at least
// two output intervals; a window or min_time beyond the end is warned about.
void check_steady(const Config& c, Model& m) {
  if (!c.get_bool("steady.enabled")) return;
  const SceneKind scene = scene_kind(c);
  if (scene != SceneKind::LayerFlow)
    throw InputError(fmt::format(
        "steady.enabled = true is for a layer flow (a chute: domain.periodic along x, no drum, "
        "no outlet); this case is a {} ({})",
        scene_name(scene), scene_reason(c)));
  const double window = c.get_float("steady.window");
  if (window < 2.0 * m.output.interval * (1.0 - 1e-12))
    throw InputError(fmt::format(
        "steady.window = {} s must hold at least two output intervals (output.interval = {} s): "
        "allowed [{}, inf) s",
        window, m.output.interval, 2.0 * m.output.interval));
  const double from = std::max(window, c.get_float("steady.min_time"));
  if (from >= m.end_time)
    m.warnings.push_back(fmt::format(
        "steady.window = {} s and steady.min_time = {} s: the criterion can first be taken at "
        "t = {} s, not before simulation.end_time = {} s: the run ends at its end time",
        window, c.get_float("steady.min_time"), from, m.end_time));
}

void append(Particles& to, const Particles& from) {
  for (std::size_t k = 0; k < from.size(); ++k) {
    to.add(from.id[k], from.position[k], from.velocity[k], from.angular_velocity[k], from.radius[k],
           1.0, from.film_volume[k], from.fixed(k));
    to.inv_mass.back() = from.inv_mass[k];  // (the density given above is a placeholder)
    to.inv_inertia.back() = from.inv_inertia[k];
  }
}

// domain.periodic, domain.lower and domain.upper (a drum slice: z over [0, drum.length]); the
// walls must be the same along every periodic axis.
PeriodicBox build_periodic_box(const Config& c, const Model& m) {
  PeriodicBox box;
  const std::string axes = c.get_string("domain.periodic");
  const Vec3 lo = c.get_vec3("domain.lower"), hi = c.get_vec3("domain.upper");
  const double* l = &lo.x;
  const double* h = &hi.x;
  const bool plates = c.get_bool("drum.end_plates");
  for (const char a : axes) {
    const int k = a - 'x';
    box.periodic[k] = true;
    if (m.drum.enabled) {
      if (k != 2)
        throw InputError(fmt::format(
            "domain.periodic = \"{}\": the drum can be periodic only along its axis z (allowed: "
            "\"z\")",
            axes));
      if (plates)
        throw InputError(
            "domain.periodic = \"z\" with drum.end_plates = true: the end plates would cut the "
            "period; set drum.end_plates = false for a drum slice");
      // (the resolved case of a run writes every key, the zeros of these too: only other
      // values are refused, so that analyze and --resume read a slice's own case.toml)
      const Vec3 zero{};
      auto given = [&](const char* key) {
        const Vec3 v = c.get_vec3(key);
        return c.is_set(key) && (v.x != zero.x || v.y != zero.y || v.z != zero.z);
      };
      if (given("domain.lower") || given("domain.upper"))
        throw InputError(
            "domain.lower and domain.upper are not used by a drum slice: its period along z is "
            "[0, drum.length]; leave them out");
      box.lower[k] = 0.0;
      box.length[k] = m.drum.length;
      continue;
    }
    if (!(h[k] > l[k]))
      throw InputError(fmt::format(
          "domain.periodic = \"{}\" needs domain.upper.{} > domain.lower.{} (the period); got "
          "lower {} m, upper {} m",
          axes, a, a, l[k], h[k]));
    box.lower[k] = l[k];
    box.length[k] = h[k] - l[k];
  }
  const bool drum_meshes = std::any_of(m.walls.begin(), m.walls.end(), [](const Wall& w) {
    return w.turns_with_drum && w.shape == WallShape::Mesh;
  });
  if (m.drum.enabled && !plates && !box.periodic[2] && !drum_meshes)
    throw InputError(
        "drum.end_plates = false leaves the drum open at its ends; it needs domain.periodic "
        "= \"z\" (a drum slice periodic along its axis) or a mesh [[wall]] with turns_with_drum "
        "= true that closes it");
  if (m.drum.enabled && !c.get_bool("drum.cylinder") && !drum_meshes)
    throw InputError(
        "drum.cylinder = false leaves the drum without its cylinder; it needs a mesh [[wall]] "
        "with turns_with_drum = true that stands for it (the drum as a turning mesh)");
  // a wall must repeat with the period: planes parallel to the periodic axes, cylinders along them
  for (const Wall& w : m.walls) {
    const double* n = &w.normal.x;
    for (int k = 0; k < 3; ++k) {
      if (!box.periodic[k]) continue;
      const char a = static_cast<char>('x' + k);
      if (w.shape == WallShape::Mesh)
        throw InputError(
            fmt::format("wall '{}' is a mesh, which does not repeat along the periodic axis {} "
                        "(domain.periodic = \"{}\"); a mesh needs a scene without periodic axes",
                        w.name, a, axes));
      if (w.shape == WallShape::Cone)
        throw InputError(
            fmt::format("wall '{}' is a cone, which does not repeat along the periodic axis {} "
                        "(domain.periodic = \"{}\"); a cone needs a scene without periodic axes",
                        w.name, a, axes));
      if (w.shape == WallShape::Box) continue;  // checked with the periods (check_periods)
      if (w.shape != WallShape::CylinderInner && std::fabs(n[k]) > 1e-12)
        throw InputError(fmt::format(
            "wall '{}' is a plane whose normal has a component along the periodic axis {} "
            "(domain.periodic = \"{}\"): it would cut the period. Allowed: planes parallel to "
            "every periodic axis",
            w.name, a, axes));
      if (w.shape == WallShape::CylinderInner && std::fabs(std::fabs(n[k]) - 1.0) > 1e-12)
        throw InputError(fmt::format(
            "wall '{}' is a cylinder not along the periodic axis {} (domain.periodic = \"{}\"). "
            "Allowed: cylinders whose axis is the periodic axis",
            w.name, a, axes));
    }
  }
  return box;
}

// Every period must be longer than twice the farthest reach of a pair (contact, skin and the
// longest bridge), so that a pair has a single image within reach.
void check_periods(const Particles& ps, const Model& m) {
  const PeriodicBox& box = m.periodic;
  // the largest radius of any particle the run will hold: the initial ones and the poured ones
  // (reinsertion brings back particles that were there)
  double r_max = ps.size() ? *std::max_element(ps.radius.begin(), ps.radius.end()) : 0.0;
  if (m.pour.enabled) {
    const PourModel& o = m.pour;
    r_max = std::max(r_max, o.distribution == "list" && !o.radius_list.empty()
                                ? *std::max_element(o.radius_list.begin(), o.radius_list.end())
                            : o.distribution == "normal" ? o.radius + 3.0 * o.radius_std
                                                         : o.radius);
  }
  if (!box.any() || !(r_max > 0.0)) return;
  const double bridge =
      m.liquid.enabled ? rupture_distance(m.liquid.pair_law, m.liquid.v_max(r_max)) : 0.0;
  const double reach = 2.0 * r_max + std::max(m.skin, bridge);
  for (int k = 0; k < 3; ++k)
    if (box.periodic[k] && !(box.length[k] > 2.0 * reach))
      throw InputError(fmt::format(
          "the period along {} is {} m (domain.lower to domain.upper{}); it must be longer than "
          "{} m, twice the reach of a pair (2 r_max + max(skin, rupture distance) = {} m), so a "
          "pair meets only one image of its partner",
          static_cast<char>('x' + k), box.length[k], m.drum.enabled ? ", here drum.length" : "",
          2.0 * reach, reach));
  // a box wall along a periodic axis: either inside the period, a reach from both faces (a
  // particle is at most a skin beyond a face between list builds, and meets the box of its own
  // period), or across the whole period and a reach beyond it (a rib across the flow)
  for (const Wall& w : m.walls) {
    if (w.shape != WallShape::Box) continue;
    for (int k = 0; k < 3; ++k) {
      if (!box.periodic[k]) continue;
      const double lo = (&w.point.x)[k] - (&w.half_size.x)[k];
      const double hi = (&w.point.x)[k] + (&w.half_size.x)[k];
      const double face_lo = box.lower[k], face_hi = box.lower[k] + box.length[k];
      const bool within = lo >= face_lo + reach && hi <= face_hi - reach;
      const bool across = lo <= face_lo - reach && hi >= face_hi + reach;
      if (!within && !across)
        throw InputError(fmt::format(
            "box wall '{}' spans {} to {} m along the periodic axis {} (period {} to {} m): it "
            "must lie inside the period at least {} m (a pair's reach) from both faces, or reach "
            "that far beyond both",
            w.name, lo, hi, static_cast<char>('x' + k), face_lo, face_hi, reach));
    }
  }
}

}  // namespace

double segment_height(double radius, double area) {
  double lo = 0.0, hi = 2.0 * radius;
  for (int it = 0; it < 200; ++it) {
    const double h = 0.5 * (lo + hi);
    const double d = radius - h;
    const double a =
        radius * radius * std::acos(d / radius) - d * std::sqrt(2.0 * radius * h - h * h);
    (a < area ? lo : hi) = h;
  }
  return 0.5 * (lo + hi);
}

namespace {
// The [[species_pair]] of species named a and b (either order), or null; checks them all once:
// known names, no pair twice.
const SpeciesPairSpec* species_pair_of(const Config& c, const std::string& a,
                                       const std::string& b) {
  const SpeciesPairSpec* found = nullptr;
  for (const SpeciesPairSpec& p : c.species_pairs())
    if ((p.a == a && p.b == b) || (p.a == b && p.b == a)) found = &p;
  return found;
}
void check_species_pairs(const Config& c) {
  std::vector<std::string> names;
  for (const SpeciesSpec& s : c.species()) names.push_back(s.name);
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "'" : ", '") + n + "'";
  std::set<std::pair<std::string, std::string>> seen;
  for (const SpeciesPairSpec& p : c.species_pairs()) {
    for (const std::string& n : {p.a, p.b})
      if (std::find(names.begin(), names.end(), n) == names.end())
        throw InputError(fmt::format(
            "{}: species_pair.species names '{}', which is not a [[species]] of the case (its "
            "species: {})",
            p.origin, n, list.empty() ? "none" : list));
    if (!seen.insert(std::minmax(p.a, p.b)).second)
      throw InputError(
          fmt::format("{}: a second [[species_pair]] for '{}' and '{}'", p.origin, p.a, p.b));
    const double mu_s =
        p.values.count("friction_static") ? p.values.at("friction_static") : INFINITY;
    const double mu_d = p.values.count("friction_dynamic") ? p.values.at("friction_dynamic") : 0.0;
    if (mu_d > mu_s)
      throw InputError(fmt::format(
          "{}: species_pair.friction_dynamic = {} must not exceed its friction_static = {}",
          p.origin, mu_d, mu_s));
  }
}

// The geometry of a mesh wall: its STL file (relative to the case file's directory) read,
// placed and checked; what the checks dropped or repaired (orientation) becomes a setup warning.
// The grid's reach is a particle's diameter, the skin and the longest wall bridge of a particle
// of the mean radius r: the usual query (a contact, a bridge) then reads one cell. (Farther
// queries merge cells; the contacts, and the bits, do not depend on the reach.)
MeshWallGeometry mesh_wall_of(const Config& c, const WallSpec& ws, double r,
                              const BridgeLaw* bridge_law, Model& m) {
  std::filesystem::path file = ws.file;
  if (file.is_relative()) file = std::filesystem::path(c.base_dir()) / file;
  MeshPlacement place;
  place.scale = ws.scale;
  place.translation = ws.translate;
  place.rotation_axis = ws.rotation_axis;
  place.rotation_angle = radians(ws.rotation_angle);
  const double skin = c.get_float("neighbor.skin") * 2.0 * r;
  const double bridge =
      bridge_law != nullptr ? rupture_distance(*bridge_law, m.liquid.v_max(2.0 * r)) : 0.0;
  MeshOptions options;
  options.require_closed = ws.closed;
  MeshWallGeometry g = build_mesh_wall(file.string(), place, 2.0 * r + skin + bridge, options);
  g.query_margin = std::max(skin, bridge);
  g.smooth_cos = ws.smooth_angle > 0.0 ? std::cos(radians(ws.smooth_angle)) : 1.0;
  if (!g.report.issues.empty())
    m.warnings.push_back(fmt::format("mesh wall '{}': {}", ws.name, g.report.text(10)));
  return g;
}
}  // namespace

Model build_model(const Config& c) {
  Model m;
  m.dt = c.get_float("simulation.time_step");
  m.end_time = c.get_float("simulation.end_time");
  m.gravity = c.get_vec3("simulation.gravity");
  m.max_speed = c.get_float("simulation.max_speed");
  m.output.interval = c.get_float("output.interval");
  m.output.vtu_interval = c.get_float("output.vtu_interval");
  m.output.contacts = c.get_bool("output.contacts");
  m.output.progress_interval = c.get_float("output.progress_interval");
  if (m.output.interval < m.dt)
    throw InputError(
        fmt::format("output.interval = {} s is shorter than simulation.time_step = {} s",
                    m.output.interval, m.dt));

  // reference particle for the contact parameters: the mean radius
  const double density = c.get_float("particles.density");
  double r = c.get_float("particles.radius");
  // the smallest radius a free particle can have (the outlet checks): of the distribution, or of
  // a particle list's free particles and the poured ones
  const std::string distribution = c.get_string("particles.radius_distribution");
  double r_min = distribution == "normal" ? r - 3.0 * c.get_float("particles.radius_std") : r;
  if (distribution == "list" && !c.get_list("particles.radius_list").empty()) {
    const auto& l = c.get_list("particles.radius_list");
    r_min = *std::min_element(l.begin(), l.end());
  }
  if (c.get_string("particles.source") == "file") {
    // the contact parameters follow the particles of the list: their mean radius
    std::filesystem::path file = c.get_string("particles.file");
    if (file.empty())
      throw InputError("particles.source = \"file\" needs particles.file = \"particles.csv\"");
    if (file.is_relative()) file = std::filesystem::path(c.base_dir()) / file;
    const ParticleList list = read_particle_csv(file.string());
    r = 0.0;
    double r_min_file = INFINITY;
    for (const auto& row : list.rows) {
      r += row.radius;
      if (!row.fixed) r_min_file = std::min(r_min_file, row.radius);
    }
    r /= static_cast<double>(list.rows.size());
    r_min = c.get_bool("pour.enabled") ? std::min(r_min, r_min_file) : r_min_file;
  } else if (c.get_string("particles.radius_distribution") == "list") {
    const auto& l = c.get_list("particles.radius_list");
    if (!l.empty()) {
      r = 0.0;
      for (double x : l) r += x;
      r /= static_cast<double>(l.size());
    }
  }
  if (c.species().size() > 1) {
    // several species: the reference radius (the skin, `wetdem info`) is their mean, by number
    double sum = 0.0, weight = 0.0;
    for (const SpeciesModel& a : resolve_species(c)) {
      sum += a.fraction * a.radius;
      weight += a.fraction;
    }
    r = sum / weight;
  }
  const double mp = density * sphere_volume(r);
  const double y_p = c.get_float("particles.youngs_modulus");
  const double nu_p = c.get_float("particles.poisson_ratio");
  const double y_w = c.get_float("particle_wall.youngs_modulus");
  const double nu_w = c.get_float("particle_wall.poisson_ratio");
  m.particle_particle =
      resolve_contact(c, "particle_particle", effective_youngs_modulus(y_p, nu_p, y_p, nu_p),
                      effective_shear_modulus(y_p, nu_p, y_p, nu_p), 0.5 * r, 0.5 * mp);
  m.particle_wall =
      resolve_contact(c, "particle_wall", effective_youngs_modulus(y_p, nu_p, y_w, nu_w),
                      effective_shear_modulus(y_p, nu_p, y_w, nu_w), r, mp);

  // several species: the parameters of each pair of them and of each at the walls (the mixing
  // rules of scene/species.hpp); the pass's flags are on where any type has them
  m.species = resolve_species(c);
  check_species_pairs(c);
  const std::size_t n_species = m.species.size();
  if (n_species > 1) {
    for (const SpeciesModel& a : m.species)
      if (a.friction_dynamic > a.friction_static)
        throw InputError(fmt::format(
            "species '{}': friction_dynamic = {} must not exceed its friction_static = {} "
            "(allowed: [0, {}])",
            a.name, a.friction_dynamic, a.friction_static, a.friction_static));
    bool rolling = false;
    for (const SpeciesModel& a : m.species)
      for (const SpeciesModel& b : m.species) {
        using namespace mixing;
        const SpeciesPairSpec* own = species_pair_of(c, a.name, b.name);
        auto value = [&](const std::string& key, double mixed) {
          return own != nullptr && own->values.count(key) ? own->values.at(key) : mixed;
        };
        const PairMaterial pm{
            value("restitution", geometric_mean(a.restitution, b.restitution)),
            value("friction_static", geometric_mean(a.friction_static, b.friction_static)),
            value("friction_dynamic", geometric_mean(a.friction_dynamic, b.friction_dynamic)),
            value("rolling_friction", geometric_mean(a.rolling_friction, b.rolling_friction))};
        m.species_pairs.push_back(resolve_contact(
            c, "particle_particle",
            effective_youngs_modulus(a.youngs_modulus, a.poisson_ratio, b.youngs_modulus,
                                     b.poisson_ratio),
            effective_shear_modulus(a.youngs_modulus, a.poisson_ratio, b.youngs_modulus,
                                    b.poisson_ratio),
            reduced(a.radius, b.radius), reduced(species_mass(a), species_mass(b)), &pm));
        rolling = rolling || m.species_pairs.back().rolling;
      }
    for (const SpeciesModel& a : m.species)
      m.species_walls.push_back(
          resolve_contact(c, "particle_wall",
                          effective_youngs_modulus(a.youngs_modulus, a.poisson_ratio, y_w, nu_w),
                          effective_shear_modulus(a.youngs_modulus, a.poisson_ratio, y_w, nu_w),
                          a.radius, species_mass(a)));
    // (every type computes the rolling springs where any has them, so that the portable and the
    // vector kernels agree on a type whose mu_r is 0)
    m.particle_particle.rolling = rolling;
    for (ContactParams& t : m.species_pairs) t.rolling = rolling;
  }

  auto& d = m.derived;
  d.particle_mass = mp;
  d.particle_radius = r;
  // k, gamma and t_c of a contact type for the reference pair (r*, m*) at the characteristic
  // speed, by its law (Law::reference: the linear law's constants; Hertz-Mindlin's at the
  // impact's largest overlap, and its collision time at that speed)
  auto derive = [&](const ContactParams& p, const std::string& sec, double r_star, double m_star,
                    double& k, double& gamma, double& tc) {
    const double v = c.get_float(sec + ".characteristic_speed");
    visit_contact_law(p.law, p.laws,
                      [&](const auto& law) { law.reference(m_star, r_star, v, k, gamma, tc); });
  };
  derive(m.particle_particle, "particle_particle", 0.5 * r, 0.5 * mp, d.stiffness_pp, d.damping_pp,
         d.collision_time_pp);
  derive(m.particle_wall, "particle_wall", r, mp, d.stiffness_pw, d.damping_pw,
         d.collision_time_pw);
  if (n_species > 1) {
    // the first species' pair for k and gamma; the shortest collision time of all types
    DerivedNumbers t;  // (k, gamma, t_c of one type)
    for (std::size_t a = 0; a < n_species; ++a) {
      const SpeciesModel& sa = m.species[a];
      for (std::size_t b = 0; b < n_species; ++b) {
        const SpeciesModel& sb = m.species[b];
        derive(m.species_pairs[n_species * a + b], "particle_particle",
               mixing::reduced(sa.radius, sb.radius),
               mixing::reduced(species_mass(sa), species_mass(sb)), t.stiffness_pp, t.damping_pp,
               t.collision_time_pp);
        if (a == 0 && b == 0) {
          d.stiffness_pp = t.stiffness_pp;
          d.damping_pp = t.damping_pp;
          d.collision_time_pp = t.collision_time_pp;
        }
        d.collision_time_pp = std::min(d.collision_time_pp, t.collision_time_pp);
      }
      derive(m.species_walls[a], "particle_wall", sa.radius, species_mass(sa), t.stiffness_pp,
             t.damping_pp, t.collision_time_pp);
      if (a == 0) {
        d.stiffness_pw = t.stiffness_pp;
        d.damping_pw = t.damping_pp;
        d.collision_time_pw = t.collision_time_pp;
      }
      d.collision_time_pw = std::min(d.collision_time_pw, t.collision_time_pp);
    }
  }
  d.contact_law_pp = contact_law_name(m.particle_particle.law);
  d.contact_law_pw = contact_law_name(m.particle_wall.law);
  const double tc = std::min(d.collision_time_pp, d.collision_time_pw);
  d.dt_over_tc = m.dt / tc;
  if (!std::isfinite(tc))
    throw InputError(
        "the contact is over-damped (no collision time): lower particle_particle.damping or "
        "particle_wall.damping, or raise the restitution");
  if (m.dt >= 0.5 * tc)
    throw InputError(fmt::format(
        "simulation.time_step = {:.4g} s is >= t_c/2 = {:.4g} s (t_c = {:.4g} s, the shortest "
        "collision time: particle-particle {:.4g} s, particle-wall {:.4g} s); the run would blow "
        "up. Allowed: (0, {:.4g}) s; 0.3 t_c = {:.3g} s is a good choice",
        m.dt, 0.5 * tc, tc, d.collision_time_pp, d.collision_time_pw, 0.5 * tc, 0.3 * tc));
  if (m.dt > 0.4 * tc)
    m.warnings.push_back(fmt::format(
        "simulation.time_step = {:.4g} s is above 0.4 t_c = {:.4g} s (t_c = {:.4g} s): the thesis "
        "found the angle of repose converged only below about 0.42 t_c",
        m.dt, 0.4 * tc, tc));

  // liquid
  auto& liq = m.liquid;
  liq.enabled = c.get_bool("liquid.enabled");
  liq.surface_tension = c.get_float("liquid.surface_tension");
  liq.contact_angle = radians(c.get_float("liquid.contact_angle"));
  {
    const std::vector<std::string> laws = bridge_law_names();
    const std::string law = c.get_string("liquid.bridge_law");
    liq.bridge_law = law;
    liq.pair_law = pair_bridge_law(
        static_cast<std::uint8_t>(std::find(laws.begin(), laws.end(), law) - laws.begin()),
        liq.surface_tension, liq.contact_angle);
  }
  liq.beta = c.get_float("liquid.beta");
  liq.max_bridge_volume = c.get_float("liquid.max_bridge_volume");
  {
    const std::vector<std::string> rules = migration_rule_names();
    const std::string rule = c.get_string("liquid.migration_rule");
    liq.migration_rule = rule;
    liq.migration.kind =
        static_cast<std::uint8_t>(std::find(rules.begin(), rules.end(), rule) - rules.begin());
  }
  liq.migration.distribution_coefficient = c.get_float("liquid.distribution_coefficient");
  liq.migration.count_empty_contacts = c.get_bool("liquid.count_empty_contacts");
  liq.viscosity = c.get_float("liquid.viscosity");
  liq.lubrication = c.get_bool("liquid.lubrication");
  // The wall bridge's alpha scales a pair bridge's F_c (liquid.wall_bridge_reference = "pair")
  // or the sphere-plane bridge's 2 F_c ("sphere_plane", MercuryDPM's reading of the thesis' alpha:
  // alpha there is 2 alpha here, the same bits).
  const bool sphere_plane = c.get_string("liquid.wall_bridge_reference") == "sphere_plane";
  auto wall_law = [&](double alpha, const std::string& key) {
    if (sphere_plane && alpha > 1.0)
      throw InputError(fmt::format(
          "{} = {} with liquid.wall_bridge_reference = \"sphere_plane\" is not allowed "
          "(allowed: [0, 1]): alpha scales the sphere-plane bridge's 2 F_c, the strongest a "
          "wall bridge can be",
          key, alpha));
    const double a = sphere_plane ? 2.0 * alpha : alpha;
    // F_max,wall = a 2 pi r_p gamma cos(theta) at r = 2 r_p (liquid/bridge_laws.hpp)
    return wall_bridge_law(liq.pair_law.kind, liq.surface_tension, liq.contact_angle, a);
  };

  // geometry
  m.drum.enabled = c.get_bool("drum.enabled");
  if (m.drum.enabled) {
    m.drum.radius = 0.5 * c.get_float("drum.diameter");
    m.drum.length = c.get_float("drum.length");
    m.drum.angular_speed = c.get_float("drum.rpm") * 2.0 * pi / 60.0;
    m.drum.rotation_start = c.get_float("drum.rotation_start");
    const double alpha = c.get_float("drum.bridge_force_factor");
    Wall cyl;
    cyl.name = "cylinder";
    cyl.shape = WallShape::CylinderInner;
    cyl.point = {0, 0, 0};
    cyl.normal = {0, 0, 1};
    cyl.radius = m.drum.radius;
    cyl.bridges = c.get_bool("drum.cylinder_bridges");
    Wall front;
    front.name = "front_plate";
    front.point = {0, 0, 0};
    front.normal = {0, 0, 1};
    front.bridges = c.get_bool("drum.plate_bridges");
    Wall back = front;
    back.name = "back_plate";
    back.point = {0, 0, m.drum.length};
    back.normal = {0, 0, -1};
    const bool plates = c.get_bool("drum.end_plates"), cylinder = c.get_bool("drum.cylinder");
    for (Wall* w : {&cyl, &front, &back}) {
      if (!plates && w != &cyl) continue;
      if (!cylinder && w == &cyl) continue;
      w->turns_with_drum = true;
      w->bridge_force_factor = alpha;
      w->bridge_law = wall_law(alpha, "drum.bridge_force_factor");
      m.walls.push_back(*w);
    }
    if (std::fabs(m.gravity.z) > 1e-12 * norm(m.gravity))
      m.warnings.push_back("simulation.gravity has a component along the drum axis z");
  } else if (c.get_string("particles.source") == "drum_grid") {
    throw InputError(
        "particles.source = \"drum_grid\" needs drum.enabled = true; for a generic scene set "
        "particles.source = \"file\" and give particles.file");
  }
  for (const auto& ws : c.walls()) {
    Wall w;
    w.name = ws.name;
    w.shape = ws.type == "cylinder"  ? WallShape::CylinderInner
              : ws.type == "orifice" ? WallShape::Orifice
              : ws.type == "cone"    ? WallShape::Cone
              : ws.type == "box"     ? WallShape::Box
              : ws.type == "mesh"    ? WallShape::Mesh
                                     : WallShape::Plane;
    w.half_angle = radians(ws.angle);
    w.half_size = 0.5 * ws.size;
    w.point = ws.point;
    w.normal = (1.0 / norm(ws.normal)) * ws.normal;
    w.radius = ws.radius;
    w.velocity = ws.velocity;
    w.angular_velocity = ws.angular_velocity;
    w.motion.velocity = ws.motion_velocity;
    w.motion.amplitude = ws.motion_amplitude;
    w.motion.frequency = ws.motion_frequency;
    w.motion.start = ws.motion_start;
    w.motion.end = ws.motion_end;
    w.motion.axis =
        norm(ws.motion_axis) > 0.0 ? (1.0 / norm(ws.motion_axis)) * ws.motion_axis : Vec3{0, 0, 1};
    w.motion.angular_velocity = ws.motion_angular_velocity;
    w.motion.angle_amplitude = radians(ws.motion_angle_amplitude);
    if (!ws.motion_table.empty()) {
      std::filesystem::path file = ws.motion_table;
      if (file.is_relative()) file = std::filesystem::path(c.base_dir()) / file;
      auto table = std::make_shared<const MotionTable>(read_motion_table(file.string()));
      if (table->turns() && ws.type != "mesh")
        throw InputError(fmt::format(
            "wall '{}' is a {}: its motion_table '{}' turns it (an angle column that is not 0), "
            "and only a mesh's geometry turns",
            ws.name, ws.type, ws.motion_table));
      if (table->turns() && norm2(ws.angular_velocity) > 0.0)
        throw InputError(fmt::format(
            "wall '{}' turns (its motion_table's angles) and has an angular_velocity: a turning "
            "mesh's surface moves with its turn; leave angular_velocity out",
            ws.name));
      w.motion.table = std::move(table);
    }
    w.turns_with_drum = ws.turns_with_drum;
    if (ws.servo_force > 0.0) {
      w.servo.force = ws.servo_force;
      w.servo.axis = (1.0 / norm(ws.servo_axis)) * ws.servo_axis;
      w.servo.max_speed = ws.servo_max_speed;
      w.servo.gain = ws.servo_gain;  // (0: set below, from the stiffness and the time step)
    }
    if (ws.turns_with_drum && !m.drum.enabled)
      throw InputError(fmt::format(
          "wall '{}' has turns_with_drum = true, but the case has no drum (drum.enabled = false)",
          ws.name));
    w.bridges = ws.bridges;
    w.bridge_force_factor = ws.bridge_force_factor;
    w.bridge_law = wall_law(ws.bridge_force_factor, "wall." + ws.name + ".bridge_force_factor");
    if (w.shape == WallShape::Mesh) {
      w.mesh = std::make_shared<const MeshWallGeometry>(
          mesh_wall_of(c, ws, r, liq.enabled && ws.bridges ? &w.bridge_law : nullptr, m));
      w.point = ws.turns_with_drum ? Vec3{} : ws.point_given ? ws.point : ws.translate;
      w.normal = {};
      w.posed = w.motion.moves() || w.turns_with_drum;
    }
    w.home = w.point;
    w.home_velocity = w.velocity;
    m.walls.push_back(w);
  }
  if (!liq.enabled)
    for (auto& w : m.walls) w.bridges = false;
  check_outlets(c, m, r_min);
  check_steady(c, m);
  m.periodic = build_periodic_box(c, m);
  auto& out = m.outflow;
  out.enabled = c.get_bool("outflow.enabled");
  if (out.enabled) {
    out.lower = c.get_vec3("outflow.lower");
    out.upper = c.get_vec3("outflow.upper");
    out.reinsert = c.get_bool("outflow.reinsert");
    out.reinsert_lower = c.get_vec3("outflow.reinsert_lower");
    out.reinsert_upper = c.get_vec3("outflow.reinsert_upper");
    out.reinsert_velocity = c.get_vec3("outflow.reinsert_velocity");
    out.seed = static_cast<std::uint64_t>(c.get_int("simulation.seed"));
    auto check_box = [](const char* lower, const char* upper, const Vec3& lo, const Vec3& hi) {
      for (int a = 0; a < 3; ++a)
        if (!((&hi.x)[a] > (&lo.x)[a]))
          throw InputError(
              fmt::format("{1}.{2} must exceed {0}.{2} (the box); got lower {3} m, upper {4} m",
                          lower, upper, static_cast<char>('x' + a), (&lo.x)[a], (&hi.x)[a]));
    };
    check_box("outflow.lower", "outflow.upper", out.lower, out.upper);
    if (out.reinsert)
      check_box("outflow.reinsert_lower", "outflow.reinsert_upper", out.reinsert_lower,
                out.reinsert_upper);
  }
  auto& pour = m.pour;
  pour.enabled = c.get_bool("pour.enabled");
  if (pour.enabled) {
    if (m.drum.enabled)
      throw InputError("pour.enabled is for generic scenes; set drum.enabled = false");
    pour.lower = c.get_vec3("pour.lower");
    pour.upper = c.get_vec3("pour.upper");
    for (int a = 0; a < 3; ++a)
      if (!((&pour.upper.x)[a] > (&pour.lower.x)[a]))
        throw InputError(fmt::format(
            "pour.enabled needs pour.upper.{0} > pour.lower.{0} (the box); got lower {1} m, "
            "upper {2} m",
            static_cast<char>('x' + a), (&pour.lower.x)[a], (&pour.upper.x)[a]));
    pour.velocity = c.get_vec3("pour.velocity");
    pour.rate = c.get_float("pour.rate");
    pour.start = c.get_float("pour.start");
    pour.count = static_cast<std::uint64_t>(c.get_int("pour.count"));
    if (pour.count == 0)
      throw InputError("pour.enabled needs pour.count > 0 (how many particles to pour)");
    pour.density = c.get_float("particles.density");
    pour.distribution = c.get_string("particles.radius_distribution");
    pour.radius = c.get_float("particles.radius");
    pour.radius_std = c.get_float("particles.radius_std");
    pour.radius_list = c.get_list("particles.radius_list");
    pour.seed = static_cast<std::uint64_t>(c.get_int("simulation.seed"));
    check_radius_distribution(c, "pour.enabled");
    // the film of a poured particle: its share of liquid.total_volume (film_share)
    pour.film_volume =
        liq.enabled ? film_share(c, initial_sharing_count(c, c.get_float("particles.density")))
                    : 0.0;
  }

  // several species: the bridges of each pair of them and of each at every wall, with their
  // contact angles (scene/species.hpp: the mean cosine of a pair; a wall bridge the species')
  if (m.species.size() > 1 && liq.enabled) {
    for (const SpeciesModel& a : m.species)
      for (const SpeciesModel& b : m.species) {
        const SpeciesPairSpec* own = species_pair_of(c, a.name, b.name);
        const double theta = own != nullptr && own->values.count("contact_angle")
                                 ? radians(own->values.at("contact_angle"))
                                 : mixing::contact_angle(a.contact_angle, b.contact_angle);
        liq.species_pair_laws.push_back(
            pair_bridge_law(liq.pair_law.kind, liq.surface_tension, theta));
      }
    for (const SpeciesModel& a : m.species)
      for (const Wall& w : m.walls)
        liq.species_wall_laws.push_back(
            wall_bridge_law(liq.pair_law.kind, liq.surface_tension, a.contact_angle,
                            sphere_plane ? 2.0 * w.bridge_force_factor : w.bridge_force_factor));
  }

  m.skin = c.get_float("neighbor.skin") * 2.0 * r;
  // Moving walls: the list is built every `wall_rebuild_every` steps, so that no wall moves more
  // than half the skin between two builds (the Verlet list's bound for a particle, here for a
  // wall: together at most the skin); a step count, so a resumed run builds at the same steps.
  m.wall_rebuild_every = 0;
  // (a turning mesh: its farthest vertex from the pivot sets its top speed)
  for (Wall& w : m.walls) {
    const bool drum_mesh = w.turns_with_drum && w.shape == WallShape::Mesh;
    if (w.servo.on()) {
      // the default gain: a time constant of 20 steps against one particle-wall contact
      const double k = m.particle_wall.stiffness > 0.0 ? m.particle_wall.stiffness : 1e6;
      if (!(w.servo.gain > 0.0)) w.servo.gain = 0.05 / (k * m.dt);
      w.posed = w.shape == WallShape::Mesh;
    }
    if (!w.motion.moves() && !drum_mesh && !w.servo.on()) continue;
    double arm = 0.0;
    const Vec3 axis = drum_mesh ? Vec3{0, 0, 1} : w.motion.axis;
    if (w.shape == WallShape::Mesh)
      for (const Vec3& v : w.mesh->mesh.vertices) {
        const Vec3 from_pivot = v - w.home;
        arm = std::max(arm, norm(from_pivot - dot(from_pivot, axis) * axis));
      }
    const double top_speed = drum_mesh      ? m.drum.angular_speed * arm
                             : w.servo.on() ? w.servo.max_speed
                                            : w.motion.top_speed(arm);
    w.top_speed = top_speed;
    const double per_step = top_speed * m.dt;
    if (!(per_step > 0.0)) continue;
    const double every = std::floor(0.5 * m.skin / per_step);
    if (!(every >= 1.0))
      throw InputError(fmt::format(
          "wall '{}' moves up to {:.4g} m/s: {:.4g} m a step, more than half of neighbor.skin "
          "({:.4g} m); allowed: at most skin / (2 dt) = {:.4g} m/s (a larger neighbor.skin, a "
          "smaller time step or a slower motion)",
          w.name, top_speed, per_step, m.skin, 0.5 * m.skin / m.dt));
    const auto steps = static_cast<std::uint64_t>(std::min(every, 1e9));
    m.wall_rebuild_every =
        m.wall_rebuild_every == 0 ? steps : std::min(m.wall_rebuild_every, steps);
  }
  m.sort_interval =
      static_cast<int>(std::min<std::int64_t>(c.get_int("neighbor.sort_interval"), 1 << 30));
  m.sort_order =
      c.get_string("neighbor.sort_order") == "morton" ? SortOrder::Morton : SortOrder::Cells;

  // derived numbers of the thesis
  const double g = norm(m.gravity);
  d.froude =
      m.drum.enabled && g > 0
          ? std::sqrt(m.drum.angular_speed * m.drum.angular_speed * 2.0 * m.drum.radius / (2.0 * g))
          : 0.0;
  d.neighbour_range = m.skin;
  const double cos_t =
      liq.pair_law.force_per_radius / (2.0 * pi * std::max(liq.surface_tension, 1e-300));
  d.v_max = liq.v_max(r);
  // (Willett's and Rabinovich's F at contact; the others' of a bridge of V_max)
  d.capillary_force_max =
      visit_bridge_law(liq.pair_law.kind, [](auto law) { return decltype(law)::angle_by_cosine; })
          ? 2.0 * pi * r * liq.surface_tension * cos_t
          : capillary_force(liq.pair_law, r, 0.0, d.v_max);
  d.rupture_distance_max = rupture_distance(liq.pair_law, d.v_max);
  d.bond = g > 0 ? 3.0 * liq.surface_tension * cos_t / (2.0 * r * r * density * g) : 0.0;
  d.capillary_number = cos_t > 0 && liq.surface_tension > 0
                           ? 2.0 * liq.viscosity / (liq.surface_tension * cos_t)
                           : INFINITY;
  return m;
}

System build_system(const Config& c) {
  System s;
  s.model = build_model(c);
  const double density = c.get_float("particles.density");
  const std::string source = c.get_string("particles.source");
  if (source == "drum_grid") {
    std::vector<std::uint8_t> species;
    const std::vector<double> radii = draw_radii(c, density, 0, &species);
    place_in_drum(s.particles, radii, species, c, s.model, density);
  } else if (source == "file") {
    place_from_file(s.particles, c, s.model, density);
  }
  const bool base = c.get_bool("base.enabled");
  if (base || source == "fill") {
    // (a drum may be filled at random, clear of its walls and of lifters; a rough base is a
    // chute's)
    if (s.model.drum.enabled && base)
      throw InputError(
          "base.enabled = true is for generic scenes (a chute's floor); set "
          "drum.enabled = false");
    // one engine for the scene: the base first (clear of a file's particles), then the fill
    // (clear of both); numbered: a file's particles, the fill, the base
    Random rng(static_cast<std::uint64_t>(c.get_int("simulation.seed")));
    PlacementScene scene;
    scene.position = s.particles.position;
    scene.radius = s.particles.radius;
    scene.box = s.model.periodic;
    std::uint32_t next_id = 0;
    for (const std::uint32_t id : s.particles.id) next_id = std::max(next_id, id + 1);
    Particles layer, filled;
    if (base) layer = place_rough_base(scene, c, density, rng, 0);
    if (source == "fill") filled = place_by_fill(scene, c, s.model, density, rng, next_id);
    for (std::size_t k = 0; k < layer.size(); ++k)
      layer.id[k] = next_id + static_cast<std::uint32_t>(filled.size() + k);
    append(s.particles, filled);
    append(s.particles, layer);
  }
  check_periods(s.particles, s.model);
  auto& d = s.model.derived;
  const std::size_t n = s.particles.size();
  double volume = 0.0, film = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    volume += sphere_volume(s.particles.radius[i]);
    film += s.particles.film_volume[i];
  }
  d.film_volume_initial = n ? film / static_cast<double>(n) : 0.0;
  d.liquid_initial = film;
  d.liquid_poured = s.model.pour.enabled
                        ? static_cast<double>(s.model.pour.count) * s.model.pour.film_volume
                        : 0.0;
  if (s.model.drum.enabled) {
    const double area = volume / (c.get_float("drum.packing_fraction") * s.model.drum.length);
    d.fill_height = segment_height(s.model.drum.radius,
                                   std::min(area, pi * s.model.drum.radius * s.model.drum.radius));
  }
  return s;
}

}  // namespace wetdem
