// Walls: contact partners of infinite mass and radius with a surface velocity field
//   v_w(x) = velocity + angular_velocity x (x - point)
// (a rotating drum: v_w = omega x (x - x_axis)). The surface moves, which is exact for a cylinder
// turning about its own axis and for plates turning in their plane; the geometry itself may move
// by a prescribed rigid motion (`motion`, walls/wall_motion.hpp: a piston, a gate, a shaker, a
// turning mesh), whose velocity is then part of `velocity` and `angular_velocity`.
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include "wetdem/core/vec3.hpp"
#include "wetdem/liquid/bridge_law.hpp"
#include "wetdem/walls/wall_motion.hpp"

namespace wetdem {

// Plane: a half-space. CylinderInner: the inside of a cylinder. Orifice: a thin plate (two-sided,
// of zero thickness) with a circular hole of `radius` centred at `point` (a silo's outlet): over
// the plate the contact is with the plate's face, over the hole with the hole's rim, a circle,
// which acts on a sphere as a torus of tube radius 0 (the force along the line from the rim's
// nearest point to the centre).
// Cone: the inside of a cone (a hopper) with its apex at `point`, opening along `normal` with
// half-angle `half_angle`, open below the circle where its radius is `radius` (the outlet; 0:
// closed at the apex); the outlet's rim acts as the orifice's does.
// Box: a solid cuboid obstacle (an obstacle in a chute, a silo's insert) centred at `point`, its
// edges along x, y and z with half-lengths `half_size`; a sphere outside it meets the box's
// nearest point, on a face, an edge or a corner (the force along the line from that point to the
// centre), a sphere whose centre got inside it the nearest face.
// Mesh: a triangle mesh read from STL (walls/mesh_wall.hpp), two-sided; a sphere may touch it in
// several places (a concave edge: two), each a contact of its own in the wall table
// (contact/contact_table.hpp, WallTable::mesh_feature). `gap` gives the nearest of them.
enum class WallShape : int {
  Plane = 0,
  CylinderInner = 1,
  Orifice = 2,
  Cone = 3,
  Box = 4,
  Mesh = 5
};

struct MeshWallGeometry;  // walls/mesh_wall.hpp
// Wall::gap of a mesh (walls/mesh_wall.hpp, mesh_wall_nearest).
void mesh_wall_nearest(const MeshWallGeometry& g, const Vec3& x, double r, double& s, Vec3& n);

struct Wall {
  std::string name;
  WallShape shape = WallShape::Plane;
  Vec3 point;             // plane: a point on it; cylinder: a point on the axis; orifice: the
                          // hole's centre [m]
  Vec3 normal;            // plane: unit normal into the domain; cylinder: unit axis; orifice:
                          // the plate's unit normal (either side) [-]
  double radius = 0;      // cylinder inner radius; orifice: the hole's radius; cone: the
                          // outlet's radius [m]
  double half_angle = 0;  // cone: half-opening angle [rad]
  Vec3 half_size;         // box: half its edge lengths along x, y, z [m]
  // mesh: the placed, checked triangles and their grid (shared by the copies of a Model); the
  // surface velocity turns about `point`
  std::shared_ptr<const MeshWallGeometry> mesh;
  Vec3 velocity;          // [m/s]
  Vec3 angular_velocity;  // [rad/s], about `point`
  // A prescribed rigid motion of the geometry (walls/wall_motion.hpp): at time t `point` is
  // home + d(t) and `velocity` home_velocity + u(t) (System::update_walls). A turn (about the
  // pivot `point`) moves the geometry of meshes only; an analytic wall's surface may turn
  // (angular_velocity), which is exact for a cylinder, cone or orifice about its own axis.
  WallMotion motion;
  // A servo (walls/wall_motion.hpp): the wall translates along servo.axis to hold servo.force;
  // its state is System::servo_states (point = home + d axis, velocity = home_velocity + u axis).
  WallServo servo;
  Vec3 home, home_velocity;
  // A mesh that moves (`posed`: a motion, or it turns with the drum) is queried in its own frame,
  // where its triangles were placed: a point x now lies at turn^T (x - point) + home there, and a
  // direction found there is `turn` times it here. `turn`: the rotation since its place.
  bool posed = false;
  double top_speed = 0.0;  // the largest speed of its geometry (set up from the motion) [m/s]
  Rotation turn;
  Vec3 to_mesh_frame(const Vec3& x) const { return turn.apply_inverse(x - point) + home; }
  Vec3 from_mesh_frame(const Vec3& q) const { return turn.apply(q - home) + point; }
  // Liquid (thesis 2.4, 3.2.2): whether bridges form, and the wall bridge law: the effective
  // angle cos(theta_w) = alpha cos(theta) / 2 gives F_max,wall = alpha 2 pi r_p gamma cos(theta)
  // with the sphere-plane radius 2 r_p, and sets the wall bridge's rupture distance.
  // a drum wall: its surface turns with the drum schedule about the drum's axis (z through the
  // origin); a mesh's geometry turns with it (the thesis' drum as a rotating STL mesh)
  bool turns_with_drum = false;
  bool bridges = false;
  double bridge_force_factor = 0.0;  // alpha [-]
  BridgeLaw bridge_law;

