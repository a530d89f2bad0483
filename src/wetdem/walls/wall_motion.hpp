// A wall's prescribed rigid motion (issue 39: a piston, a gate, a shaker, a turning blade, a drum
// with lifters): the geometry moves, and the contacts see its velocity. With
// tau = clamp(t - t_start, 0, t_end - t_start),
//   d(t)   = v tau + A sin(2 pi f tau)                     (the displacement from its place)
//   u(t)   = v + 2 pi f A cos(2 pi f tau)                  (its velocity)
//   phi(t) = Omega tau + Phi sin(2 pi f tau)               (the angle turned about `axis`)
//   w(t)   = Omega + 2 pi f Phi cos(2 pi f tau)            (its angular velocity about `axis`)
// for t_start < t < t_end, u = w = 0 otherwise: v the constant velocity, A the oscillation's
// amplitude (a vector), Omega the constant rate of turn, Phi the angle's oscillation, f the
// frequency of both. A point of the wall at X (at rest, before t_start) is at
//   x(t) = c + d(t) + R(axis, phi(t)) (X - c)
// with c the wall's pivot (its `point`), and moves with u + w axis x (x - c - d). At rest at its
// place before t_start and where it got to after t_end. A pure function of the time, so a resumed
// run moves it as the run that never stopped.
// A motion may also come from a table of times (`motion_table`, a CSV file: time, x, y, z and,
// for a mesh, angle), the displacement and the angle interpolated linearly between its rows and
// held at the first row before it and at the last after it; its velocity is the slope of the
// row interval it falls in (0 outside the table). The table's motion adds to the one above.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "wetdem/core/constants.hpp"
#include "wetdem/core/vec3.hpp"

namespace wetdem {

// A rotation matrix, rows r[0..2]: R x = (r0.x, r1.x, r2.x).
struct Rotation {
  Vec3 r[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

  // Rodrigues' formula: the right-handed turn by `angle` [rad] about the unit `axis`.
  static Rotation about(const Vec3& axis, double angle) {
    const double c = std::cos(angle), s = std::sin(angle), k = 1.0 - c;
    const double x = axis.x, y = axis.y, z = axis.z;
    Rotation q;
    q.r[0] = {c + x * x * k, x * y * k - z * s, x * z * k + y * s};
    q.r[1] = {y * x * k + z * s, c + y * y * k, y * z * k - x * s};
    q.r[2] = {z * x * k - y * s, z * y * k + x * s, c + z * z * k};
    return q;
  }
  Vec3 apply(const Vec3& v) const { return {dot(r[0], v), dot(r[1], v), dot(r[2], v)}; }
  // R^T v (the inverse turn)
  Vec3 apply_inverse(const Vec3& v) const { return v.x * r[0] + v.y * r[1] + v.z * r[2]; }
};

// A motion from a table of times (walls/motion_table.cpp reads it): rows of strictly increasing
// time [s], the displacement [m] and the angle about the motion's axis [rad] there.
struct MotionTable {
  std::string file;
  std::vector<double> time, angle;
  std::vector<Vec3> displacement;

  bool turns() const {
    return std::any_of(angle.begin(), angle.end(), [](double a) { return a != 0.0; });
  }
  bool translates() const {
    return std::any_of(displacement.begin(), displacement.end(),
                       [](const Vec3& d) { return norm2(d) > 0.0; });
  }
  // the row interval [k, k + 1] that holds t (t within the table), else -1
  std::ptrdiff_t interval(double t) const {
    if (time.size() < 2 || !(t >= time.front() && t < time.back())) return -1;
    return std::upper_bound(time.begin(), time.end(), t) - time.begin() - 1;
  }
  // a column's value at t, linear between the rows, held outside them
  template <class T>
  T at(const std::vector<T>& column, double t) const {
    if (time.empty()) return T{};
    if (t <= time.front()) return column.front();
    if (t >= time.back()) return column.back();
    const auto k = static_cast<std::size_t>(interval(t));
    const double f = (t - time[k]) / (time[k + 1] - time[k]);
    return column[k] + f * (column[k + 1] - column[k]);
  }
  // a column's slope at t (0 outside the table)
  template <class T>
  T slope(const std::vector<T>& column, double t) const {
    const std::ptrdiff_t k = interval(t);
    if (k < 0) return T{};
    const auto j = static_cast<std::size_t>(k);
    return (1.0 / (time[j + 1] - time[j])) * (column[j + 1] - column[j]);
  }
  Vec3 displacement_at(double t) const { return at(displacement, t); }
  Vec3 velocity_at(double t) const { return slope(displacement, t); }
  double angle_at(double t) const { return at(angle, t); }
  double angular_velocity_at(double t) const { return slope(angle, t); }
  // the largest speed over its intervals, translation and turn apart [m/s, rad/s]
  double top_speed() const {
    double v = 0.0;
    for (std::size_t j = 0; j + 1 < time.size(); ++j)
      v = std::max(v, norm(displacement[j + 1] - displacement[j]) / (time[j + 1] - time[j]));
    return v;
  }
  double top_rate() const {
    double w = 0.0;
    for (std::size_t j = 0; j + 1 < time.size(); ++j)
      w = std::max(w, std::fabs(angle[j + 1] - angle[j]) / (time[j + 1] - time[j]));
    return w;
  }
};

struct WallMotion {
  Vec3 velocity;                                         // v [m/s]
  Vec3 amplitude;                                        // A [m]
  Vec3 axis{0, 0, 1};                                    // the unit axis of the turn [-]
  double angular_velocity = 0.0;                         // Omega [rad/s]
  double angle_amplitude = 0.0;                          // Phi [rad]
  double frequency = 0.0;                                // f [Hz]
  double start = 0.0;                                    // t_start [s]
  double end = std::numeric_limits<double>::infinity();  // t_end [s]
  std::shared_ptr<const MotionTable> table;              // (none: null)

