#include "wetdem/engine/system.hpp"

#include "wetdem/engine/wall_loads.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <numeric>

#include "wetdem/boundary/periodic.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/engine/wall_loads.hpp"
#include "wetdem/neighbor/linked_cells.hpp"
#include "wetdem/scene/random_placement.hpp"
#include "wetdem/scene/species.hpp"

namespace wetdem {

void System::initialize() {
  servo_states.assign(
      static_cast<std::size_t>(std::count_if(model.walls.begin(), model.walls.end(),
                                             [](const Wall& w) { return w.servo.on(); })),
      ServoState{});
  pairs.rolling = model.particle_particle.rolling;
  wall_table.rolling = model.particle_wall.rolling;
  pairs.shaped = wall_table.shaped =
      model.liquid.enabled && bridge_law_needs_shape(model.liquid.pair_law.kind);
  wall_table.walls = model.walls.size();
  const auto servos = static_cast<std::size_t>(std::count_if(
      model.walls.begin(), model.walls.end(), [](const Wall& w) { return w.servo.on(); }));
  if (servo_states.size() != servos)
    throw RunError(
        fmt::format("the checkpoint has {} servo walls, the case {}", servo_states.size(), servos));
  liquid_walls_ = false;
  for (const auto& w : model.walls) liquid_walls_ = liquid_walls_ || w.bridges;
  update_walls(time);
  pour_first_id = 0;
  for (const std::uint32_t id : particles.id) pour_first_id = std::max(pour_first_id, id + 1);
  particles.number_in_order();
  rebuild_neighbors(model.sort_interval > 0);
  // The forces of the start state, for the first half-kick. The pass also advances the sliding
  // and rolling springs by v_t dt, as every step's pass does; at the start that would be one
  // increment more than the steps taken (a particle file that starts touching with tangential
  // velocity): the springs are kept as they were.
  std::vector<Vec3> pair_sliding(pairs.size()), wall_sliding(wall_table.record.size());
  for (std::size_t k = 0; k < pair_sliding.size(); ++k)
    pair_sliding[k] = pairs.record[k].sliding_spring;
  for (std::size_t k = 0; k < wall_sliding.size(); ++k)
    wall_sliding[k] = wall_table.record[k].sliding_spring;
  const std::vector<Vec3> pair_rolling = pairs.rolling_spring,
                          wall_rolling = wall_table.rolling_spring;
  compute_forces();
  if (!servo_states.empty()) measure_servo_loads();
  for (std::size_t k = 0; k < pair_sliding.size(); ++k)
    pairs.record[k].sliding_spring = pair_sliding[k];
  for (std::size_t k = 0; k < wall_sliding.size(); ++k)
    wall_table.record[k].sliding_spring = wall_sliding[k];
  pairs.rolling_spring = pair_rolling;
  wall_table.rolling_spring = wall_rolling;
  // (what the first list build poured is in the total; what it let out through the outlet is
  // added back: the audit is initial + poured later = now + removed)
  initial_liquid = liquid_total() + removed_liquid;
}

void System::restore() {
  if (wall_table.walls != model.walls.size())
    throw RunError(fmt::format("the checkpoint has {} walls, the case {}", wall_table.walls,
                               model.walls.size()));
  const auto servos = static_cast<std::size_t>(std::count_if(
      model.walls.begin(), model.walls.end(), [](const Wall& w) { return w.servo.on(); }));
  if (servo_states.size() != servos)
    throw RunError(
        fmt::format("the checkpoint has {} servo walls, the case {}", servo_states.size(), servos));
  liquid_walls_ = false;
  for (const auto& w : model.walls) liquid_walls_ = liquid_walls_ || w.bridges;
  // a checkpoint holds rolling springs exactly when its case has rolling resistance
  const bool pp_springs = !pairs.rolling_spring.empty(),
             pw_springs = !wall_table.rolling_spring.empty();
  if ((pp_springs && !model.particle_particle.rolling) ||
      (pw_springs && !model.particle_wall.rolling))
    throw RunError("the checkpoint has rolling springs but its case no rolling resistance");
  pairs.rolling = model.particle_particle.rolling;
  wall_table.rolling = model.particle_wall.rolling;
  if (pairs.rolling && pairs.rolling_spring.size() != pairs.size())
    throw RunError("the checkpoint lacks the rolling springs of its case");
  if (wall_table.rolling && wall_table.rolling_spring.size() != wall_table.size())
    throw RunError("the checkpoint lacks the particle-wall rolling springs of its case");
  // the capillary terms kept beside V_b, which checkpoints do not hold
  pairs.shaped = wall_table.shaped =
      model.liquid.enabled && bridge_law_needs_shape(model.liquid.pair_law.kind);
  pairs.capillary_shape.assign(pairs.shaped ? pairs.size() : 0, 0.0);
  wall_table.capillary_shape.assign(wall_table.shaped ? wall_table.size() : 0, 0.0);
  const auto& rad = particles.radius;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const double shape =
        refresh_capillary_terms(pairs.record[k], pairs.bridge_volume[k], pair_bridge_law_of(k),
                                bridge_pair_radius(rad[pairs.first[k]], rad[pairs.second[k]]));
    if (pairs.shaped) pairs.capillary_shape[k] = shape;
  }
  for (std::size_t s = 0; s < wall_table.size(); ++s) {
    const double shape =
        refresh_capillary_terms(wall_table.record[s], wall_table.record[s].bridge_volume,
                                wall_bridge_law_of(s), 2.0 * rad[wall_table.particle[s]]);
    if (wall_table.shaped) wall_table.capillary_shape[s] = shape;
  }
  // mesh walls' slots: a checkpoint of a case without mesh walls (--from a case that made a wall
  // a mesh) has none, and its entries start with no contact kept; those of a case that has no
  // mesh walls any more are dropped
  const bool meshes = std::any_of(model.walls.begin(), model.walls.end(),
                                  [](const Wall& w) { return w.shape == WallShape::Mesh; });
  WallTable& wt = wall_table;
  for (std::size_t q = 1; q < wt.size(); ++q)
    if (wt.particle[q] == wt.particle[q - 1] && wt.wall[q] == wt.wall[q - 1] &&
        model.walls[wt.wall[q]].shape != WallShape::Mesh)
      throw RunError(fmt::format(
          "the checkpoint has several entries of one particle with wall '{}', which is no mesh",
          model.walls[wt.wall[q]].name));
  if (meshes != wt.meshes) {
    wt.meshes = meshes;
    wt.mesh_feature.assign(meshes ? wt.size() : 0, no_mesh_feature);
    wt.mesh_point.assign(meshes ? wt.size() : 0, {});
    wt.mesh_normal.assign(meshes ? wt.size() : 0, {});
    if (!meshes) mesh_rebuild_due = false;
  }
  wt.mesh_gap.assign(meshes ? wt.size() : 0, INFINITY);
  // the image shifts, which checkpoints do not hold: the minimum images of the saved positions
  // are those of the last build (no pair moves half a period between builds)
  set_image_shifts();
  update_walls(time);
  cache_mesh_candidates(wall_table, model.walls, particles.position, particles.radius, model.skin);
}

