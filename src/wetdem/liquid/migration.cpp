// The bridge stage (step 5 of SPEC section 3): the formation and rupture events of capillary
// bridges, after the force pass, over every contact record, scheduled here and handed to the
// liquid-migration rule (`liquid.migration_rule`, liquid/migration_rules.hpp; the thesis' rule,
// its equations and sources: liquid/migration_thesis.hpp), which says where the liquid goes. This
// file holds no liquid arithmetic: it finds the events, orders them, re-checks each one's
// condition, gathers the rule's inputs (films, bridge volumes, V_max) and writes its results back
// (films, bridge volumes with their record terms, was_in_contact, the springs a rupture clears).
//
// Formation: a pair i, j first touching (delta >= 0, not was_in_contact), or a particle and a wall
//   whose `bridges` is true: was_in_contact = true, then the rule's form_pair_bridge /
//   form_wall_bridge from the films (i: the smaller id) and V_max (Eq. 3: the pair radius, r_i at
//   a wall); an empty contact changes nothing else.
// Rupture (s >= S_c(V_b), thesis Eq. 7): was_in_contact = false, the springs cleared; with V_b > 0
//   each particle receives the rule's release (pair_rupture_release, the smaller id first; a wall
//   bridge: wall_rupture_release), which the rule hands out over the particle's receiving bridges
//   (those that count as bridges, counts_as_bridge, but the ruptured one; its wall bridges when
//   shares_with_wall_bridges) and its film (release_to_particle); then V_b = 0.
// The rupture census: each rupture of a pair bridge with V_b > 0 counts one for both particles and
//   adds what each received to their released liquid (Particles::ruptures, released_liquid,
//   written to the analysis frames: where and how much liquid is redistributed, thesis 3.2.3).
// Events are found in the force pass (in parallel) and applied here one by one in the order of
// (min id, max id) of the two bodies (a wall counts as id 2^32 + wall index; the several
// contacts of a particle with one mesh wall then by their feature: faces, edges, vertices, each by
// its index in the mesh, BridgeEvent::key_c), so the result does not depend on the thread count
// or the particles' internal order. Each event's condition is
// checked again when it is applied: liquid added by an earlier event only grows V_b and S_c.
// Between list rebuilds (System::team_steps) the threads apply the events that touch only their
// own particles' data side by side, and thread 0 the others in between: each datum sees the
// same events in the same order (apply_bridge_events_team).
#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "wetdem/core/error.hpp"
#include "wetdem/engine/system.hpp"
#include "wetdem/liquid/migration_rules.hpp"

