// The force pass (step 3): a contact-centric loop over the pair table that stores each pair's
// force and torques, then a particle loop that adds gravity, the wall contacts and the gathered
// pair forces in a fixed order (walls in order, then the particle's pairs by ascending index).
//
// Speed: most list pairs are neither touching nor bridged. They cost a distance and a flag; only
// pairs with a force (`active`) store one (the others hold zeros), and the gather skips the rest.
// Invariant: a record that is not active holds no spring (cleared when it stops being active), so
// `active` is part of the state: carried across list rebuilds and kept in checkpoints. Dry records
// clear their springs when the pair separates (SPEC 2, history lifetime); bridged ones keep them
// until rupture.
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
  const Vec3* x = particles.position.data();
  const Vec3* v = particles.velocity.data();
  const Vec3* w = particles.angular_velocity.data();
  const double* rad = particles.radius.data();
  const std::uint32_t* first = pairs.first.data();
  const std::uint32_t* second = pairs.second.data();
  ContactRecord* record = pairs.record.data();
  double* gap_out = pairs.gap.data();
  std::uint8_t* active = pairs.active.data();
  std::uint8_t* event_out = pairs.event.data();
  const ContactParams pp = model.particle_particle;
  const LiquidModel& liq = model.liquid;
  const BridgeLaw law = liq.pair_law;
  const bool wet = liq.enabled;
  const bool lubrication = wet && liq.lubrication;
  const double dt = model.dt;

#pragma omp parallel for schedule(static) if (np >= parallel_threshold)
  for (std::size_t k = 0; k < np; ++k) {
    const std::uint32_t i = first[k], j = second[k];
    const Vec3 d = x[i] - x[j];
    const double ri = rad[i], rj = rad[j];
    const double dist = std::sqrt(norm2(d));
    const double gap = dist - ri - rj;
    gap_out[k] = gap;
    // was_in_contact implies active (since the last pass): the record of an inactive pair that
    // does not touch is not even read
    if (!(gap < 0.0) && (!active[k] || !record[k].was_in_contact)) {
      // neither touching nor bridged: no force; a dry record ends here
      if (active[k]) {  // just ended: a dry record ends here, its force is zero from now on
        record[k].sliding_spring = {};
        if (pp.rolling) pairs.rolling_spring[k] = {};
        active[k] = 0;
        pairs.force[k] = {};
        pairs.torque_first[k] = {};
        pairs.torque_second[k] = {};
        pairs.normal_force[k] = 0.0;
        pairs.capillary_force[k] = 0.0;
      }
      event_out[k] = 0;
      continue;
    }
    ContactRecord& rec = record[k];
    const Vec3 n = (1.0 / dist) * d;
    const double r_star = ri * rj / (ri + rj);
    const double ai = ri + 0.5 * gap, aj = rj + 0.5 * gap;  // centre to contact point
    // contact-point velocity of i relative to j: (v_i + w_i x (-a_i n)) - (v_j + w_j x (a_j n))
    const Vec3 vc = (v[i] - v[j]) - cross(ai * w[i] + aj * w[j], n);
    Vec3 f, ti, tj;
    double fn = 0.0, fcap = 0.0;
    if (gap < 0.0) {
      const Kinematics kin{n, -gap, vc, w[i] - w[j], r_star, dt};
      ContactHistory h{rec.sliding_spring, pp.rolling ? pairs.rolling_spring[k] : Vec3{}};
      const ContactForce cf = evaluate_contact(pp, kin, h);
      rec.sliding_spring = h.sliding_spring;
      if (pp.rolling) pairs.rolling_spring[k] = h.rolling_spring;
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
      fcap = capillary_force(law, 2.0 * r_star, gap, rec.bridge_volume);  // pair radius 2 r*
      double f_along_n = -fcap;
      if (lubrication && gap > 0.0)
        f_along_n += lubrication_force(liq.viscosity, r_star, gap, dot(vc, n));
      f += f_along_n * n;
    }
    event_out[k] = wet && (rec.was_in_contact ? (gap >= rec.rupture_distance) : true);
    active[k] = 1;
    pairs.force[k] = f;
    pairs.torque_first[k] = ti;
    pairs.torque_second[k] = tj;
    pairs.normal_force[k] = fn;
    pairs.capillary_force[k] = fcap;
  }
}

void System::compute_forces() {
  pair_pass();
  particle_pass(false);
}