void System::update_servos() {
  std::size_t j = 0;
  for (const Wall& wall : model.walls) {
    if (!wall.servo.on()) continue;
    ServoState& st = servo_states[j++];
    st.speed = wall.servo.speed(st.load);
    st.displacement += st.speed * model.dt;
  }
}

void System::measure_servo_loads() {
  std::size_t j = 0;
  for (std::size_t w = 0; w < model.walls.size(); ++w) {
    if (!model.walls[w].servo.on()) continue;
    // the particles' force on the wall against its axis (engine/wall_loads.hpp)
    servo_states[j++].load = -dot(wall_force(*this, w), model.walls[w].servo.axis);
  }
}

void System::update_walls(double t) {
  // (walls/wall_motion.hpp: the geometry at its place plus d(t), the contacts with its velocity)
  // (a turn moves a mesh's geometry only: Wall::turn, the frame its queries are made in)
  std::size_t servo = 0;
  for (auto& w : model.walls)
    if (w.servo.on()) {
      const ServoState& st = servo_states.at(servo++);
      w.point = w.home + st.displacement * w.servo.axis;
      w.velocity = w.home_velocity + st.speed * w.servo.axis;
    }
  for (auto& w : model.walls)
    if (w.motion.moves()) {
      w.point = w.home + w.motion.displacement(t);
      w.velocity = w.home_velocity + w.motion.velocity_at(t);
      if (w.motion.turns()) {
        w.turn = Rotation::about(w.motion.axis, w.motion.angle(t));
        w.angular_velocity = w.motion.angular_velocity_at(t) * w.motion.axis;
      }
    }
  if (!model.drum.enabled) return;
  const double omega = model.drum.angular_velocity(t);
  for (auto& w : model.walls)
    if (w.turns_with_drum) {
      w.angular_velocity = {0.0, 0.0, omega};
      if (w.shape == WallShape::Mesh)
        w.turn = Rotation::about({0.0, 0.0, 1.0}, model.drum.angle(t));
    }
}

