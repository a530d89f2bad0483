#include "wetdem/io/particle_csv.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "wetdem/core/error.hpp"

namespace wetdem {

namespace {
constexpr double max_coordinate = 1e6;  // [m]
std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}
}  // namespace

ParticleList parse_particle_csv(const std::string& text, const std::string& origin) {
  static const std::vector<std::string> known = {"id",     "x",           "y",     "z",      "vx",
                                                 "vy",     "vz",          "wx",    "wy",     "wz",
                                                 "radius", "film_volume", "fixed", "species"};
  std::istringstream in(text);
  std::string line;
  std::size_t line_no = 0;
  std::map<std::string, std::size_t> column;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    header = split(t);
    break;
  }
  if (header.empty())
    throw InputError(fmt::format("{}: empty particle list (no header line)", origin));
  for (std::size_t c = 0; c < header.size(); ++c) {
    bool ok = false;
    for (const auto& k : known) ok = ok || header[c] == k;
    if (!ok)
      throw InputError(fmt::format(
          "{}:{}: unknown column '{}'; the columns are id,x,y,z,vx,vy,vz,wx,wy,wz,radius and "
          "optionally film_volume, fixed and species",
          origin, line_no, header[c]));
    if (column.count(header[c]))
      throw InputError(fmt::format("{}:{}: column '{}' appears twice", origin, line_no, header[c]));
    column[header[c]] = c;
  }
  for (const char* req : {"id", "x", "y", "z", "radius"})
    if (!column.count(req))
      throw InputError(
          fmt::format("{}:{}: the required column '{}' is missing", origin, line_no, req));

  ParticleList list;
  list.has_film = column.count("film_volume") > 0;
  list.has_species = column.count("species") > 0;
  std::set<std::uint32_t> ids;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto cells = split(t);
    if (cells.size() != header.size())
      throw InputError(fmt::format("{}:{}: {} values, but the header has {} columns", origin,
                                   line_no, cells.size(), header.size()));
    auto value = [&](const char* name, double def) {
      const auto it = column.find(name);
      if (it == column.end()) return def;
      const std::string& s = cells[it->second];
      double v = 0.0;
      const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
      if (res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v))
        throw InputError(fmt::format("{}:{}: column '{}' = '{}' is not a finite number", origin,
                                     line_no, name, s));
      return v;
    };
    ParticleRow r;
    const double idv = value("id", 0);
    if (idv < 0 || idv > 4.0e9 || idv != std::floor(idv))
      throw InputError(
          fmt::format("{}:{}: id = {} must be an integer in [0, 4e9]", origin, line_no, idv));
    r.id = static_cast<std::uint32_t>(idv);
    if (!ids.insert(r.id).second)
      throw InputError(fmt::format("{}:{}: id {} appears twice", origin, line_no, r.id));
    r.position = {value("x", 0), value("y", 0), value("z", 0)};
    // far beyond any scene, and the neighbour grid cannot span it (a list spanning +-1e308 m
    // made the linked-cell grid loop forever)
    for (const auto& [name, x] : {std::pair<const char*, double>{"x", r.position.x},
                                  {"y", r.position.y},
                                  {"z", r.position.z}})
      if (std::fabs(x) > max_coordinate)
        throw InputError(fmt::format("{}:{}: {} = {} m is outside [-{:g}, {:g}] m", origin, line_no,
                                     name, x, max_coordinate, max_coordinate));
    r.velocity = {value("vx", 0), value("vy", 0), value("vz", 0)};
    r.angular_velocity = {value("wx", 0), value("wy", 0), value("wz", 0)};
    r.radius = value("radius", 0);
    if (!(r.radius > 0.0) || r.radius > 1.0)
      throw InputError(
          fmt::format("{}:{}: radius = {} m must be in (0, 1] m", origin, line_no, r.radius));
    r.film_volume = value("film_volume", 0);
    if (r.film_volume < 0.0)
      throw InputError(
          fmt::format("{}:{}: film_volume = {} m^3 must be >= 0", origin, line_no, r.film_volume));
    const double fixed = value("fixed", 0);
    if (fixed != 0.0 && fixed != 1.0)
      throw InputError(fmt::format("{}:{}: fixed = {} must be 0 or 1 (1: the particle never moves)",
                                   origin, line_no, fixed));
    r.fixed = fixed == 1.0;
    const double species = value("species", 0);
    if (!(species >= 0.0 && species <= 254.0 && species == std::floor(species)))
      throw InputError(fmt::format(
          "{}:{}: species = {} is not allowed (allowed: 0, 1, ... 254, the index of the "
          "particle's [[species]] in the case file)",
          origin, line_no, species));
    r.species = static_cast<std::uint32_t>(species);
    if (r.fixed && !(r.velocity == Vec3{} && r.angular_velocity == Vec3{}))
      throw InputError(fmt::format(
          "{}:{}: particle {} is fixed (fixed = 1) but has a velocity or angular velocity; a "
          "fixed particle never moves: give vx, vy, vz, wx, wy, wz = 0",
          origin, line_no, r.id));
    list.rows.push_back(r);
  }
  if (list.rows.empty())
    throw InputError(fmt::format("{}: the particle list has no particles", origin));
  return list;
}

ParticleList read_particle_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("cannot read the particle list '{}'", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_particle_csv(ss.str(), path);
}

}  // namespace wetdem
