// The force pass (steps 3 and 4), one sweep over blocks of particles: the pair kernel for the
// block's rows stores each pair's force (between outputs into the thread's block scratch, which
// stays in cache) and torques (contact-centric; the law is in engine/pair_lanes-inl.h, the
// portable kernel here and the vector one in engine/pair_kernel_simd.cpp), then each particle
// of the block gets gravity and its wall contacts (walls in order), plus the sums of its pair
// forces and torques (from zero, its pairs with a force by ascending index), and takes the second
// half kick; between outputs also the next step's first half kick and drift (System::advance).
//
// Speed: most list pairs are neither touching nor bridged. They cost a distance and a flag: only
// pairs with a force (`active`) store one and enter the sums, and only touching ones have torques.
// Invariant: a record that is not active holds no spring (cleared when it stops being active),
// so `active` is part of the state: carried across list rebuilds and kept in checkpoints. Dry
// records clear their springs when the pair separates (SPEC 2, history lifetime); bridged ones
// keep them until rupture.
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <type_traits>
#include <vector>

#include "wetdem/core/constants.hpp"
#include "wetdem/core/simd.hpp"
#include "wetdem/core/spin_barrier.hpp"
#include "wetdem/engine/pair_kernel.hpp"
#include "wetdem/engine/system.hpp"
#include "wetdem/liquid/bridge_laws.hpp"
// (the lane law for T = double, plain C++: wetdem::portable::lanes)
#define WETDEM_LANES_PORTABLE
#include "wetdem/engine/pair_lanes-inl.h"