void System::rebuild_neighbors(bool sort) {
  std::size_t n = particles.size();
  const PeriodicBox& box = model.periodic;
  // periodic boundaries: positions come back into the box here, and only here (a pair's image
  // shift then holds until the next build)
  if (box.any())
    for (std::size_t i = 0; i < n; ++i) box.wrap(particles.position[i], particles.image[i]);
  // a domain decomposition: the particles go to their ranks first (this rank's tables are then
  // those of its new particles, in their order)
  bool removed = false;
  if (ranks != nullptr) {
    ranks->migrate(*this);
    n = particles.size();
    removed = true;
  }
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  // the outlet: particles leave (or come back at the top) here, before the list is built
  if (model.outflow.enabled) {
    std::vector<std::uint32_t> stay = apply_outflow();
    if (stay.size() < n) {
      particles.permute(stay);
      order = std::move(stay);
      n = particles.size();
      removed = true;
    }
  }
  if (model.pour.enabled) {
    const std::size_t added = apply_pour();
    for (std::size_t k = 0; k < added; ++k) order.push_back(no_old_index);
    n = particles.size();
    removed = removed || added > 0;  // (a table of another size: the fresh rebuild)
  }
  if (sort && (n > 0 || ranks != nullptr)) {
    double r_max = n > 0 ? *std::max_element(particles.radius.begin(), particles.radius.end()) : 0;
    if (ranks != nullptr) r_max = ranks->max_over_ranks(r_max);
    const double cell = 2.0 * r_max + model.skin;
    const CellGrid grid =
        ranks != nullptr ? ranks->sort_grid(*this, cell) : make_grid(particles.position, cell);
    std::vector<std::uint64_t> key;
    const std::vector<std::uint32_t> sorted =
        sort_order(particles.position, particles.id, grid, model.sort_order, key);
    particles.permute(sorted);
    for (std::size_t k = 0; k < n; ++k) particles.order_code[k] = key[sorted[k]];
    std::vector<std::uint32_t> composed(n);  // (no_old_index stays: sorted[k] < n)
    for (std::size_t k = 0; k < n; ++k) composed[k] = order[sorted[k]];
    order = std::move(composed);
  }
  std::vector<std::uint32_t> start, partner;
  if (box.any())
    find_pairs_periodic(particles.position, particles.radius, model.skin, box, start, partner);
  else
    find_pairs(particles.position, particles.radius, model.skin, start, partner);
  // particles in their old order (no sort): the records move within the table (no new table,
  // whose fresh pages cost more than the moves where the table is large)
  if (sort || removed || pairs.row_start.size() != n + 1) {
    PairTable fresh;
    rebuild_pair_table(fresh, start, partner, pairs, order, n);
    pairs = std::move(fresh);
  } else {
    rebuild_pair_table_in_place(pairs, start, partner, n);
  }
  WallTable fresh_walls;
  rebuild_wall_table(fresh_walls, model.walls, particles.position, particles.radius, model.skin,
                     wall_table, order);
  wall_table = std::move(fresh_walls);
  particles.position_at_build = particles.position;
  set_image_shifts();
  ++rebuilds;
  mesh_rebuild_due = false;
  if (ranks != nullptr) {
    ranks->after_rebuild(*this);
    // (the hand-over made the rank's table anew, without the candidates the build found)
    cache_mesh_candidates(wall_table, model.walls, particles.position, particles.radius,
                          model.skin);
  }
}