  bool translates() const {
    return norm2(velocity) > 0.0 || (norm2(amplitude) > 0.0 && frequency > 0.0) ||
           (table && table->translates());
  }
  bool turns() const {
    return angular_velocity != 0.0 || (angle_amplitude != 0.0 && frequency > 0.0) ||
           (table && table->turns());
  }
  bool moves() const { return translates() || turns(); }
  double tau(double t) const { return std::clamp(t - start, 0.0, end - start); }
  Vec3 displacement(double t) const {
    const double s = tau(t);
    const Vec3 d = s * velocity + std::sin(2.0 * pi * frequency * s) * amplitude;
    return table ? d + table->displacement_at(t) : d;
  }
  Vec3 velocity_at(double t) const {
    const Vec3 u =
        t > start && t < end
            ? velocity +
                  (2.0 * pi * frequency * std::cos(2.0 * pi * frequency * tau(t))) * amplitude
            : Vec3{};
    return table ? u + table->velocity_at(t) : u;
  }
  double angle(double t) const {
    const double s = tau(t);
    const double phi = angular_velocity * s + angle_amplitude * std::sin(2.0 * pi * frequency * s);
    return table ? phi + table->angle_at(t) : phi;
  }
  double angular_velocity_at(double t) const {
    const double w = t > start && t < end
                         ? angular_velocity + 2.0 * pi * frequency * angle_amplitude *
                                                  std::cos(2.0 * pi * frequency * tau(t))
                         : 0.0;
    return table ? w + table->angular_velocity_at(t) : w;
  }
  // the largest speed a point of the wall at most `arm` [m] from the pivot reaches [m/s]
  double top_speed(double arm = 0.0) const {
    const double rate = std::fabs(angular_velocity) +
                        2.0 * pi * frequency * std::fabs(angle_amplitude) +
                        (table ? table->top_rate() : 0.0);
    return norm(velocity) + 2.0 * pi * frequency * norm(amplitude) +
           (table ? table->top_speed() : 0.0) + rate * arm;
  }
};

// A servo wall (issue 39: a piston compressing a bed to a pressure, LIGGGHTS' fix servo): the
// wall translates along its unit `axis` (the direction it advances into the particles) at the
// speed a proportional controller sets from the load L the particles put on it, its force
// against the axis, L = -F_wall . axis (the last force pass):
//   u = clamp(g (F_set - L), -u_max, u_max),      d += u dt      (each step, before its pass)
// (L measured after each pass and kept in the state, so a resumed run steps as the uninterrupted
// one)
// F_set the force to hold, g the gain [m/(s N)], u_max the top speed. The displacement integrates
// the error, so a bed that comes to rest is held at L = F_set exactly (the steady state); the
// time constant is 1 / (g k_eff), k_eff the stiffness of the contacts it presses on, and the loop
// is stable for g k_eff dt < 2. The displacement and the speed are state (kept in checkpoints).
struct WallServo {
  double force = 0.0;      // F_set [N]; 0: no servo
  Vec3 axis{0, -1, 0};     // [-], unit
  double max_speed = 0.0;  // u_max [m/s]
  double gain = 0.0;       // g [m/(s N)]

  bool on() const { return force > 0.0; }
  double speed(double load) const {
    return std::clamp(gain * (force - load), -max_speed, max_speed);
  }
};

// A servo wall's state: its displacement along the axis from its place, its speed, and the load
// of the last force pass (which sets the next step's speed).
struct ServoState {
  double displacement = 0.0;  // [m]
  double speed = 0.0;         // [m/s]
  double load = 0.0;          // [N]
};

}  // namespace wetdem