namespace wetdem {

namespace pair_lanes = ::wetdem::portable::lanes;

namespace {

static_assert(sizeof(PairRecord) == pair_record_stride * sizeof(double));
static_assert(offsetof(PairRecord, sliding_spring) == 0);
static_assert(offsetof(PairRecord, rupture_distance) == 3 * sizeof(double));
static_assert(offsetof(PairRecord, capillary_max) == 4 * sizeof(double));
static_assert(offsetof(PairRecord, separation_scale) == 5 * sizeof(double));
static_assert(sizeof(ContactRecord) == wall_record_stride * sizeof(double));
static_assert(offsetof(ContactRecord, sliding_spring) == 0);
static_assert(offsetof(ContactRecord, bridge_volume) == 3 * sizeof(double));
static_assert(offsetof(ContactRecord, rupture_distance) == 4 * sizeof(double));
static_assert(offsetof(ContactRecord, capillary_max) == 5 * sizeof(double));
static_assert(offsetof(ContactRecord, separation_scale) == 6 * sizeof(double));
static_assert(offsetof(ContactRecord, was_in_contact) == wall_record_bonded_offset);
static_assert(sizeof(Vec3) == 3 * sizeof(double));

// A Vec3 array as 3 doubles per element (null for an empty array, without touching it).
inline double* vec3_doubles(std::vector<Vec3>& v) {
  return reinterpret_cast<double*>(v.data());
}
inline double* vec3_doubles(Vec3* p) {
  return reinterpret_cast<double*>(p);
}
inline const double* vec3_doubles(const Vec3* p) {
  return reinterpret_cast<const double*>(p);
}

// The parameters the kernels read of a contact type's law (engine/pair_kernel.hpp).
lanes::PairLawParams law_params(const ContactParams& c, const Model& m) {
  lanes::PairLawParams p;
  p.contact_law = c.law;
  p.laws = c.laws;
  std::get<LinearSpringDashpot>(p.laws) = c.linear();  // (the fields of ContactParams)
  p.bridge_law = m.liquid.pair_law.kind;
  p.friction_static = c.friction_static;
  p.friction_dynamic = c.friction_dynamic;
  p.dt = m.dt;
  p.wet = m.liquid.enabled;
  p.rolling = c.rolling;
  p.rolling_friction = c.rolling_friction;
  p.lubrication = m.liquid.enabled && m.liquid.lubrication;
  p.viscosity = m.liquid.viscosity;
  return p;
}

// The portable kernel over pairs [k0, k1): the lane law of contact law Law and bridge law Bridge
// for one pair at a time, with the optional rolling resistance and lubrication
// (engine/pair_lanes-inl.h) compiled in only where on.
template <class Law, class Bridge, bool Rolling, bool Lubrication>
void pair_kernel_scalar(const PairKernelData& d, PairTable& pairs, const LiquidModel& liq,
                        std::size_t k0, std::size_t k1, PairLists& lists) {
  const double* x = d.position;
  const double* v = d.velocity;
  const double* w = d.angular_velocity;
  const Law& pass_law = std::get<Law>(d.law.laws);
  const auto pass_friction = pair_lanes::friction_of<double>(d.law);
  const bool typed = d.types.count > 1;  // several species: each pair its type's numbers
  PairRecord* record = pairs.record.data();
  for (std::size_t k = k0; k < k1; ++k) {
    const std::size_t i = d.first[k], j = d.second[k];
    pair_lanes::PairIn<double, bool> in{};
    for (int c = 0; c < 3; ++c) in.d[c] = x[3 * i + c] - x[3 * j + c];
    if (d.image_shift != nullptr)  // across a periodic boundary: the pair's minimum image
      for (int c = 0; c < 3; ++c) in.d[c] += d.image_shift[3 * k + c];
    in.ri = d.radius[i];
    in.rj = d.radius[j];
    double dist;
    const double gap = pair_lanes::gap_of(in.d, in.ri, in.rj, dist);
    in.dist = dist;
    d.gap[k] = gap;
    // was_in_contact implies active: an inactive pair that does not touch is not even read
    const bool active = d.active[k] != 0;
    PairRecord& rec = record[k];
    in.bonded = active && d.was_in_contact[k];
    if (!(gap < 0.0) && !in.bonded) {  // neither touching nor bridged: no force
      if (active) {                    // just ended: the record holds no spring from now on
        rec.sliding_spring = {};
        if (Rolling) pairs.rolling_spring[k] = {};
        for (int c = 0; c < 3; ++c) d.table_force[3 * k + c] = 0.0;
        d.normal_force[k] = 0.0;
        d.capillary_force[k] = 0.0;
        d.active[k] = 0;
      }
      d.event[k] = 0;
      continue;
    }
    if constexpr (Bridge::needs_shape) in.capillary_shape = d.capillary_shape[k];
    if (!Lubrication && !(gap < 0.0)) {  // a record whose pair is apart: the capillary force only
      double f[3], fcap;
      bool event;
      pair_lanes::apart_force<Bridge>(in.d, dist, gap, rec.capillary_max, rec.separation_scale,
                                      in.capillary_shape, rec.rupture_distance, f, fcap, event);
      for (int c = 0; c < 3; ++c) d.force[3 * (k - d.force_first) + c] = f[c];
      d.normal_force[k] = 0.0;
      d.capillary_force[k] = fcap;
      d.event[k] = event;
      d.active[k] = 1;
      lists.with_force[lists.n_with_force++] = static_cast<std::uint32_t>(k);
      continue;
    }
    for (int c = 0; c < 3; ++c) {
      in.vij[c] = v[3 * i + c] - v[3 * j + c];
      in.wi[c] = w[3 * i + c];
      in.wj[c] = w[3 * j + c];
    }
    in.spring[0] = rec.sliding_spring.x;
    in.spring[1] = rec.sliding_spring.y;
    in.spring[2] = rec.sliding_spring.z;
    in.capillary_max = rec.capillary_max;
    in.separation_scale = rec.separation_scale;
    in.rupture_distance = rec.rupture_distance;
    if constexpr (Law::needs_mass) in.mass = pair_lanes::reduced_mass(d.inv_mass[i], d.inv_mass[j]);
    const lanes::PairLawParams* type_law =
        typed ? &d.types.laws[d.types.count * d.types.species[i] + d.types.species[j]] : nullptr;
    const Law& law = typed ? std::get<Law>(type_law->laws) : pass_law;
    const auto friction = typed ? pair_lanes::friction_of<double>(*type_law) : pass_friction;
    pair_lanes::PairOut<double, bool> out;
    pair_lanes::pair_force<Law, Bridge>(d.law, law, friction, in, out);
    Vec3 f{out.force[0], out.force[1], out.force[2]};
    Vec3 ti{out.torque_i[0], out.torque_i[1], out.torque_i[2]};
    Vec3 tj{out.torque_j[0], out.torque_j[1], out.torque_j[2]};
    const Vec3 n{out.normal[0], out.normal[1], out.normal[2]};
    if (Rolling && gap < 0.0) {  // rolling resistance (engine/pair_lanes-inl.h)
      double* xr = &pairs.rolling_spring[k].x;
      double tr[3];
      pair_lanes::rolling_torque<double, bool>(d.law, out.law, friction.rolling, out.normal,
                                               out.reduced_radius, in.wi, in.wj,
                                               out.normal_force_abs, xr, tr);
      ti -= Vec3{tr[0], tr[1], tr[2]};
      tj += Vec3{tr[0], tr[1], tr[2]};
    }
    if (Lubrication && pairs.bridge_volume[k] > 0.0 && gap > 0.0) {
      f += pair_lanes::lubrication_force(liq.viscosity, out.reduced_radius, gap,
                                         out.normal_velocity) *
           n;
    }
    rec.sliding_spring = {out.spring[0], out.spring[1], out.spring[2]};
    d.force[3 * (k - d.force_first)] = f.x;
    d.force[3 * (k - d.force_first) + 1] = f.y;
    d.force[3 * (k - d.force_first) + 2] = f.z;
    if (gap < 0.0) {  // (a pair apart has no torques)
      const std::size_t a = lists.n_touching;
      const double both[6] = {ti.x, ti.y, ti.z, tj.x, tj.y, tj.z};
      for (int c = 0; c < 6; ++c) lists.torque[c][a] = both[c];
    }
    d.normal_force[k] = out.normal_force;
    d.capillary_force[k] = out.capillary_force;
    d.event[k] = out.event;
    d.active[k] = 1;
    lists.with_force[lists.n_with_force++] = static_cast<std::uint32_t>(k);
    if (gap < 0.0) lists.touching[lists.n_touching++] = static_cast<std::uint32_t>(k);
  }
}

// Whether a wall is of a shape whose gap the vector wall kernel takes lane by lane (it has planes
// and cylinders in vectors): an orifice, cone, box or mesh (a mesh slot's gap and normal from the
// wall table).
bool walls_of_other_shapes(const std::vector<Wall>& walls) {
  for (const Wall& w : walls)
    if (w.shape != WallShape::Plane && w.shape != WallShape::CylinderInner) return true;
  return false;
}

}  // namespace

bool System::simd_available() {
  return simd_target() != 0;
}

std::string System::kernels() const {
  if (simd_pass()) {
    std::string text = simd_target_name(simd_target()) + " vector kernels";
    if (walls_of_other_shapes(model.walls))
      text += " (the gaps of orifice, cone, box or mesh walls lane by lane)";
    return text;
  }
  if (!use_simd) return "portable kernels (vector kernels switched off)";
  const char* chosen = std::getenv("WETDEM_SIMD");
  if (chosen != nullptr && *chosen != '\0' && std::string(chosen) != "1" &&
      std::string(chosen) != "best")
    return fmt::format("portable kernels (WETDEM_SIMD={})", chosen);
  return "portable kernels (no AVX2, AVX-512 or NEON on this processor)";
}

bool System::simd_pass() const {
  return use_simd && simd_available();
}

void System::prepare_force_pass(bool bodies_as_before) {
  const std::size_t n = particles.size();
  if (!bodies_as_before) {
    // one radius for all particles (the drums of the thesis): the vector kernels read no radii
    double uniform_radius = particles.radius.empty() ? 0.0 : particles.radius[0];
    bool same = true;
    for (const double r : particles.radius) same &= r == uniform_radius;
    pass_uniform_radius_ = same && uniform_radius > 0.0 ? uniform_radius : 0.0;
    // one mass for all: the weight m g (the same product as per particle) without a division
    // per particle
    const double inv_mass = particles.inv_mass.empty() ? 0.0 : particles.inv_mass[0];
    same = true;
    for (const double im : particles.inv_mass) same &= im == inv_mass;
    pass_uniform_mass_ = same && !particles.inv_mass.empty() && inv_mass > 0.0;
    pass_weight_ = (1.0 / inv_mass) * model.gravity;
  }
  const auto max_threads = static_cast<std::size_t>(omp_get_max_threads());
  if (scratch_.size() < max_threads) scratch_.resize(max_threads);
  if (pass_parts_.size() < max_threads) pass_parts_.resize(max_threads);
  balance_.prepare(n >= parallel_threshold ? max_threads : 1);
  if (region_ready_.size() < max_threads) region_ready_.resize(max_threads);
  ++pass_sequence_;
  pair_sums_.resize(2 * n);  // forces, then torques, per particle; all zero between passes
  if (!bodies_as_before) prepare_species_types();
  // the walls' parameters for the vector wall kernel (WallKernelData::walls)
  other_wall_shapes_ = walls_of_other_shapes(model.walls);
  if (simd_pass()) {
    const std::size_t walls_count = model.walls.size();
    wall_params_.assign(wall_param_stride * walls_count, 0.0);
    for (std::size_t u = 0; u < walls_count; ++u) {
      const Wall& wall = model.walls[u];
      double* q = wall_params_.data() + wall_param_stride * u;
      auto put = [](double* at, const Vec3& a) {
        at[0] = a.x;
        at[1] = a.y;
        at[2] = a.z;
      };
      q[0] = static_cast<double>(static_cast<int>(wall.shape));
      put(q + 1, wall.point);
      put(q + 4, wall.normal);
      q[7] = wall.radius;
      put(q + 8, wall.velocity);
      put(q + 11, wall.angular_velocity);
      q[14] = wall.bridges ? 1.0 : 0.0;
    }
  }
}

// The numbers of each type of contact where there are several species (Model::species_pairs,
// species_walls): as the kernels read them (engine/pair_kernel.hpp, SpeciesTypes), for the
// pass's contact laws.
void System::prepare_species_types() {
  const std::size_t s = model.species.size();
  if (s <= 1) return;
  auto build = [&](const std::vector<ContactParams>& types, std::uint8_t law,
                   std::vector<lanes::PairLawParams>& laws, std::vector<double>& numbers) {
    laws.clear();
    for (const ContactParams& c : types) laws.push_back(law_params(c, model));
    visit_contact_law(law, ContactLaws{}, [&](const auto& pass_law) {
      using Law = std::decay_t<decltype(pass_law)>;
      constexpr std::size_t fields = law_field_count<Law>;
      numbers.assign(type_stride<Law> * laws.size(), 0.0);
      for (std::size_t t = 0; t < laws.size(); ++t) {
        double* q = numbers.data() + type_stride<Law> * t;
        std::memcpy(q, &std::get<Law>(laws[t].laws), sizeof(Law));
        q[fields] = laws[t].friction_static;
        q[fields + 1] = laws[t].friction_dynamic;
        q[fields + 2] = laws[t].rolling_friction;
      }
    });
  };
  build(model.species_pairs, model.particle_particle.law, pair_type_laws_, pair_type_numbers_);
  build(model.species_walls, model.particle_wall.law, wall_type_laws_, wall_type_numbers_);
}

SpeciesTypes System::species_types(bool pairs_of_particles) const {
  SpeciesTypes t;
  if (model.species.size() <= 1) return t;
  t.count = static_cast<std::uint32_t>(model.species.size());
  t.species = particles.species.data();
  t.numbers = pairs_of_particles ? pair_type_numbers_.data() : wall_type_numbers_.data();
  t.laws = pairs_of_particles ? pair_type_laws_.data() : wall_type_laws_.data();
  return t;
}

System::KickResult System::force_pass(bool kick, bool drift) {
  prepare_force_pass();
  double vmax2 = 0.0, disp2 = 0.0;
  std::uint64_t not_finite = 0, mesh_overflow = 0;
#pragma omp parallel reduction(max : vmax2, disp2) reduction(+ : not_finite, mesh_overflow) \
    if (particles.size() >= parallel_threshold)
  {
    const PassPart r = force_pass_part(kick, drift);
    vmax2 = std::max(vmax2, r.max_speed2);
    disp2 = std::max(disp2, r.displacement2);
    not_finite += r.not_finite;
    mesh_overflow += r.mesh_overflow;
  }
  balance_.update();
  note_mesh_overflow(mesh_overflow);
  return {vmax2, not_finite == 0, disp2};
}

// The part of the force pass of the calling thread, one of omp_get_num_threads() that all call
// it after prepare_force_pass() (in a parallel region of their own, or of System::advance_many).
System::PassPart System::force_pass_part(bool kick, bool drift) {
  const std::size_t n = particles.size();
  const ContactParams& pp = model.particle_particle;
  const LiquidModel& liq = model.liquid;
  const bool lubrication = liq.enabled && liq.lubrication;
  const double uniform_radius = pass_uniform_radius_;
  const bool uniform_mass = pass_uniform_mass_;
  const Vec3 weight = pass_weight_;
  PairKernelData d{};
  d.position = vec3_doubles(particles.position);
  d.particle_count = particles.size();
  d.velocity = vec3_doubles(particles.velocity);
  d.angular_velocity = vec3_doubles(particles.angular_velocity);
  d.radius = particles.radius.data();
  d.uniform_radius = uniform_radius;
  d.first = pairs.first.data();
  d.second = pairs.second.data();
  d.image_shift = pairs.image_shift.empty() ? nullptr : vec3_doubles(pairs.image_shift);
  d.record = reinterpret_cast<double*>(pairs.record.data());
  d.was_in_contact = pairs.was_in_contact.data();
  d.gap = pairs.gap.data();
  d.active = pairs.active.data();
  d.event = pairs.event.data();
  d.table_force = vec3_doubles(pairs.force);
  d.force = d.table_force;  // (a fused pass points it at the block's scratch)
  d.force_first = 0;
  d.normal_force = pairs.normal_force.data();
  d.capillary_force = pairs.capillary_force.data();
  d.store_outputs = !drift;  // a fused step is looked at by no one
  d.law = law_params(pp, model);
  d.types = species_types(true);
  d.inv_mass = particles.inv_mass.data();
  d.rolling_spring = pp.rolling ? vec3_doubles(pairs.rolling_spring.data()) : nullptr;
  d.bridge_volume = lubrication ? pairs.bridge_volume.data() : nullptr;
  d.capillary_shape = pairs.shaped ? pairs.capillary_shape.data() : nullptr;
  const bool simd = simd_pass();
  // the kernel of the pass's laws (the one dispatch: pair_lanes::with_laws)
  auto kernel = [&](const PairKernelData& db, std::size_t k0, std::size_t k1, PairLists& lists) {
    if (simd) {
      pair_kernel_simd(db, k0, k1, lists);
      return;
    }
    pair_lanes::with_laws(db.law.contact_law, db.law.bridge_law, [&](auto cl, auto bl) {
      using Law = typename decltype(cl)::type;
      using Bridge = typename decltype(bl)::type;
      if (pp.rolling && lubrication)
        pair_kernel_scalar<Law, Bridge, true, true>(db, pairs, liq, k0, k1, lists);
      else if (pp.rolling)
        pair_kernel_scalar<Law, Bridge, true, false>(db, pairs, liq, k0, k1, lists);
      else if (lubrication)
        pair_kernel_scalar<Law, Bridge, false, true>(db, pairs, liq, k0, k1, lists);
      else
        pair_kernel_scalar<Law, Bridge, false, false>(db, pairs, liq, k0, k1, lists);
    });
  };
  const Wall* walls = model.walls.data();
  const ContactParams pw = model.particle_wall;
  const lanes::PairLawParams pw_law = law_params(pw, model);
  const SpeciesTypes wall_types = species_types(false);
  const double* wt_shape = wall_table.shaped ? wall_table.capillary_shape.data() : nullptr;
  const bool wet = liq.enabled;
  const double dt = model.dt;
  const double half = 0.5 * dt;
  const Vec3 g = model.gravity;
  const Vec3* x = particles.position.data();
  const double* rad = particles.radius.data();
  const double* inv_mass = particles.inv_mass.data();
  const double* inv_inertia = particles.inv_inertia.data();
  Vec3* v = particles.velocity.data();
  Vec3* w = particles.angular_velocity.data();
  Vec3* force_out = particles.force.data();
  Vec3* torque_out = particles.torque.data();
  // the wall table's arrays as plain pointers: stores through them cannot move the arrays
  const std::uint32_t* wt_start = wall_table.start.data();
  const std::uint32_t* wt_wall = wall_table.wall.data();
  ContactRecord* wt_record = wall_table.record.data();
  double* wt_gap = wall_table.gap.data();
  std::uint8_t* wt_active = wall_table.active.data();
  std::uint8_t* wt_event = wall_table.event.data();
  double* wt_normal_force = wall_table.normal_force.data();
  double* wt_capillary_force = wall_table.capillary_force.data();
  Vec3* wt_tangential_force = wall_table.tangential_force.data();
  Vec3* wt_rolling_spring = wall_table.rolling_spring.data();
  const double* wt_mesh_gap = wall_table.mesh_gap.data();
  const Vec3* wt_mesh_normal = wall_table.mesh_normal.data();
  const bool meshes = wall_table.meshes;

  // Step 3b (+ 4), per particle p: gravity, then its wall entries in order (`wall_entry`), plus
  // the sums of its pair forces and torques (the block loop below), then, with kick,
  // the second half kick (`finish`).
  // Wall entry `slot` of particle p: its force and torque added to f and t (which start from
  // gravity; entries in order of their walls).
  const std::uint32_t* wt_particle = wall_table.particle.data();
  auto wall_entry = [ =, this ](auto contact_law, auto bridge_law, std::uint32_t slot, Vec3& f,
                                Vec3& t) __attribute__((always_inline)) {
    using Law = typename decltype(contact_law)::type;
    using Bridge = typename decltype(bridge_law)::type;
    const std::uint32_t p = wt_particle[slot];
    const Vec3 xp = x[p];
    const double rp = rad[p];
    {
      const Wall& wall = walls[wt_wall[slot]];
      double gap;
      Vec3 nrm;
      // (a mesh slot: this pass's contact of the slot, from match_mesh_contacts)
      if (wall.shape == WallShape::Mesh) {
        gap = wt_mesh_gap[slot];
        nrm = wt_mesh_normal[slot];
      } else {
        wall.gap(xp, rp, gap, nrm);
      }
      wt_gap[slot] = gap;
      if (!(gap < 0.0) && (!wt_active[slot] || !wt_record[slot].was_in_contact)) {
        if (wt_active[slot]) {  // just ended: a dry record ends here, its force is zero now
          wt_record[slot].sliding_spring = {};
          if (pw.rolling) wt_rolling_spring[slot] = {};
          wt_active[slot] = 0;
          wt_normal_force[slot] = 0.0;
          wt_capillary_force[slot] = 0.0;
          wt_tangential_force[slot] = {};
        }
        wt_event[slot] = 0;
        return;
      }
      ContactRecord& rec = wt_record[slot];
      double fn = 0.0, fcap = 0.0;
      Vec3 ft;
      const double a = rp + 0.5 * gap;
      const Vec3 arm = -a * nrm;
      const Vec3 vc = v[p] + cross(w[p], arm) - wall.surface_velocity(xp + arm);
      if (gap < 0.0) {
        const Kinematics kin{nrm, -gap, vc, w[p], rp, dt};
        // the numbers of the particle's species at the walls where there are several
        const bool typed = wall_types.count > 1;
        const ContactParams& pwc = typed ? model.species_walls[wall_types.species[p]] : pw;
        const lanes::PairLawParams& pwl = typed ? wall_types.laws[wall_types.species[p]] : pw_law;
        // the law's coefficients (a wall: r* = r_p, m* = m_p), then the shared slots
        pair_lanes::LawCoefficients<double> co;
        const double m_star = Law::needs_mass ? pair_lanes::reduced_mass(inv_mass[p], 0.0) : 0.0;
        contact_coefficients(std::get<Law>(pwl.laws), -gap, rp, m_star, co);
        const ContactStiffness stiffness{
            co.elastic,           co.damping,        co.tangential_stiffness, co.tangential_damping,
            co.rolling_stiffness, co.rolling_damping};
        ContactHistory h{rec.sliding_spring, pw.rolling ? wt_rolling_spring[slot] : Vec3{}};
        const ContactForce cf = evaluate_contact(pwc, stiffness, kin, h);
        rec.sliding_spring = h.sliding_spring;
        if (pw.rolling) wt_rolling_spring[slot] = h.rolling_spring;
        fn = cf.normal_force;
        ft = cf.tangential_force;
        f += fn * nrm + ft;
        t += cross(arm, ft);
        if (pw.rolling) t -= rp * cross(nrm, cf.rolling_force);
      }
      if (wet && rec.bridge_volume > 0.0) {
        // the bridge law with the record's terms, r = 2 r_i (capillary_force)
        fcap =
            pair_lanes::capillary_magnitude(Bridge{}, gap, rec.capillary_max, rec.separation_scale,
                                            Bridge::needs_shape ? wt_shape[slot] : 0.0);
        double f_along_n = -fcap;
        if (lubrication && gap > 0.0)
          f_along_n += pair_lanes::lubrication_force(liq.viscosity, rp, gap, dot(vc, nrm));
        f += f_along_n * nrm;
      }
      wt_event[slot] =
          wet && wall.bridges && (rec.was_in_contact ? (gap >= rec.rupture_distance) : true);
      wt_active[slot] = 1;
      wt_normal_force[slot] = fn;
      wt_capillary_force[slot] = fcap;
      wt_tangential_force[slot] = ft;
    }
  };
  Vec3* xw = particles.position.data();
  const Vec3* x_build = particles.position_at_build.data();
  // f, t: gravity and walls (force_out, torque_out) plus the pair sums.
  auto finish = [=](std::size_t p, const Vec3& f, const Vec3& t, double& vmax2,
                    std::uint64_t& not_finite, double& disp2) __attribute__((always_inline)) {
    force_out[p] = f;
    torque_out[p] = t;
    if (kick) {
      // step 4: the second half kick, fused with the gather (a fused step adds the same kick
      // again: the first half kick of the next step)
      const Vec3 dv = (half * inv_mass[p]) * f, dw = (half * inv_inertia[p]) * t;
      Vec3 vp = v[p] + dv;
      Vec3 wp = w[p] + dw;
      const double v2 = norm2(vp);
      vmax2 = std::max(vmax2, v2);
      // a non-finite velocity makes the sum infinite or NaN (positions follow from velocities)
      not_finite += !(v2 + norm2(wp) < INFINITY);
      if (drift) {
        // step 1 of the next step, as System::advance does it: no other pair of this pass reads
        // p's position or velocity any more (its pairs are all done)
        vp += dv;
        wp += dw;
        xw[p] += dt * vp;
        disp2 = std::max(disp2, norm2(xw[p] - x_build[p]));
      }
      v[p] = vp;
      w[p] = wp;
    }
  };

  // One sweep over blocks of particles: the pair kernel for the rows of a block, then the
  // particles of the block, whose pairs are all done by then (a particle's other pairs lie in
  // earlier rows) and still in cache. Per block the pairs with a force, and the touching ones,
  // are listed (without branches) and added in ascending order into per-particle sums that start
  // from zero: each particle gets the sums of its pairs in ascending pair order whatever the
  // split, and most list pairs, which have no force, cost nothing there.
  //
  // Threads: thread t has the rows of particles [p_begin, p_end). Its last rows, from the first
  // with a partner in a later thread's range (the region [c0, p_end): the 250-400 rows where the
  // ranges meet in the drum), are computed first, and their terms for the later threads'
  // particles are added to those particles' sums; then the thread says so (region_ready_). A
  // thread adds to its own particles' sums (and so kicks and drifts them) only after every
  // earlier thread has said so: by then no earlier thread reads its particles' positions or
  // velocities any more, and their sums begin with the earlier threads' terms, which come first
  // in pair order. The region's own particles come last in the thread's sweep. No particle
  // waits for all threads (as the version before had some 190 wait for a barrier).
  const std::size_t block = std::max<std::size_t>(1, force_block);
  double vmax2 = 0.0, disp2 = 0.0;
  std::uint64_t not_finite = 0;
  const std::uint32_t* rows = pairs.row_start.data();
  const std::uint32_t* highest_partner = pairs.highest_partner.data();
  const std::uint32_t* first_of = pairs.first.data();
  const std::uint32_t* second_of = pairs.second.data();
  Vec3* sum_f = pair_sums_.data();
  Vec3* sum_t = sum_f + n;
  // (wall_params_ from prepare_force_pass)
  const WallKernelData wall_data{
      vec3_doubles(x), vec3_doubles(v), vec3_doubles(w), rad, uniform_radius,
      vec3_doubles(force_out), vec3_doubles(torque_out), 0, wt_particle, wt_wall,
      reinterpret_cast<double*>(wt_record), wt_gap, wt_active, wt_event, wt_normal_force,
      wt_capillary_force, vec3_doubles(wt_tangential_force),
      // (as the pair kernel's store_outputs; a servo wall reads
      // its load after every pass)
      !drift || !servo_states.empty(), wall_params_.data(), model.walls.size(), walls,
      other_wall_shapes_, pw_law, pw.rolling ? vec3_doubles(wt_rolling_spring) : nullptr, inv_mass,
      wt_shape, wall_types, wt_mesh_gap, vec3_doubles(wt_mesh_normal)};
  const FinishData finish_data{vec3_doubles(force_out),
                               vec3_doubles(torque_out),
                               0,
                               vec3_doubles(sum_f),
                               vec3_doubles(sum_t),
                               inv_mass,
                               inv_inertia,
                               vec3_doubles(v),
                               vec3_doubles(w),
                               vec3_doubles(xw),
                               vec3_doubles(x_build),
                               half,
                               dt,
                               drift};
  {
    const auto threads = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    // ranges of the pairs by the threads' shares (any split gives the same bits)
    const double t_start = omp_get_wtime();
    const std::vector<double>& share = balance_.share;  // cumulative, or empty: equal shares
    auto bound = [&](std::size_t part) {
      if (part == threads) return n;
      const double at = share.size() == threads + 1
                            ? share[part]
                            : static_cast<double>(part) / static_cast<double>(threads);
      const auto target = static_cast<std::uint32_t>(static_cast<double>(pairs.size()) * at);
      return static_cast<std::size_t>(std::lower_bound(rows, rows + n, target) - rows);
    };
    const std::size_t p_begin = bound(t), p_end = bound(t + 1);
    // the region: the rows from the first with a partner in a later thread's range
    std::size_t c0 = p_end;
    for (std::size_t i = p_begin; p_end < n && i < p_end; ++i) {
      if (highest_partner[i] >= p_end) {
        c0 = i;
        break;
      }
    }
    ForceScratch& scratch = scratch_[t];
    const std::uint64_t pass = pass_sequence_;
    std::uint64_t mesh_overflow = 0;
    // The contacts of the block's particles with the mesh walls, matched to their slots
    // (contact/contact_table.hpp): each slot's gap and normal for the wall kernels below. A
    // particle's slots of one mesh lie side by side.
    auto mesh_contacts_of_block = [&](std::size_t b, std::size_t b_end) {
      for (std::uint32_t slot = wt_start[b]; slot < wt_start[b_end];) {
        const Wall& wall = walls[wt_wall[slot]];
        if (wall.shape != WallShape::Mesh) {
          ++slot;
          continue;
        }
        const std::uint32_t p = wt_particle[slot];
        std::uint32_t end = slot + 1;
        while (end < wt_start[b_end] && wt_particle[end] == p && wt_wall[end] == wt_wall[slot])
          ++end;
        mesh_overflow += match_mesh_contacts(wall_table, wall, slot, end, x[p], rad[p],
                                             wet && wall.bridges, scratch.mesh);
        slot = end;
      }
    };
    bool earlier_done = t == 0;
    auto wait_for_earlier = [&] {  // the earlier threads' regions
      for (std::size_t u = 0; !earlier_done && u < t; ++u) region_ready_[u].wait_for(pass);
      earlier_done = true;
    };
    // The pair kernel for the rows of particles [b, b_end) into scratch s: the pairs with a
    // force and the touching ones listed, ascending, and (between outputs) the forces kept in s.
    struct BlockPairs {
      PairLists lists;
      const Vec3* force;  // pair k's at force[k - force_first]
      std::size_t force_first;
    };
    auto pair_block = [&](PairScratch& s, std::size_t b, std::size_t b_end) {
      const std::uint32_t k0 = rows[b], k1 = rows[b_end];
      if (s.with_force.size() < k1 - k0 + pair_list_room) {
        s.with_force.resize(k1 - k0 + pair_list_room);
        s.touching.resize(k1 - k0);
        s.torque.resize(6 * s.with_force.size());  // (six columns `room` apart, below)
      }
      // Between outputs the block's pair forces stay in the thread's scratch (in cache): only
      // the sums below read them.
      PairKernelData db = d;
      if (drift) {
        if (s.force.size() < k1 - k0) s.force.resize(k1 - k0);
        db.force = vec3_doubles(s.force);
        db.force_first = k0;
      }
      const std::size_t room = s.with_force.size();
      double* columns = s.torque.data();
      BlockPairs out{PairLists{s.with_force.data(),
                               s.touching.data(),
                               {columns, columns + room, columns + 2 * room, columns + 3 * room,
                                columns + 4 * room, columns + 5 * room}},
                     reinterpret_cast<const Vec3*>(db.force), db.force_first};
      kernel(db, k0, k1, out.lists);
      return out;
    };
    // The region first: its pairs, then their terms for later threads' particles, in ascending
    // order (after the earlier threads' terms, which come first in pair order).
    BlockPairs region{};
    if (c0 < p_end) {
      region = pair_block(scratch.region, c0, p_end);
      wait_for_earlier();
      const PairLists& lists = region.lists;
      for (std::size_t a = 0; a < lists.n_with_force; ++a) {
        const std::uint32_t k = lists.with_force[a], j = second_of[k];
        if (j >= p_end) sum_f[j] -= region.force[k - region.force_first];
      }
      for (std::size_t a = 0; a < lists.n_touching; ++a) {
        const std::uint32_t j = second_of[lists.touching[a]];
        if (j >= p_end)
          sum_t[j] += Vec3{lists.torque[3][a], lists.torque[4][a], lists.torque[5][a]};
      }
    }
    if (threads > 1) region_ready_[t].signal(pass);

    // The particles [b, b_end) of a block whose pairs are in `pk`: gravity, walls, the sums,
    // the finish.
    auto particles_of_block = [&](std::size_t b, std::size_t b_end, const BlockPairs& pk) {
      const std::uint32_t* with_force = pk.lists.with_force;
      const std::uint32_t* touching = pk.lists.touching;
      const std::size_t n_force = pk.lists.n_with_force, n_touching = pk.lists.n_touching;
      const Vec3* block_force = pk.force;
      const std::size_t force_first = pk.force_first;
      // Between outputs the block's particle forces and torques stay in the thread's scratch too
      // (no one reads them after a fused pass; the vector finish reads them from there).
      Vec3 *block_f = force_out, *block_t = torque_out;
      std::size_t particle_first = 0;
      WallKernelData block_walls = wall_data;
      FinishData block_finish = finish_data;
      const bool particle_scratch = drift && simd && kick;
      if (particle_scratch) {
        if (scratch.particle_force.size() < 2 * (b_end - b))
          scratch.particle_force.resize(2 * (b_end - b));
        block_f = scratch.particle_force.data();
        block_t = block_f + (b_end - b);
        particle_first = b;
        block_walls.force = block_finish.force = vec3_doubles(block_f);
        block_walls.torque = block_finish.torque = vec3_doubles(block_t);
        block_walls.force_first = block_finish.force_first = b;
      }
      if (meshes) mesh_contacts_of_block(b, b_end);
      // gravity, then the block's wall entries in a straight loop (ordered by particle and wall)
      if (uniform_mass) {
        for (std::size_t p = b; p < b_end; ++p) {
          block_f[p - particle_first] = weight;
          block_t[p - particle_first] = {};
        }
      } else {
        for (std::size_t p = b; p < b_end; ++p) {
          // (a fixed particle, 1/m = 0, has no weight)
          block_f[p - particle_first] = inv_mass[p] > 0.0 ? (1.0 / inv_mass[p]) * g : Vec3{};
          block_t[p - particle_first] = {};
        }
      }
      if (simd) {  // the same, a vector's lanes at a time
        wall_kernel_simd(block_walls, wt_start[b], wt_start[b_end]);
      } else {
        pair_lanes::with_laws(pw_law.contact_law, pw_law.bridge_law, [&](auto cl, auto bl) {
          for (std::uint32_t slot = wt_start[b]; slot < wt_start[b_end]; ++slot) {
            const std::uint32_t p = wt_particle[slot];
            wall_entry(cl, bl, slot, block_f[p - particle_first], block_t[p - particle_first]);
          }
        });
      }
      // the block's particles' sums may start with terms of earlier threads' regions
      wait_for_earlier();
      // Row by row (the lists ascend, so a row's pairs come together): the sum of the row's
      // particle i is loaded once, kept in registers over the row and stored once. The same
      // additions in the same order as one by one in memory, without a store-to-load chain
      // through sum_f[i] (these sums 10 % faster here); the partners j of a row all differ.
      // (The same for the torques is slower: few touching pairs share a row.) A partner in a
      // later range got its term in the region's sums.
      for (std::size_t a = 0; a < n_force;) {
        const std::uint32_t i = first_of[with_force[a]];
        Vec3 si = sum_f[i];
        for (; a < n_force && first_of[with_force[a]] == i; ++a) {
          const std::uint32_t k = with_force[a], j = second_of[k];
          const Vec3 fk = block_force[k - force_first];
          si += fk;
          if (j < p_end) sum_f[j] -= fk;
        }
        sum_f[i] = si;
      }
      for (std::size_t a = 0; a < n_touching; ++a) {
        const std::uint32_t k = touching[a], i = first_of[k], j = second_of[k];
        sum_t[i] += Vec3{pk.lists.torque[0][a], pk.lists.torque[1][a], pk.lists.torque[2][a]};
        if (j < p_end)
          sum_t[j] += Vec3{pk.lists.torque[3][a], pk.lists.torque[4][a], pk.lists.torque[5][a]};
      }
      if (simd && kick) {  // the same, eight particles at a time
        FinishResult r;
        finish_simd(block_finish, b, b_end, r);
        vmax2 = std::max(vmax2, r.max_speed2);
        disp2 = std::max(disp2, r.displacement2);
        not_finite += r.not_finite;
        return;
      }
      for (std::size_t p = b; p < b_end; ++p) {
        finish(p, force_out[p] + sum_f[p], torque_out[p] + sum_t[p], vmax2, not_finite, disp2);
        sum_f[p] = {};
        sum_t[p] = {};
      }
    };
    for (std::size_t b = p_begin; b < c0; b += block) {
      const std::size_t b_end = std::min(b + block, c0);
      particles_of_block(b, b_end, pair_block(scratch.block, b, b_end));
    }
    if (c0 < p_end) particles_of_block(c0, p_end, region);
    if (balance_.seconds.size() == threads) balance_.seconds[t] = omp_get_wtime() - t_start;
    return PassPart{vmax2,           disp2,
                    not_finite,      rows[p_begin],
                    rows[p_end],     wt_start[p_begin],
                    wt_start[p_end], {p_begin, p_end},
                    mesh_overflow};
  }
}

// Load balance of the force pass: the threads' ranges follow their measured times (the split
// changes no bits, only who computes what). Shares move halfway to those that would have
// equalised the last pass's times.
void System::LoadBalance::prepare(std::size_t threads) {
  if (seconds.size() == threads) {
    // (a thread that does not report: no update)
    std::fill(seconds.begin(), seconds.end(), 0.0);
    return;
  }
  seconds.assign(threads, 0.0);
  share.assign(threads + 1, 0.0);
  for (std::size_t t = 0; t <= threads; ++t)
    share[t] = static_cast<double>(t) / static_cast<double>(threads);
}

void System::LoadBalance::update() {
  if (seconds.size() < 2) return;
  rebalance(share, seconds);
}

void System::LoadBalance::rebalance(std::vector<double>& cumulative,
                                    const std::vector<double>& time) {
  const std::size_t threads = time.size();
  // the time per unit of share of each thread; the new shares are inversely proportional
  speed.resize(threads);  // (kept between passes: no allocation per step)
  double total = 0.0;
  for (std::size_t t = 0; t < threads; ++t) {
    const double width = cumulative[t + 1] - cumulative[t];
    if (!(time[t] > 0.0) || !(width > 0.0)) return;
    speed[t] = width / time[t];
    total += speed[t];
  }
  double at = 0.0;
  for (std::size_t t = 0; t + 1 < threads; ++t) {
    at += speed[t] / total;
    cumulative[t + 1] = std::clamp(0.5 * cumulative[t + 1] + 0.5 * at, 0.0, 1.0);
  }
}

void System::compute_forces() {
  force_pass(false);
}

}  // namespace wetdem