  Vec3 surface_velocity(const Vec3& x) const {
    return velocity + cross(angular_velocity, x - point);
  }

  // Gap s (negative when overlapping) between a sphere (centre x, radius r) and the wall, and the
  // unit normal n from the wall to the sphere, for every shape and every place: where the nearest
  // points form a ring around the sphere's centre (on a cone's, an orifice's or a cylinder's
  // axis), the contact is with the ring, whose net force is along the axis (cone, orifice) or
  // zero (the cylinder, R - r away all around: the normal is then any one across the axis).
  void gap(const Vec3& x, double r, double& s, Vec3& n) const {
    const Vec3 d = x - point;
    if (shape == WallShape::Plane) {
      n = normal;
      s = dot(d, normal) - r;
      return;
    }
    if (shape == WallShape::Cone) {
      // in the half-plane of the axis and the particle: h along the axis, rho across it; the
      // cone's line runs from the apex along u = (cos a, sin a) and starts at the outlet,
      // t0 = R / sin a along it
      const double h = dot(d, normal);
      const Vec3 radial = d - h * normal;
      const double rho = norm(radial);
      const double ca = std::cos(half_angle), sa = std::sin(half_angle);
      const double t0 = radius / sa;
      if (rho == 0.0) {
        // on the axis the cone (or the outlet's rim) is as near all around: the contact is with
        // the ring of nearest points, whose net force is along the axis (as the orifice's rim)
        if (h * ca >= t0) {  // the ring on the cone's face, h sin(a) from the centre
          n = normal;
          s = h * sa - r;
        } else {  // the outlet's rim, a circle of `radius` at t0 cos(a) along the axis
          const double along = h - t0 * ca;
          n = along >= 0.0 ? normal : -1.0 * normal;
          s = std::sqrt(along * along + radius * radius) - r;
        }
        return;
      }
      const Vec3 e = (1.0 / rho) * radial;
      if (h * ca + rho * sa >= t0) {  // the nearest point of the line lies on the cone
        n = sa * normal - ca * e;     // inward: towards the axis and the opening
        s = (h * sa - rho * ca) - r;
        return;
      }
      // nearer the apex than the outlet: the nearest point is on the outlet's rim
      const Vec3 to_centre = d - ((t0 * ca) * normal + radius * e);
      const double dist = norm(to_centre);
      // a centre on the rim itself: pushed out along the axis, to the outlet's open side
      n = dist > 0.0 ? (1.0 / dist) * to_centre : -1.0 * normal;
      s = dist - r;
      return;
    }
    if (shape == WallShape::Box) {
      // the nearest point of the solid box: d clamped to [-half_size, half_size] per axis
      const double* dk = &d.x;
      const double* hk = &half_size.x;
      double q[3];
      bool inside = true;
      for (int k = 0; k < 3; ++k) {
        q[k] = std::fmin(std::fmax(dk[k], -hk[k]), hk[k]);
        inside = inside && q[k] == dk[k];
      }
      if (!inside) {
        const Vec3 to_centre{d.x - q[0], d.y - q[1], d.z - q[2]};
        const double dist = norm(to_centre);
        n = (1.0 / dist) * to_centre;
        s = dist - r;
        return;
      }
      // the centre is inside: out through the nearest face
      int face = 0;
      double depth = hk[0] - std::fabs(dk[0]);
      for (int k = 1; k < 3; ++k)
        if (hk[k] - std::fabs(dk[k]) < depth) {
          depth = hk[k] - std::fabs(dk[k]);
          face = k;
        }
      double e[3] = {0.0, 0.0, 0.0};
      e[face] = dk[face] >= 0.0 ? 1.0 : -1.0;
      n = {e[0], e[1], e[2]};
      s = -depth - r;
      return;
    }
    if (shape == WallShape::Mesh) {
      if (!posed) {
        mesh_wall_nearest(*mesh, x, r, s, n);
        return;
      }
      mesh_wall_nearest(*mesh, to_mesh_frame(x), r, s, n);
      n = turn.apply(n);
      return;
    }
    if (shape == WallShape::Orifice) {
      const double h = dot(d, normal);
      const Vec3 radial = d - h * normal;
      const double rho = norm(radial);
      if (rho >= radius || rho == 0.0) {
        // over the plate: its face on the sphere's side (on the hole's axis the rim is as near
        // all around: the net force of the ring is along the axis)
        n = h >= 0.0 ? normal : -1.0 * normal;
        s = rho >= radius ? std::fabs(h) - r : std::sqrt(h * h + radius * radius) - r;
        return;
      }
      // over the hole: the rim's nearest point q = point + radius radial / rho
      const Vec3 to_centre = d - (radius / rho) * radial;
      const double dist = norm(to_centre);
      // a centre on the rim itself: pushed out along the plate's normal
      n = dist > 0.0 ? (1.0 / dist) * to_centre : normal;
      s = dist - r;
      return;
    }
    const Vec3 radial = d - dot(d, normal) * normal;
    const double rho = norm(radial);
    s = radius - rho - r;
    if (rho > 0.0) {
      n = (-1.0 / rho) * radial;
      return;
    }
    const Vec3 across = cross(normal, std::fabs(normal.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0});
    n = (1.0 / norm(across)) * across;
  }
};

}  // namespace wetdem
