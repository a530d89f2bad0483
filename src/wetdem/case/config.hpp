// The case file: a schema of every key (type, default, unit, allowed range, meaning), a parsed set
// of values checked against it, and the writer that prints it back (commented for `wetdem config`,
// resolved for a run's case.toml). This is the only code that touches strings of the case.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

using ConfigValue =
    std::variant<double, std::int64_t, bool, std::string, Vec3, std::vector<double>>;

enum class KeyType { Float, Integer, Boolean, String, Vector, FloatList };

struct KeySpec {
  std::string key;  // "section.name"
  KeyType type;
  ConfigValue default_value;
  std::string unit;  // "s", "m", "-", ...
  std::string doc;
  double min = -INFINITY, max = INFINITY;   // allowed range for numbers (and list entries)
  bool min_open = false, max_open = false;  // true: bound excluded
  std::vector<std::string> choices;         // allowed strings, empty = any
};

// Every key of a case file, in the order `wetdem config` prints them.
const std::vector<KeySpec>& case_schema();
const KeySpec* find_key(const std::string& key);
// The schema key closest to `key` (edit distance), for "did you mean" messages.
std::string nearest_key(const std::string& key);
// Whether `key` names a key of a wall by the wall's name, wall.NAME.KEY (--set and study axes:
// wall.floor.radius); the wall itself is looked up when the key is set.
bool is_wall_key(const std::string& key);
// Whether `key` names a key of a species by its name, species.NAME.KEY (--set and study axes:
// species.clean.contact_angle); the species itself is looked up when the key is set.
bool is_species_key(const std::string& key);

// One wall of a generic scene ([[wall]] in the case file).
struct WallSpec {
  std::string name;
  std::string type = "plane";         // "plane" | "cylinder" | "orifice" | "cone" | "box" |
                                      // "mesh"
  Vec3 point;                         // plane: a point on it; cylinder: a point on the axis;
                                      // orifice: the hole's centre; cone: its apex; box: its
                                      // centre; mesh: the centre of angular_velocity (default:
                                      // translate) [m]
  bool point_given = false;           // `point` was set (a mesh's defaults to translate)
  Vec3 normal{0, 1, 0};               // plane: normal into the domain; cylinder, cone: axis [-]
  double radius = 0.0;                // cylinder inner radius; orifice: the hole's; cone: the
                                      // outlet's (the cone starts there) [m]
  double angle = 0.0;                 // cone: half-opening angle [deg]
  Vec3 size;                          // box: edge lengths along x, y, z [m]
  Vec3 velocity;                      // surface velocity [m/s]
  Vec3 angular_velocity;              // surface rotation rate about `point` [rad/s]
  bool bridges = false;               // may capillary bridges form with this wall
  double bridge_force_factor = 0.25;  // alpha [-]
  // mesh (walls/mesh_wall.hpp): the STL file (relative paths from the case file's directory)
  // and its placement x = R(rotation_axis, rotation_angle) (scale x_file) + translate
  std::string file;
  double scale = 1.0;           // metres per file unit [m]
  Vec3 translate;               // [m]
  Vec3 rotation_axis{0, 0, 1};  // [-]
  double rotation_angle = 0.0;  // right-handed about rotation_axis [deg]
  bool closed = false;          // refuse a mesh with open edges (a vessel, a solid body)
  // faces whose normals differ by less than this across an edge are one smooth surface (a
  // faceted cylinder): of their face contacts the deepest is kept [deg]; 0: every face its own
  double smooth_angle = 0.0;
  // a prescribed translation of the geometry (walls/wall_motion.hpp): velocity, oscillation
  // amplitude and frequency, from motion_start to motion_end [m/s, m, Hz, s, s]
  Vec3 motion_velocity, motion_amplitude;
  double motion_frequency = 0.0, motion_start = 0.0;
  double motion_end = std::numeric_limits<double>::infinity();
  // a mesh's turn about motion_axis through `point`: a constant rate and an oscillation's
  // amplitude at motion_frequency [rad/s, deg]
  std::string motion_table;  // a CSV of times, displacements (and a mesh's angles)
  Vec3 motion_axis{0, 0, 1};
  double motion_angular_velocity = 0.0, motion_angle_amplitude = 0.0;
  // a drum wall: turns with the drum schedule about z through the origin (a mesh: its geometry)
  bool turns_with_drum = false;
  // a servo wall (walls/wall_motion.hpp, WallServo): the force to hold, the axis it advances
  // along, its top speed and the controller's gain (0: 0.05 / (k_pw dt), k_pw the particle-wall
  // stiffness) [N, -, m/s, m/(s N)]
  double servo_force = 0.0;
  Vec3 servo_axis{0, -1, 0};
  double servo_max_speed = 0.0, servo_gain = 0.0;
};