System::KickResult System::particle_pass(bool kick) {
  const std::size_t n = particles.size();
  const std::size_t nw = model.walls.size();
  const Wall* walls = model.walls.data();
  const ContactParams pw = model.particle_wall;
  const LiquidModel& liq = model.liquid;
  const bool wet = liq.enabled;
  const bool lubrication = wet && liq.lubrication;
  const double dt = model.dt;
  const double half = 0.5 * dt;
  const Vec3 g = model.gravity;
  const Vec3* x = particles.position.data();
  const double* rad = particles.radius.data();
  const double* inv_mass = particles.inv_mass.data();
  const double* inv_inertia = particles.inv_inertia.data();
  Vec3* v = particles.velocity.data();
  Vec3* w = particles.angular_velocity.data();
  const std::uint32_t* inc_start = pairs.incidence_start.data();
  const std::uint32_t* incidence = pairs.incidence.data();
  const std::uint8_t* pair_active = pairs.active.data();
  const Vec3* pair_force = pairs.force.data();
  const Vec3* torque_first = pairs.torque_first.data();
  const Vec3* torque_second = pairs.torque_second.data();
  WallTable& wt = wall_table;

  double vmax2 = 0.0;
  bool finite = true;
#pragma omp parallel for schedule(static) reduction(max : vmax2) reduction(&& : finite) \
    if (n >= parallel_threshold)
  for (std::size_t p = 0; p < n; ++p) {
    Vec3 f = (1.0 / inv_mass[p]) * g;
    Vec3 t;
    const Vec3 xp = x[p];
    const double rp = rad[p];
    for (std::size_t iw = 0; iw < nw; ++iw) {
      const Wall& wall = walls[iw];
      const std::size_t slot = p * nw + iw;
      double gap;
      Vec3 nrm;
      if (!wall.gap(xp, rp, gap, nrm)) gap = INFINITY;
      wt.gap[slot] = gap;
      if (!(gap < 0.0) && (!wt.active[slot] || !wt.record[slot].was_in_contact)) {
        if (wt.active[slot]) {  // just ended: a dry record ends here, its force is zero now
          wt.record[slot].sliding_spring = {};
          if (pw.rolling) wt.rolling_spring[slot] = {};
          wt.active[slot] = 0;
          wt.normal_force[slot] = 0.0;
          wt.capillary_force[slot] = 0.0;
          wt.tangential_force[slot] = {};
        }
        wt.event[slot] = 0;
        continue;
      }
      ContactRecord& rec = wt.record[slot];
      double fn = 0.0, fcap = 0.0;
      Vec3 ft;
      const double a = rp + 0.5 * gap;
      const Vec3 arm = -a * nrm;
      const Vec3 vc = v[p] + cross(w[p], arm) - wall.surface_velocity(xp + arm);
      if (gap < 0.0) {
        const Kinematics kin{nrm, -gap, vc, w[p], rp, dt};
        ContactHistory h{rec.sliding_spring, pw.rolling ? wt.rolling_spring[slot] : Vec3{}};
        const ContactForce cf = evaluate_contact(pw, kin, h);
        rec.sliding_spring = h.sliding_spring;
        if (pw.rolling) wt.rolling_spring[slot] = h.rolling_spring;
        fn = cf.normal_force;
        ft = cf.tangential_force;
        f += fn * nrm + ft;
        t += cross(arm, ft);
        if (pw.rolling) t -= rp * cross(nrm, cf.rolling_force);
      }
      if (wet && rec.bridge_volume > 0.0) {
        fcap = capillary_force(wall.bridge_law, 2.0 * rp, gap, rec.bridge_volume);
        double f_along_n = -fcap;
        if (lubrication && gap > 0.0)
          f_along_n += lubrication_force(liq.viscosity, rp, gap, dot(vc, nrm));
        f += f_along_n * nrm;
      }
      wt.event[slot] =
          wet && wall.bridges && (rec.was_in_contact ? (gap >= rec.rupture_distance) : true);
      wt.active[slot] = 1;
      wt.normal_force[slot] = fn;
      wt.capillary_force[slot] = fcap;
      wt.tangential_force[slot] = ft;
    }
    for (std::uint32_t q = inc_start[p]; q < inc_start[p + 1]; ++q) {
      const std::uint32_t e = incidence[q];
      const std::uint32_t k = e >> 1;
      if (!pair_active[k]) continue;
      if (e & 1u) {
        f -= pair_force[k];
        t += torque_second[k];
      } else {
        f += pair_force[k];
        t += torque_first[k];
      }
    }
    particles.force[p] = f;
    particles.torque[p] = t;
    if (kick) {
      // step 4: the second half kick, fused with the gather
      v[p] += (half * inv_mass[p]) * f;
      w[p] += (half * inv_inertia[p]) * t;
      vmax2 = std::max(vmax2, norm2(v[p]));
      finite = finite && is_finite(xp) && is_finite(v[p]) && is_finite(w[p]);
    }
  }
  return {vmax2, finite};
}

}  // namespace wetdem
