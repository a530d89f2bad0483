// Walls: contact partners of infinite mass and radius with a surface velocity field
//   v_w(x) = velocity + angular_velocity x (x - point)
// (a rotating drum: v_w = omega x (x - x_axis)). The geometry stays fixed; only the surface moves,
// which is exact for a cylinder turning about its own axis and for plates turning in their plane.
#pragma once

#include <cmath>
#include <string>

#include "wetdem/core/vec3.hpp"
#include "wetdem/liquid/capillary_willett.hpp"

namespace wetdem {

enum class WallShape : int { Plane = 0, CylinderInner = 1 };

struct Wall {
  std::string name;
  WallShape shape = WallShape::Plane;
  Vec3 point;             // plane: a point on it; cylinder: a point on the axis [m]
  Vec3 normal;            // plane: unit normal into the domain; cylinder: unit axis [-]
  double radius = 0;      // cylinder inner radius [m]
  Vec3 velocity;          // [m/s]
  Vec3 angular_velocity;  // [rad/s], about `point`
  // Liquid (thesis 2.4, 3.2.2): whether bridges form, and the wall bridge law: the effective
  // angle cos(theta_w) = alpha cos(theta) / 2 gives F_max,wall = alpha 2 pi r_p gamma cos(theta)
  // with the sphere-plane radius 2 r_p, and sets the wall bridge's rupture distance.
  bool turns_with_drum = false;  // a drum wall: its rotation follows the drum schedule
  bool bridges = false;
  double bridge_force_factor = 0.0;  // alpha [-]
  BridgeLaw bridge_law;

  Vec3 surface_velocity(const Vec3& x) const {
    return velocity + cross(angular_velocity, x - point);
  }

  // Gap s (negative when overlapping) between a sphere (centre x, radius r) and the wall, and the
  // unit normal n from the wall to the sphere. Returns false where the wall cannot be touched
  // (a sphere on the cylinder axis).
  bool gap(const Vec3& x, double r, double& s, Vec3& n) const {
    const Vec3 d = x - point;
    if (shape == WallShape::Plane) {
      n = normal;
      s = dot(d, normal) - r;
      return true;
    }
    const Vec3 radial = d - dot(d, normal) * normal;
    const double rho = norm(radial);
    if (rho == 0.0) return false;
    n = (-1.0 / rho) * radial;
    s = radius - rho - r;
    return true;
  }
};

}  // namespace wetdem