std::vector<std::uint32_t> System::apply_outflow() {
  const OutflowModel& o = model.outflow;
  Particles& p = particles;
  const std::size_t n = p.size();
  auto inside = [](const Vec3& x, const Vec3& lo, const Vec3& hi) {
    return x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
  };
  std::vector<std::uint32_t> leaving;
  for (std::size_t i = 0; i < n; ++i)
    if (!p.fixed(i) && inside(p.position[i], o.lower, o.upper))
      leaving.push_back(static_cast<std::uint32_t>(i));
  std::vector<std::uint32_t> stay;
  if (leaving.empty()) {
    stay.resize(n);
    std::iota(stay.begin(), stay.end(), 0u);
    return stay;
  }
  // in the order of their ids (the liquid given to partners' films is summed in that order)
  std::sort(leaving.begin(), leaving.end(),
            [&](std::uint32_t a, std::uint32_t b) { return p.id[a] < p.id[b]; });
  std::vector<std::uint8_t> gone(n, 0);  // 1: left (or put back) already
  std::vector<std::uint8_t> leaves(n, 0);
  for (const std::uint32_t i : leaving) leaves[i] = 1;
  // where a reinserted particle may go: clear of every particle that stays where it is
  PlacementScene scene;
  if (o.reinsert) {
    for (std::size_t i = 0; i < n; ++i)
      if (!leaves[i]) {
        scene.position.push_back(p.position[i]);
        scene.radius.push_back(p.radius[i]);
      }
    scene.walls = &model.walls;
    scene.box = model.periodic;
  }
  for (const std::uint32_t i : leaving) {
    double liquid = p.film_volume[i];
    // its bridges: half of each to the partner's film (all of it when the partner has gone)
    pairs.for_each_pair(i, [&](std::uint32_t k) {
      const std::uint32_t j = pairs.first[k] == i ? pairs.second[k] : pairs.first[k];
      const double v = pairs.bridge_volume[k];
      if (v > 0.0) {
        if (gone[j]) {
          liquid += v;
        } else {
          const double half = 0.5 * v;
          liquid += half;
          p.film_volume[j] += v - half;
        }
      }
      pairs.record[k] = PairRecord{};
      pairs.bridge_volume[k] = 0.0;
      pairs.was_in_contact[k] = 0;
      pairs.active[k] = 0;
      pairs.force[k] = {};
      pairs.normal_force[k] = 0.0;
      pairs.capillary_force[k] = 0.0;
      if (pairs.rolling) pairs.rolling_spring[k] = {};
      if (pairs.shaped) pairs.capillary_shape[k] = 0.0;
    });
    for (std::uint32_t s = wall_table.start[i]; s < wall_table.start[i + 1]; ++s) {
      liquid += wall_table.record[s].bridge_volume;
      wall_table.record[s] = ContactRecord{};
      wall_table.active[s] = 0;
      wall_table.normal_force[s] = 0.0;
      wall_table.capillary_force[s] = 0.0;
      wall_table.tangential_force[s] = {};
      if (wall_table.rolling) wall_table.rolling_spring[s] = {};
      if (wall_table.shaped) wall_table.capillary_shape[s] = 0.0;
    }
    gone[i] = 1;
    OutflowEvent e;
    e.time = time;
    e.id = p.id[i];
    e.mass = p.mass(i);
    e.liquid = liquid;
    e.position = p.unwrapped_position(i, model.periodic);
    e.velocity = p.velocity[i];
    if (o.reinsert) {
      // a random free place from the seed, the id and the count (no engine state to keep)
      Random rng(o.seed ^ (0x9e3779b97f4a7c15ULL * (reinserted_count + 1)) ^
                 (static_cast<std::uint64_t>(p.id[i]) << 32));
      PlacementRegion region;
      region.lower = o.reinsert_lower;
      region.upper = o.reinsert_upper;
      Vec3 x;
      try {
        x = place_randomly({p.radius[i]}, region, scene, rng, "outflow.reinsert", 1000)[0];
      } catch (const InputError& err) {
        throw RunError(fmt::format("at t = {:.6g} s particle {} cannot be reinserted: {}", time,
                                   p.id[i], err.what()));
      }
      p.position[i] = x;
      p.velocity[i] = o.reinsert_velocity;
      p.angular_velocity[i] = {};
      p.film_volume[i] = liquid;
      p.image[i] = {};
      ++reinserted_count;
      e.reinserted = true;
    } else {
      p.film_volume[i] = 0.0;
      removed_liquid += liquid;
      removed_mass += e.mass;
      ++removed_count;
    }
    outflow_events.push_back(e);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!leaves[i] || o.reinsert) stay.push_back(static_cast<std::uint32_t>(i));
  return stay;
}

