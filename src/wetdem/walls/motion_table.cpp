#include "wetdem/walls/motion_table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "wetdem/core/constants.hpp"
#include "wetdem/core/error.hpp"

namespace wetdem {

namespace {
std::vector<std::string> fields_of(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) {
    const auto b = f.find_first_not_of(" \t\r"), e = f.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : f.substr(b, e - b + 1));
  }
  return out;
}
}  // namespace

MotionTable read_motion_table(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw InputError(fmt::format("motion table '{}' cannot be read (allowed: a CSV file with the "
                                 "header time,x,y,z or time,x,y,z,angle)",
                                 path));
  MotionTable t;
  t.file = path;
  std::string line;
  std::size_t number = 0, width = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::vector<std::string> f = fields_of(line);
    if (width == 0) {  // the header
      const bool plain = f == std::vector<std::string>{"time", "x", "y", "z"};
      const bool turning = f == std::vector<std::string>{"time", "x", "y", "z", "angle"};
      if (!plain && !turning)
        throw InputError(fmt::format(
            "motion table '{}' line {}: the header is \"{}\" (allowed: time,x,y,z or "
            "time,x,y,z,angle)",
            path, number, line));
      width = f.size();
      continue;
    }
    if (f.size() != width)
      throw InputError(fmt::format("motion table '{}' line {}: {} fields, the header has {}", path,
                                   number, f.size(), width));
    double v[5] = {0, 0, 0, 0, 0};
    for (std::size_t k = 0; k < width; ++k) {
      char* end = nullptr;
      v[k] = std::strtod(f[k].c_str(), &end);
      if (f[k].empty() || end != f[k].c_str() + f[k].size() || !std::isfinite(v[k]))
        throw InputError(fmt::format(
            "motion table '{}' line {}: field {} is \"{}\" (allowed: a finite number)", path,
            number, k + 1, f[k]));
    }
    if (!t.time.empty() && !(v[0] > t.time.back()))
      throw InputError(fmt::format(
          "motion table '{}' line {}: time {} s is not after the row before's {} s (allowed: "
          "times strictly increasing)",
          path, number, v[0], t.time.back()));
    t.time.push_back(v[0]);
    t.displacement.push_back({v[1], v[2], v[3]});
    t.angle.push_back(radians(v[4]));
  }
  if (t.time.size() < 2)
    throw InputError(fmt::format(
        "motion table '{}' has {} rows (allowed: at least two, below a header time,x,y,z)", path,
        t.time.size()));
  return t;
}

}  // namespace wetdem