namespace wetdem {

namespace {

// Calls f(k) for every k in [b, e) with flag[k] != 0, ascending. Events are few: the flags are
// tested 64 at a time, then a word of 8 at a time, whose nonzero bytes are found by their bits.
template <class F>
void for_each_flag(const std::vector<std::uint8_t>& flag, std::size_t b, std::size_t e, F&& f) {
  static_assert(std::endian::native == std::endian::little, "byte c of a word is its bits 8c..");
  constexpr std::uint64_t low7 = 0x7F7F7F7F7F7F7F7Full, high = 0x8080808080808080ull;
  auto for_each_in_word = [&](std::size_t k) {
    std::uint64_t word;
    std::memcpy(&word, flag.data() + k, 8);
    // the high bit of every nonzero byte
    std::uint64_t nonzero = (((word & low7) + low7) | word) & high;
    for (; nonzero != 0; nonzero &= nonzero - 1)
      f(k + static_cast<std::size_t>(std::countr_zero(nonzero)) / 8);
  };
  std::size_t k = b;
  for (; k + 64 <= e; k += 64) {
    std::uint64_t any = 0;
    for (std::size_t c = 0; c < 64; c += 8) {
      std::uint64_t word;
      std::memcpy(&word, flag.data() + k + c, 8);
      any |= word;
    }
    if (any == 0) continue;
    for (std::size_t c = 0; c < 64; c += 8) for_each_in_word(k + c);
  }
  for (; k + 8 <= e; k += 8) for_each_in_word(k);
  for (; k < e; ++k)
    if (flag[k]) f(k);
}

bool serve_before(const BridgeEvent& x, const BridgeEvent& y) {
  if (x.key_a != y.key_a) return x.key_a < y.key_a;
  return x.key_b != y.key_b ? x.key_b < y.key_b : x.key_c < y.key_c;
}
}  // namespace

void System::bridge_stage() {
  if (ranks != nullptr) {  // (a domain decomposition: every rank's events, in their order)
    ranks->bridge_stage(*this);
    return;
  }
  // The events, found by the threads in chunks of the pair and wall tables; each thread sorts
  // its own, and the sorted parts are merged as the events are applied. No two events have the
  // same key, so the order is the same for any thread count.
  const std::size_t n_pairs = pairs.size(), n_walls = liquid_walls_ ? wall_table.size() : 0;
  const int threads = n_pairs + n_walls >= bridge_parallel_from ? omp_get_max_threads() : 1;
  prepare_bridge_events(static_cast<std::size_t>(threads));
  std::size_t parts = 1;
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    if (t == 0) parts = nt;
    find_bridge_events(t, n_pairs * t / nt, n_pairs * (t + 1) / nt, n_walls * t / nt,
                       n_walls * (t + 1) / nt);
  }
  apply_bridge_events(parts);
}

std::vector<BridgeEvent> System::bridge_events() {
  prepare_bridge_events(1);
  find_bridge_events(0, 0, pairs.size(), 0, liquid_walls_ ? wall_table.size() : 0);
  return bridge_scratch_[0].events;
}

void System::apply_events(const std::vector<BridgeEvent>& events) {
  prepare_bridge_events(1);
  for (const BridgeEvent& e : events) apply_bridge_event(e, bridge_scratch_[0]);
}

void System::prepare_bridge_events(std::size_t threads) {
  // (the buffers are kept between steps: no allocation per step)
  if (bridge_scratch_.size() < threads) bridge_scratch_.resize(threads);
}

void System::find_bridge_events(std::size_t t, std::size_t k0, std::size_t k1, std::size_t w0,
                                std::size_t w1, const std::size_t* range) {
  const auto& id = particles.id;
  if (!liquid_walls_) w1 = w0;
  BridgeScratch& scratch = bridge_scratch_[t];
  std::vector<BridgeEvent>& part = scratch.events;
  std::vector<BridgeEvent>& cross = scratch.cross;
  part.clear();
  cross.clear();
  // With a range [p0, p1) (team_steps: the thread's particles, whose rows and wall entries
  // these are), the events that may be applied beside other threads' are local, the others
  // cross. A formation touches its own record and the films of its bodies: local when both
  // lie in the range. A rupture (which may find liquid by the time it is applied) also touches
  // every pair of its particles: local when, besides, none of them has a partner before the
  // range. Two threads' local events then touch no datum in common: a pair both would touch
  // joins a particle of the earlier range to one of the later, whose event is then cross.
  const std::size_t p0 = range != nullptr ? range[0] : 0;
  const std::size_t p1 = range != nullptr ? range[1] : particles.size();
  auto no_earlier_partner = [&](std::uint32_t p) {
    // (the incidence lists are ascending, so their first pair has the lowest partner)
    const std::uint32_t q = pairs.incidence_start[p];
    return q == pairs.incidence_start[p + 1] || pairs.first[pairs.incidence[q]] >= p0;
  };
  for_each_flag(pairs.event, k0, k1, [&](std::size_t k) {
    const std::uint32_t i = pairs.first[k], j = pairs.second[k];
    const std::uint64_t a = id[i], b = id[j];
    const BridgeEvent e{std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(k), 0, false};
    const bool local =
        range == nullptr ||
        (j < p1 && (!pairs.was_in_contact[k] || (no_earlier_partner(i) && no_earlier_partner(j))));
    (local ? part : cross).push_back(e);
  });
  for_each_flag(wall_table.event, w0, w1, [&](std::size_t w) {
    const std::uint32_t p = wall_table.particle[w];
    // (a mesh's several contacts with p: by their features, distinct among its slots)
    const std::uint32_t feature = wall_table.meshes ? wall_table.mesh_feature[w] : 0;
    const BridgeEvent e{id[p], (std::uint64_t{1} << 32) + wall_table.wall[w],
                        static_cast<std::uint32_t>(w), feature, true};
    const bool local =
        range == nullptr || !wall_table.record[w].was_in_contact || no_earlier_partner(p);
    (local ? part : cross).push_back(e);
  });
  std::sort(part.begin(), part.end(), serve_before);
  std::sort(cross.begin(), cross.end(), serve_before);
}

