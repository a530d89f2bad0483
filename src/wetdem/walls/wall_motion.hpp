// A wall's prescribed rigid translation (issue 39: a piston, a gate, a shaker): the geometry
// moves, and the contacts see its velocity. With tau = clamp(t - t_start, 0, t_end - t_start),
//   d(t) = v tau + A sin(2 pi f tau)                       (the displacement from its place)
//   u(t) = v + 2 pi f A cos(2 pi f tau)   for t_start < t < t_end, else 0   (its velocity)
// v the constant velocity, A the oscillation's amplitude (a vector), f its frequency: at rest at
// its place before t_start, and at rest where it got to after t_end. A pure function of the time,
// so a resumed run moves it as the run that never stopped.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "wetdem/core/constants.hpp"
#include "wetdem/core/vec3.hpp"

namespace wetdem {

struct WallMotion {
  Vec3 velocity;                                         // v [m/s]
  Vec3 amplitude;                                        // A [m]
  double frequency = 0.0;                                // f [Hz]
  double start = 0.0;                                    // t_start [s]
  double end = std::numeric_limits<double>::infinity();  // t_end [s]

  bool moves() const {
    return norm2(velocity) > 0.0 || (norm2(amplitude) > 0.0 && frequency > 0.0);
  }
  double tau(double t) const { return std::clamp(t - start, 0.0, end - start); }
  Vec3 displacement(double t) const {
    const double s = tau(t);
    return s * velocity + std::sin(2.0 * pi * frequency * s) * amplitude;
  }
  Vec3 velocity_at(double t) const {
    if (!(t > start && t < end)) return {};
    return velocity + (2.0 * pi * frequency * std::cos(2.0 * pi * frequency * tau(t))) * amplitude;
  }
  // the largest speed it reaches [m/s]
  double top_speed() const { return norm(velocity) + 2.0 * pi * frequency * norm(amplitude); }
};

}  // namespace wetdem
