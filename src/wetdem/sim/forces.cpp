// The force pass (step 3): a contact-centric loop over the pair table that stores each pair's
// force and torques, then a particle loop that adds gravity, the wall contacts and the gathered
// pair forces in a fixed order (walls in order, then the particle's pairs by ascending index).
#include <cmath>

#include "wetdem/core/constants.hpp"
#include "wetdem/liquid/capillary_willett.hpp"
#include "wetdem/sim/system.hpp"

namespace wetdem {

namespace {
// Viscous lubrication of a bridge (not in the thesis; SPEC 3, off by default):
// F = -6 pi mu_l r*^2 v_n / s along n, with s held at r*/100 and above.
inline double lubrication_force(double viscosity, double r_star, double gap, double vn) {
  const double s = std::max(gap, 0.01 * r_star);
  return -6.0 * pi * viscosity * r_star * r_star * vn / s;
}
}  // namespace

void System::pair_pass() {
  const std::size_t np = pairs.size();
  const auto& x = particles.position;
  const auto& v = particles.velocity;
  const auto& w = particles.angular_velocity;
  const auto& rad = particles.radius;
  const ContactParams pp = model.particle_particle;
  const LiquidModel& liq = model.liquid;
  const bool wet = liq.enabled;
  const double dt = model.dt;

#pragma omp parallel for schedule(static) if (np >= parallel_threshold)
  for (std::size_t k = 0; k < np; ++k) {
    const std::uint32_t i = pairs.first[k], j = pairs.second[k];
    ContactRecord& rec = pairs.record[k];
    const Vec3 d = x[i] - x[j];
    const double ri = rad[i], rj = rad[j];
    const double dist = std::sqrt(norm2(d));
    const double gap = dist - ri - rj;
    Vec3 f, ti, tj;
    double fn = 0.0, fcap = 0.0;
    std::uint8_t event = 0;
    if (gap < 0.0 || rec.was_in_contact) {
      const Vec3 n = (1.0 / dist) * d;
      const double r_star = ri * rj / (ri + rj);
      const double ai = ri + 0.5 * gap, aj = rj + 0.5 * gap;  // centre to contact point
      const Vec3 vc = (v[i] - cross(w[i], ai * n)) - (v[j] + cross(w[j], aj * n));
      if (gap < 0.0) {
        const Kinematics kin{n, -gap, vc, w[i] - w[j], r_star, dt};
        const ContactForce cf = evaluate_contact(pp, kin, rec.history);
        fn = cf.normal_force;
        f = fn * n + cf.tangential_force;
        const Vec3 c = cross(n, cf.tangential_force);
        ti = -ai * c;
        tj = -aj * c;
        if (pp.rolling) {
          const Vec3 tr = r_star * cross(n, cf.rolling_force);
          ti -= tr;
          tj += tr;
        }
      }
      if (wet && rec.bridge_volume > 0.0) {
        fcap = capillary_force(liq.pair_law, bridge_pair_radius(ri, rj), gap, rec.bridge_volume);
        double f_along_n = -fcap;
        if (liq.lubrication && gap > 0.0)
          f_along_n += lubrication_force(liq.viscosity, r_star, gap, dot(vc, n));
        f += f_along_n * n;
      }
      if (wet) event = rec.was_in_contact ? (gap >= rec.rupture_distance) : (gap <= 0.0);
    } else if (wet && gap <= 0.0) {
      event = 1;
    }
    if (gap >= 0.0 && !rec.was_in_contact) rec.history = ContactHistory{};
    pairs.force[k] = f;
    pairs.torque_first[k] = ti;
    pairs.torque_second[k] = tj;
    pairs.gap[k] = gap;
    pairs.normal_force[k] = fn;
    pairs.capillary_force[k] = fcap;
    pairs.event[k] = event;
  }

}

void System::compute_forces() {
  pair_pass();
  particle_pass(false);
}

System::KickResult System::particle_pass(bool kick) {
  const auto& x = particles.position;
  const auto& rad = particles.radius;
  const LiquidModel& liq = model.liquid;
  const bool wet = liq.enabled;
  const double dt = model.dt;
  const double half = 0.5 * dt;
  auto& v = particles.velocity;
  auto& w = particles.angular_velocity;
  const std::size_t n = particles.size();
  const std::size_t nw = model.walls.size();
  const ContactParams pw = model.particle_wall;
  const Vec3 g = model.gravity;
  double vmax2 = 0.0;
  bool finite = true;
#pragma omp parallel for schedule(static) reduction(max : vmax2) reduction(&& : finite) \
    if (n >= parallel_threshold)
  for (std::size_t p = 0; p < n; ++p) {
    const double m = 1.0 / particles.inv_mass[p];
    Vec3 f = m * g;
    Vec3 t;
    const Vec3 xp = x[p];
    const double rp = rad[p];
    for (std::size_t iw = 0; iw < nw; ++iw) {
      const Wall& wall = model.walls[iw];
      const std::size_t slot = p * nw + iw;
      ContactRecord& rec = wall_table.record[slot];
      double gap;
      Vec3 nrm;
      double fn = 0.0, fcap = 0.0;
      Vec3 ft;
      std::uint8_t event = 0;
      if (!wall.gap(xp, rp, gap, nrm)) gap = INFINITY;
      if (gap < 0.0 || rec.was_in_contact) {
        const double a = rp + 0.5 * gap;
        const Vec3 arm = -a * nrm;
        const Vec3 vc = v[p] + cross(w[p], arm) - wall.surface_velocity(xp + arm);
        if (gap < 0.0) {
          const Kinematics kin{nrm, -gap, vc, w[p], rp, dt};
          const ContactForce cf = evaluate_contact(pw, kin, rec.history);
          fn = cf.normal_force;
          ft = cf.tangential_force;
          f += fn * nrm + ft;
          t += cross(arm, ft);
          if (pw.rolling) t -= rp * cross(nrm, cf.rolling_force);
        }
        if (wet && rec.bridge_volume > 0.0) {
          fcap = capillary_force(wall.bridge_law, 2.0 * rp, gap, rec.bridge_volume);
          double f_along_n = -fcap;
          if (liq.lubrication && gap > 0.0)
            f_along_n += lubrication_force(liq.viscosity, rp, gap, dot(vc, nrm));
          f += f_along_n * nrm;
        }
        if (wet && wall.bridges)
          event = rec.was_in_contact ? (gap >= rec.rupture_distance) : (gap <= 0.0);
      }
      if (gap >= 0.0 && !rec.was_in_contact) rec.history = ContactHistory{};
      wall_table.gap[slot] = gap;
      wall_table.normal[slot] = nrm;
      wall_table.normal_force[slot] = fn;
      wall_table.capillary_force[slot] = fcap;
      wall_table.tangential_force[slot] = ft;
      wall_table.event[slot] = event;
    }
    for (std::uint32_t q = pairs.incidence_start[p]; q < pairs.incidence_start[p + 1]; ++q) {
      const std::uint32_t k = pairs.incidence[q];
      if (pairs.first[k] == p) {
        f += pairs.force[k];
        t += pairs.torque_first[k];
      } else {
        f -= pairs.force[k];
        t += pairs.torque_second[k];
      }
    }
    particles.force[p] = f;
    particles.torque[p] = t;
    if (kick) {
      // step 4: the second half kick, fused with the gather
      v[p] += (half * particles.inv_mass[p]) * f;
      w[p] += (half * particles.inv_inertia[p]) * t;
      vmax2 = std::max(vmax2, norm2(v[p]));
      finite = finite && is_finite(x[p]) && is_finite(v[p]) && is_finite(w[p]);
    }
  }
  return {vmax2, finite};
}

}  // namespace wetdem