void System::apply_bridge_events(std::size_t parts) {
  std::size_t total = 0;
  for (std::size_t t = 0; t < parts; ++t) total += bridge_scratch_[t].events.size();
  if (total == 0) return;
  // the next event: the first of the parts' next ones (merged as they are applied; with one
  // or two parts, as on this machine, without a search)
  std::vector<std::size_t>& at = event_next_;
  at.assign(parts, 0);
  const std::vector<BridgeEvent>& first_part = bridge_scratch_[0].events;
  const BridgeEvent *a = first_part.data(), *a_end = a + first_part.size();
  const BridgeEvent* b = parts > 1 ? bridge_scratch_[1].events.data() : nullptr;
  const BridgeEvent* b_end = parts > 1 ? b + bridge_scratch_[1].events.size() : nullptr;
  auto next_event = [&]() -> const BridgeEvent* {
    if (parts <= 2) {
      if (b == b_end) return a == a_end ? nullptr : a++;
      if (a == a_end || serve_before(*b, *a)) return b++;
      return a++;
    }
    const BridgeEvent* best = nullptr;
    std::size_t from = 0;
    for (std::size_t t = 0; t < parts; ++t) {
      const std::vector<BridgeEvent>& part = bridge_scratch_[t].events;
      if (at[t] < part.size() && (best == nullptr || serve_before(part[at[t]], *best))) {
        best = &part[at[t]];
        from = t;
      }
    }
    if (best != nullptr) ++at[from];
    return best;
  };
#ifndef NDEBUG
  const double liquid_before = liquid_total();
#endif
  BridgeScratch& scratch = bridge_scratch_[0];
  while (const BridgeEvent* next = next_event()) apply_bridge_event(*next, scratch);
#ifndef NDEBUG
  check_liquid_kept(liquid_before);
#endif
}

void System::apply_bridge_events_team(std::size_t t, std::size_t threads) {
  // Every thread applies its local events in their order; the cross events, merged from all
  // threads (each thread merges them for itself, the same way), are applied by thread 0 between
  // two barriers, at their place in the order: after every thread's local events before them
  // and before those after them. No two threads' local events touch a datum in common, so each
  // datum sees the events of apply_bridge_events in their order: the same bits.
  BridgeScratch& scratch = bridge_scratch_[t];
  std::vector<BridgeEvent>& crossing = scratch.crossing;
  crossing.clear();
  for (std::size_t u = 0; u < threads; ++u)
    crossing.insert(crossing.end(), bridge_scratch_[u].cross.begin(),
                    bridge_scratch_[u].cross.end());
  std::sort(crossing.begin(), crossing.end(), serve_before);
  // whether any thread has a local event between cross events x and y
  auto local_between = [&](const BridgeEvent& x, const BridgeEvent& y) {
    for (std::size_t u = 0; u < threads; ++u) {
      const std::vector<BridgeEvent>& local = bridge_scratch_[u].events;
      const auto it = std::upper_bound(local.begin(), local.end(), x, serve_before);
      if (it != local.end() && serve_before(*it, y)) return true;
    }
    return false;
  };
  const std::vector<BridgeEvent>& local = scratch.events;
  std::size_t at = 0;
  for (std::size_t c = 0;;) {
    const BridgeEvent* limit = c < crossing.size() ? &crossing[c] : nullptr;
    for (; at < local.size() && (limit == nullptr || serve_before(local[at], *limit)); ++at)
      apply_bridge_event(local[at], scratch);
    if (limit == nullptr) break;
    // the cross events up to the next local event of any thread, in one go
    std::size_t c_end = c + 1;
    while (c_end < crossing.size() && !local_between(crossing[c_end - 1], crossing[c_end])) ++c_end;
    pass_barrier_.wait(static_cast<int>(threads));
    if (t == 0)
      for (std::size_t x = c; x < c_end; ++x) apply_bridge_event(crossing[x], scratch);
    pass_barrier_.wait(static_cast<int>(threads));
    c = c_end;
  }
}