bool System::pour_due_now() const {
  const PourModel& o = model.pour;
  if (poured_count >= o.count || time < o.start) return false;
  const double now = std::floor(o.rate * (time - o.start));
  const double before =
      time - model.dt < o.start ? -1.0 : std::floor(o.rate * (time - model.dt - o.start));
  return now > before;
}

std::size_t System::apply_pour() {
  const PourModel& o = model.pour;
  if (time < o.start || poured_count >= o.count) return 0;
  const double due_d = std::floor(o.rate * (time - o.start)) + 1.0;  // (one at the start)
  const auto due = std::min<std::uint64_t>(
      o.count, due_d >= 1.8e19 ? o.count : static_cast<std::uint64_t>(due_d));
  if (due <= poured_count) return 0;
  PlacementScene scene;
  scene.position = particles.position;
  scene.radius = particles.radius;
  scene.walls = &model.walls;
  scene.box = model.periodic;
  PlacementRegion region;
  region.lower = o.lower;
  region.upper = o.upper;
  std::size_t added = 0;
  while (poured_count < due) {
    // the radius and the place from the seed and the particle's number (no engine state)
    Random rng(o.seed ^ (0xd1b54a32d192ed03ULL * (poured_count + 1)));
    double r = o.radius;
    if (o.distribution == "list" && !o.radius_list.empty()) {
      const auto k =
          static_cast<std::size_t>(rng.uniform() * static_cast<double>(o.radius_list.size()));
      r = o.radius_list[std::min(k, o.radius_list.size() - 1)];
    } else if (o.distribution == "normal") {
      for (;;) {
        const double z = rng.normal();
        if (std::fabs(z) <= 3.0) {
          r = o.radius + o.radius_std * z;
          break;
        }
      }
    }
    // several species: the species from the seed and the number (scene/species.hpp; numbers
    // from 2^40 on, apart from the scene's initial particles), its radius and density
    std::uint8_t kind = 0;
    double density = o.density;
    if (model.species.size() > 1) {
      kind = draw_species(model.species, o.seed, (std::uint64_t{1} << 40) + poured_count);
      const SpeciesModel& k = model.species[kind];
      density = k.density;
      r = k.radius;
      if (k.radius_std > 0.0)
        for (;;) {
          const double z = rng.normal();
          if (std::fabs(z) <= 3.0) {
            r = k.radius + k.radius_std * z;
            break;
          }
        }
    }
    std::vector<Vec3> x;
    try {
      x = place_randomly({r}, region, scene, rng, "pour", 200);
    } catch (const InputError&) {
      break;  // the box is full now: the rest wait for the next list build
    }
    particles.add(pour_first_id + static_cast<std::uint32_t>(poured_count), x[0], o.velocity, {}, r,
                  density, o.film_volume, false, kind);
    initial_liquid += o.film_volume;
    ++poured_count;
    ++added;
  }
  return added;
}

void System::set_image_shifts() {
  const PeriodicBox& box = model.periodic;
  if (!box.any()) {
    pairs.image_shift.clear();
    return;
  }
  const auto& x = particles.position;
  pairs.image_shift.resize(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k)
    pairs.image_shift[k] = box.shift_of(x[pairs.first[k]] - x[pairs.second[k]]);
}

