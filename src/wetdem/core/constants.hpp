#pragma once

namespace wetdem {

inline constexpr double pi = 3.14159265358979323846;

// Degrees to radians: config files take angles in degrees, code uses radians everywhere.
constexpr double radians(double degrees) {
  return degrees * pi / 180.0;
}
constexpr double degrees(double radians_) {
  return radians_ * 180.0 / pi;
}

}  // namespace wetdem