void System::check_liquid_kept(double liquid_before) const {
  // debug builds fail loudly when the bridge stage does not conserve liquid (SPEC section 3)
  const double liquid_after = liquid_total();
  if (std::fabs(liquid_after - liquid_before) > 1e-12 * std::max(liquid_before, 1e-300))
    throw RunError(fmt::format("liquid not conserved in the bridge stage at step {}: {} -> {} m^3",
                               step, liquid_before, liquid_after));
}

// The liquid `released` to particle p by a rupture, handed out by the migration rule over p's
// receiving bridges (those that count as bridges, except pair `skip_pair` and wall slot
// `skip_wall`; with_walls: its wall bridges too) and its film; the rule's volumes written back.
void System::release_liquid(BridgeScratch& scratch, std::uint32_t p, double released,
                            std::int64_t skip_pair, std::int64_t skip_wall, bool with_walls) {
  const LiquidModel& liq = model.liquid;
  const MigrationRule& rule = liq.migration;
  const auto& rad = particles.radius;
  // (in the table's order, first then second, as everywhere)
  auto pair_radius = [&](std::uint32_t k) {
    return bridge_pair_radius(rad[pairs.first[k]], rad[pairs.second[k]]);
  };
  // the receiving bridges, found once (sharing only grows V_b: none stops or starts existing)
  std::vector<std::uint32_t>& to_pairs = scratch.share_pairs;
  std::vector<std::uint32_t>& to_walls = scratch.share_walls;
  std::vector<ShareReceiver>& receivers = scratch.share_receivers;
  to_pairs.clear();
  to_walls.clear();
  receivers.clear();
  pairs.for_each_pair(p, [&](std::uint32_t k) {
    if (k != skip_pair &&
        counts_as_bridge(rule, {pairs.bridge_volume[k], pairs.was_in_contact[k] != 0, true})) {
      to_pairs.push_back(k);
      receivers.push_back({pairs.bridge_volume[k], liq.v_max(pair_radius(k)), false});
    }
  });
  if (with_walls) {
    for (std::uint32_t s = wall_table.start[p]; s < wall_table.start[p + 1]; ++s) {
      const ContactRecord& r = wall_table.record[s];
      if (static_cast<std::int64_t>(s) != skip_wall &&
          counts_as_bridge(rule, {r.bridge_volume, r.was_in_contact != 0,
                                  model.walls[wall_table.wall[s]].bridges})) {
        to_walls.push_back(s);
        receivers.push_back({r.bridge_volume, liq.v_max(rad[p]), false});
      }
    }
  }
  const ParticleRelease out =
      release_to_particle(rule, particles.film_volume[p], released, receivers);
  for (std::size_t x = 0; x < to_pairs.size(); ++x)
    if (receivers[x].grown)
      pairs.set_bridge_volume(to_pairs[x], receivers[x].bridge_volume,
                              pair_bridge_law_of(to_pairs[x]), pair_radius(to_pairs[x]));
  for (std::size_t x = 0; x < to_walls.size(); ++x) {
    const ShareReceiver& b = receivers[to_pairs.size() + x];
    if (b.grown)
      wall_table.set_bridge_volume(to_walls[x], b.bridge_volume, wall_bridge_law_of(to_walls[x]),
                                   2.0 * rad[p]);
  }
  particles.film_volume[p] = out.film;
}