namespace {
double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void System::advance(bool fuse_next) {
  const std::size_t n = particles.size();
  double clock = profile ? wall_seconds() : 0.0;
  // adds the time since the last mark to `stage` when profiling
  auto mark = [&](double& stage) {
    if (!profile) return;
    const double now = wall_seconds();
    stage += now - clock;
    clock = now;
  };
  const double dt = model.dt;
  const double half = 0.5 * dt;
  auto& x = particles.position;
  auto& v = particles.velocity;
  auto& w = particles.angular_velocity;
  const auto& f = particles.force;
  const auto& t = particles.torque;
  const auto& im = particles.inv_mass;
  const auto& ii = particles.inv_inertia;

  // 1. kick-drift, and the largest displacement since the last list build (done already when
  // the last step fused it into its force pass)
  double disp2 = drift_disp2_;
  if (!drifted_) {
    disp2 = 0.0;
    const auto& xb = particles.position_at_build;
#pragma omp parallel for schedule(static) reduction(max : disp2) if (n >= parallel_threshold)
    for (std::size_t i = 0; i < n; ++i) {
      v[i] += (half * im[i]) * f[i];
      w[i] += (half * ii[i]) * t[i];
      x[i] += dt * v[i];
      disp2 = std::max(disp2, norm2(x[i] - xb[i]));
    }
  }
  drifted_ = false;
  mark(stage_times.kick_drift);
  // 2. neighbour update, when any particle moved half the skin since the last build (on any
  // rank)
  bool due = rebuild_due(disp2);
  if (ranks != nullptr) due = ranks->max_over_ranks(due ? 1.0 : 0.0) > 0.0;
  if (due) {
    const bool sort = model.sort_interval > 0 &&
                      (rebuilds % static_cast<std::uint64_t>(model.sort_interval)) == 0;
    rebuild_neighbors(sort);
  }
  mark(stage_times.neighbors);
  // 3. forces at the new time, 4. kick
  ++step;
  time = static_cast<double>(step) * dt;
  if (!servo_states.empty()) update_servos();
  update_walls(time);
  const KickResult k = force_pass(true, fuse_next);
  drifted_ = fuse_next;
  drift_disp2_ = k.displacement2;
  check_kick(k);
  if (!servo_states.empty()) measure_servo_loads();
  mark(stage_times.force_pass);
  // 5. bridge stage
  if (model.liquid.enabled) bridge_stage();
  mark(stage_times.bridge_stage);
  stage_times.steps += profile;
  if (ranks != nullptr) {
    ranks->after_step(*this);
    // (a fused step's drift moved the ghosts by their partial forces; they have their owners'
    // positions now, and the largest displacement is taken again over them all)
    if (drifted_) {
      double d2 = 0.0;
      const auto& xb = particles.position_at_build;
      for (std::size_t i = 0; i < particles.size(); ++i) d2 = std::max(d2, norm2(x[i] - xb[i]));
      drift_disp2_ = d2;
    }
  }
}

void System::check_kick(const KickResult& k) const {
  if (k.finite && k.max_speed2 <= model.max_speed * model.max_speed) return;
  check_blow_up();
  // a fused step has moved on to the half step, where the offending speed may have changed
  throw RunError(fmt::format(
      "numeric blow-up: a particle reached speed {:.4g} m/s (simulation.max_speed = {} m/s) "
      "or a non-finite velocity at t = {:.9g} s (step {})",
      std::sqrt(k.max_speed2), model.max_speed, time, step));
}

std::uint64_t System::advance_many(std::uint64_t count, const volatile std::sig_atomic_t* stop) {
  const bool team = omp_get_max_threads() > 1 && particles.size() >= parallel_threshold;
  std::uint64_t done = 0;
  if (ranks != nullptr) {  // (a rank's part: the exchanges between the steps, no team)
    for (; done < count; ++done) advance(done + 1 < count);
    return done;
  }
  while (done < count) {
    if (team && drifted_ && !rebuild_due(drift_disp2_)) {
      done += team_steps(count - done, stop);
      if (!drifted_) break;  // the last step, or stopped
      continue;              // a rebuild is due: a step of its own
    }
    const bool fuse = done + 1 < count && !(stop != nullptr && *stop != 0);
    advance(fuse);
    ++done;
    if (!fuse) break;
  }
  return done;
}

// The team: every thread runs each step's force pass part and finds the bridge events of its
// particles; after a spinning barrier thread 0 combines the results and checks them, every
// thread applies its local events (thread 0 the cross ones, between barriers of their own), and
// thread 0 prepares the next step, before the barrier that ends the step (what advance() does
// between its parallel regions). The same operations in the same order as advance(true) steps,
// so the same bits.
std::uint64_t System::team_steps(std::uint64_t count, const volatile std::sig_atomic_t* stop) {
  const bool wet = model.liquid.enabled;
  const auto max_threads = static_cast<std::size_t>(omp_get_max_threads());
  std::uint64_t done = 0;
  bool go = true, fuse = false;
  std::exception_ptr error;
  double clock = 0.0;
#ifndef NDEBUG
  double liquid_before = 0.0;
#endif
  // thread 0, before each step's pass (steps 3, as advance() does them)
  auto begin_step = [&] {
    fuse = done + 1 < count && !(stop != nullptr && *stop != 0);
    ++step;
    time = static_cast<double>(step) * model.dt;
    if (!servo_states.empty()) update_servos();
    update_walls(time);
    prepare_force_pass(done > 0);  // (nothing changes the bodies within the region)
    if (wet) prepare_bridge_events(max_threads);
  };
  if (profile) clock = wall_seconds();
  begin_step();
  // thread 0, after each step's pass: step 4's checks
  auto end_step = [&](std::size_t threads) {
    balance_.update();
    KickResult k;
    std::uint64_t not_finite = 0;
    for (std::size_t t = 0; t < threads; ++t) {
      k.max_speed2 = std::max(k.max_speed2, pass_parts_[t].max_speed2);
      k.displacement2 = std::max(k.displacement2, pass_parts_[t].displacement2);
      not_finite += pass_parts_[t].not_finite;
    }
    k.finite = not_finite == 0;
    std::uint64_t mesh_overflow = 0;
    for (std::size_t t = 0; t < threads; ++t) mesh_overflow += pass_parts_[t].mesh_overflow;
    note_mesh_overflow(mesh_overflow);
    if (!servo_states.empty()) measure_servo_loads();
    drifted_ = fuse;
    drift_disp2_ = k.displacement2;
    check_kick(k);
    if (profile) {
      const double now = wall_seconds();
      stage_times.force_pass += now - clock;
      clock = now;
    }
  };
  // thread 0, after its share of the bridge events (all threads apply theirs): whether a next
  // step runs, and its preparation, which touches no liquid (the others may still apply theirs)
  auto next_step = [&] {
    ++done;
    if (profile) {
      const double now = wall_seconds();
      stage_times.bridge_stage += now - clock;
      clock = now;
      ++stage_times.steps;
    }
    go = fuse && done < count && !rebuild_due(drift_disp2_);
    if (go) begin_step();
  };
#pragma omp parallel
  {
    const auto threads = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    while (go) {  // (written by thread 0 alone, before the barrier that ends each step)
      pass_parts_[t] = force_pass_part(true, fuse);
      if (wet) {  // (the flags this thread's part of the pass set)
        const PassPart& part = pass_parts_[t];
        find_bridge_events(t, part.pair_begin, part.pair_end, part.wall_begin, part.wall_end,
                           part.range);
#ifndef NDEBUG
        if (t == 0)
          liquid_before = liquid_total();  // (no thread changes liquid before the barrier)
#endif
      }
      pass_barrier_.wait(static_cast<int>(threads));
      if (t == 0) {
        try {
          end_step(threads);
        } catch (...) {
          error = std::current_exception();
        }
      }
      if (wet) apply_bridge_events_team(t, threads);  // (all threads, with error or not)
#ifndef NDEBUG
      if (wet) {
        pass_barrier_.wait(static_cast<int>(threads));
        if (t == 0 && !error) {
          try {
            check_liquid_kept(liquid_before);
          } catch (...) {
            error = std::current_exception();
          }
        }
      }
#endif
      if (t == 0) {
        if (error)
          go = false;
        else
          next_step();
      }
      pass_barrier_.wait(static_cast<int>(threads));
    }
  }
  if (error) std::rethrow_exception(error);
  return done;
}

void System::check_blow_up() const {
  // the first offending particle by id, so the message does not depend on the internal order
  std::int64_t worst = -1;
  std::string what;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Vec3& x = particles.position[i];
    const Vec3& v = particles.velocity[i];
    std::string why;
    if (!is_finite(x) || !is_finite(v) || !is_finite(particles.angular_velocity[i]))
      why = "a non-finite position or velocity";
    else if (norm(v) > model.max_speed)
      why = fmt::format("speed {:.4g} m/s above simulation.max_speed = {} m/s", norm(v),
                        model.max_speed);
    if (!why.empty() &&
        (worst < 0 || particles.id[i] < particles.id[static_cast<std::size_t>(worst)])) {
      worst = static_cast<std::int64_t>(i);
      what = why;
    }
  }
  if (worst < 0) return;
  const auto i = static_cast<std::size_t>(worst);
  throw RunError(fmt::format(
      "numeric blow-up: particle {} has {} at t = {:.9g} s (step {}), position ({:.6g}, {:.6g}, "
      "{:.6g}) m. Usual causes: a time step too close to t_c/2 (simulation.time_step), "
      "overlapping initial particles, or a stiffness far from the material's",
      particles.id[i], what, time, step, particles.position[i].x, particles.position[i].y,
      particles.position[i].z));
}