// One species of particles ([[species]] in the case file; scene/species.hpp). A key left out
// takes the case's value: the material of particles.*, particle_particle.restitution and
// friction_*, liquid.contact_angle.
struct SpeciesSpec {
  std::string name;
  // key -> value in SI units (angles in degrees, as written): density, youngs_modulus,
  // poisson_ratio, radius, radius_std, fraction, restitution, friction_static,
  // friction_dynamic, rolling_friction, contact_angle
  std::map<std::string, double> values;
  // the value of `key`, or the case's key `fallback` where the species does not set it
  double get(const std::string& key, double fallback) const {
    const auto it = values.find(key);
    return it == values.end() ? fallback : it->second;
  }
};

// Explicit numbers for one pair of species ([[species_pair]]: species = ["a", "b"]), in place of
// the mixing rules' (scene/species.hpp): restitution, friction_static, friction_dynamic,
// rolling_friction, contact_angle (degrees), each optional.
struct SpeciesPairSpec {
  std::string a, b;
  std::map<std::string, double> values;
  std::string origin;  // where it was given, for the messages of setup's checks
};

// The keys a [[species]] table may have besides `name`, each with the case key whose range and
// unit it takes (and whose value it defaults to; fraction: "", default 1).
const std::vector<std::pair<std::string, std::string>>& species_keys();

class Config {
 public:
  // The built-in default case (the thesis' drum, Table 1, 25 RPM, wet case 4).
  Config();
  // Reads a case file on top of the defaults; throws InputError naming file, key, value, range.
  static Config from_file(const std::string& path);
  static Config from_string(const std::string& text, const std::string& origin = "<string>");
  // Applies `key=value` (value in TOML syntax; a bare word is taken as a string).
  void set(const std::string& assignment);

  double get_float(const std::string& key) const;
  std::int64_t get_int(const std::string& key) const;
  bool get_bool(const std::string& key) const;
  const std::string& get_string(const std::string& key) const;
  Vec3 get_vec3(const std::string& key) const;
  const std::vector<double>& get_list(const std::string& key) const;
  const std::vector<WallSpec>& walls() const { return walls_; }
  const std::vector<SpeciesSpec>& species() const { return species_; }
  const std::vector<SpeciesPairSpec>& species_pairs() const { return species_pairs_; }
  // Keys the user gave (not defaults).
  bool is_set(const std::string& key) const;

  // Writes the case as TOML. With comments: every key documented (unit, range, meaning).
  void write(std::ostream& os, bool with_comments) const;
  std::string to_string(bool with_comments) const;
  // The directory relative paths in the case are taken from.
  const std::string& base_dir() const { return base_dir_; }

 private:
  void merge_toml(const void* table, const std::string& origin);
  void set_wall_key(const std::string& key, const std::string& value);
  void set_species_key(const std::string& key, const std::string& value);
  void assign(const KeySpec& spec, const void* node, const std::string& origin);
  std::map<std::string, ConfigValue> values_;
  std::map<std::string, bool> user_set_;
  std::vector<WallSpec> walls_;
  std::vector<SpeciesSpec> species_;
  std::vector<SpeciesPairSpec> species_pairs_;
  std::string base_dir_ = ".";
};

}  // namespace wetdem