void System::apply_bridge_event(const BridgeEvent& e, BridgeScratch& scratch) {
  const LiquidModel& liq = model.liquid;
  const MigrationRule& rule = liq.migration;
  auto& film = particles.film_volume;
  const auto& rad = particles.radius;
  const auto& id = particles.id;
  if (!e.wall) {
    const std::uint32_t k = e.index;
    const double gap = pairs.gap[k];
    std::uint32_t i = pairs.first[k], j = pairs.second[k];
    // (in the table's order, first then second, as everywhere)
    auto pair_radius = [&] {
      return bridge_pair_radius(rad[pairs.first[k]], rad[pairs.second[k]]);
    };
    if (id[j] < id[i]) std::swap(i, j);  // i: the smaller id, served first
    if (!pairs.was_in_contact[k]) {
      if (!(gap <= 0.0)) return;
      pairs.was_in_contact[k] = 1;
      const double r = pair_radius();
      const PairFormation f = form_pair_bridge(rule, film[i], film[j], liq.v_max(r));
      if (!f.bridge) return;  // an empty contact
      film[i] = f.film_i;
      film[j] = f.film_j;
      pairs.set_bridge_volume(k, f.bridge_volume, pair_bridge_law_of(k), r);
    } else {
      if (!(gap >= pairs.record[k].rupture_distance)) return;
      const double vb = pairs.bridge_volume[k];
      pairs.was_in_contact[k] = 0;
      pairs.record[k].sliding_spring = {};
      if (pairs.rolling) pairs.rolling_spring[k] = {};
      if (vb > 0.0) {
        const double h = pair_rupture_release(rule, vb);  // to each particle
        ++particles.ruptures[i];                          // (the rupture census of the analysis)
        ++particles.ruptures[j];
        particles.released_liquid[i] += h;
        particles.released_liquid[j] += h;
        const bool with_walls = shares_with_wall_bridges(rule, false);
        for (const std::uint32_t p : {i, j}) release_liquid(scratch, p, h, k, -1, with_walls);
      }
      pairs.set_bridge_volume(k, 0.0, pair_bridge_law_of(k), pair_radius());
    }
  } else {
    const std::uint32_t s = e.index;
    const std::uint32_t p = wall_table.particle[s];
    ContactRecord& r = wall_table.record[s];
    const double gap = wall_table.gap[s];
    if (!r.was_in_contact) {
      if (!(gap <= 0.0)) return;
      r.was_in_contact = 1;
      const WallFormation f = form_wall_bridge(rule, film[p], liq.v_max(rad[p]));
      if (!f.bridge) return;  // an empty contact
      film[p] = f.film;
      wall_table.set_bridge_volume(s, f.bridge_volume, wall_bridge_law_of(s), 2.0 * rad[p]);
    } else {
      if (!(gap >= r.rupture_distance)) return;
      const double vb = r.bridge_volume;
      r.was_in_contact = 0;
      r.sliding_spring = {};
      if (wall_table.rolling) wall_table.rolling_spring[s] = {};
      if (vb > 0.0)
        release_liquid(scratch, p, wall_rupture_release(rule, vb), -1, s,
                       shares_with_wall_bridges(rule, true));
      wall_table.set_bridge_volume(s, 0.0, wall_bridge_law_of(s), 2.0 * rad[p]);
    }
  }
}

}  // namespace wetdem