double System::liquid_total() const {
  double film = 0.0, bridge = 0.0;
  for (double vf : particles.film_volume) film += vf;
  for (double vb : pairs.bridge_volume) bridge += vb;
  for (const auto& r : wall_table.record) bridge += r.bridge_volume;
  return film + bridge;
}

namespace {
template <class T>
std::size_t bytes_of(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

std::size_t System::memory_bytes() const {
  const Particles& p = particles;
  std::size_t b = bytes_of(p.id) + bytes_of(p.position) + bytes_of(p.velocity) +
                  bytes_of(p.angular_velocity) + bytes_of(p.force) + bytes_of(p.torque) +
                  bytes_of(p.radius) + bytes_of(p.inv_mass) + bytes_of(p.inv_inertia) +
                  bytes_of(p.film_volume) + bytes_of(p.position_at_build) + bytes_of(p.image) +
                  bytes_of(p.ruptures) + bytes_of(p.released_liquid);
  const PairTable& t = pairs;
  b += bytes_of(t.row_start) + bytes_of(t.first) + bytes_of(t.second) + bytes_of(t.record) +
       bytes_of(t.bridge_volume) + bytes_of(t.was_in_contact) + bytes_of(t.incidence_start) +
       bytes_of(t.incidence) + bytes_of(t.highest_partner) + bytes_of(t.force) + bytes_of(t.gap) +
       bytes_of(t.normal_force) + bytes_of(t.capillary_force) + bytes_of(t.event) +
       bytes_of(t.active) + bytes_of(t.rolling_spring) + bytes_of(t.capillary_shape) +
       bytes_of(t.image_shift);
  const WallTable& w = wall_table;
  b += bytes_of(w.start) + bytes_of(w.particle) + bytes_of(w.wall) + bytes_of(w.record) +
       bytes_of(w.gap) + bytes_of(w.normal_force) + bytes_of(w.capillary_force) +
       bytes_of(w.tangential_force) + bytes_of(w.event) + bytes_of(w.active) +
       bytes_of(w.rolling_spring) + bytes_of(w.capillary_shape) + bytes_of(w.mesh_feature) +
       bytes_of(w.mesh_point) + bytes_of(w.mesh_normal) + bytes_of(w.mesh_gap) +
       bytes_of(event_next_) + bytes_of(wall_params_);
  for (const auto& part : bridge_scratch_)
    b += bytes_of(part.events) + bytes_of(part.cross) + bytes_of(part.crossing) +
         bytes_of(part.share_pairs) + bytes_of(part.share_walls);
  return b;
}

Diagnostics System::diagnostics() const {
  Diagnostics d;
  d.time = time;
  const std::size_t n = particles.size();
  double vmax2 = 0.0, mass = 0.0, momentum_x = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    d.film_volume += particles.film_volume[i];
    if (particles.fixed(i)) continue;  // (at rest; its mass is infinite)
    const double m = 1.0 / particles.inv_mass[i];
    mass += m;
    momentum_x += m * particles.velocity[i].x;
    const double v2 = norm2(particles.velocity[i]);
    d.kinetic_energy += 0.5 * m * v2;
    d.rotational_energy += 0.5 / particles.inv_inertia[i] * norm2(particles.angular_velocity[i]);
    vmax2 = std::max(vmax2, v2);
  }
  d.max_speed = std::sqrt(vmax2);
  d.mean_velocity_x = mass > 0.0 ? momentum_x / mass : 0.0;
  d.pairs = static_cast<std::int64_t>(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const double vb = pairs.bridge_volume[k];
    if (pairs.gap[k] < 0.0) ++d.contacts;
    if (vb > 0.0)
      ++d.bridges;
    else if (pairs.was_in_contact[k])
      ++d.empty_contacts;
    d.bridge_volume += vb;
  }
  for (std::size_t s = 0; s < wall_table.size(); ++s) {
    const auto& r = wall_table.record[s];
    if (wall_table.gap[s] < 0.0) {
      ++d.contacts;
      ++d.wall_contacts;
    }
    if (r.bridge_volume > 0.0)
      ++d.bridges;
    else if (r.was_in_contact)
      ++d.empty_contacts;
    d.bridge_volume += r.bridge_volume;
  }
  d.liquid_total = d.film_volume + d.bridge_volume;
  // (what left through the outlet is part of the audit: initial = now + removed)
  d.liquid_error = initial_liquid > 0.0
                       ? (d.liquid_total + removed_liquid - initial_liquid) / initial_liquid
                       : 0.0;
  return d;
}

}  // namespace wetdem
