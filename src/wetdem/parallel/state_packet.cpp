#include "wetdem/parallel/state_packet.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <type_traits>

#include "wetdem/core/error.hpp"
#include "wetdem/engine/system.hpp"

namespace wetdem {

namespace {

// Every per-particle array of a and b side by side: f(a's, b's).
template <class A, class B, class F>
void particle_arrays(A& a, B& b, F&& f) {
  f(a.id, b.id);
  f(a.position, b.position);
  f(a.velocity, b.velocity);
  f(a.angular_velocity, b.angular_velocity);
  f(a.force, b.force);
  f(a.torque, b.torque);
  f(a.radius, b.radius);
  f(a.inv_mass, b.inv_mass);
  f(a.inv_inertia, b.inv_inertia);
  f(a.film_volume, b.film_volume);
  f(a.position_at_build, b.position_at_build);
  f(a.image, b.image);
  f(a.ruptures, b.ruptures);
  f(a.released_liquid, b.released_liquid);
  f(a.species, b.species);
  f(a.order_code, b.order_code);
}
// Every per-pair array (the optional ones may be empty).
template <class A, class B, class F>
void pair_arrays(A& a, B& b, F&& f) {
  f(a.record, b.record);
  f(a.bridge_volume, b.bridge_volume);
  f(a.was_in_contact, b.was_in_contact);
  f(a.force, b.force);
  f(a.gap, b.gap);
  f(a.normal_force, b.normal_force);
  f(a.capillary_force, b.capillary_force);
  f(a.event, b.event);
  f(a.active, b.active);
  f(a.rolling_spring, b.rolling_spring);
  f(a.capillary_shape, b.capillary_shape);
  f(a.image_shift, b.image_shift);
}
// Every per-entry array of a wall table but `particle` (the optional ones may be empty).
template <class A, class B, class F>
void wall_arrays(A& a, B& b, F&& f) {
  f(a.wall, b.wall);
  f(a.record, b.record);
  f(a.gap, b.gap);
  f(a.normal_force, b.normal_force);
  f(a.capillary_force, b.capillary_force);
  f(a.tangential_force, b.tangential_force);
  f(a.event, b.event);
  f(a.active, b.active);
  f(a.rolling_spring, b.rolling_spring);
  f(a.capillary_shape, b.capillary_shape);
  f(a.mesh_feature, b.mesh_feature);
  f(a.mesh_point, b.mesh_point);
  f(a.mesh_normal, b.mesh_normal);
  f(a.mesh_gap, b.mesh_gap);
}

// Appends from[k] to `to` where from is not empty (an optional array that is off stays empty).
struct Append {
  std::size_t k;
  template <class T>
  void operator()(std::vector<T>& to, const std::vector<T>& from) const {
    if (!from.empty()) to.push_back(from[k]);
  }
};

// Copies every present array of a packet to its places (an optional array that is off in
// the packets stays empty).
struct Scatter {
  const std::vector<std::int64_t>& to;
  std::size_t size;
  template <class T>
  void operator()(std::vector<T>& into, const std::vector<T>& from) const {
    if (from.empty()) return;
    if (into.size() != size) into.resize(size);
    for (std::size_t i = 0; i < from.size(); ++i)
      if (to[i] >= 0) into[static_cast<std::size_t>(to[i])] = from[i];
  }
};

}  // namespace

StatePacket extract_packet(const System& s, const std::vector<std::uint8_t>& take,
                           const std::vector<std::uint8_t>& take_pair) {
  StatePacket p;
  const Particles& from = s.particles;
  const PairTable& pt = s.pairs;
  const WallTable& wt = s.wall_table;
  for (std::size_t i = 0; i < from.size(); ++i) {
    if (!take[i]) continue;
    particle_arrays(p.particles, from, Append{i});
    const std::uint32_t e0 = wt.start.empty() ? 0 : wt.start[i];
    const std::uint32_t e1 = wt.start.empty() ? 0 : wt.start[i + 1];
    p.wall_entries.push_back(e1 - e0);
    for (std::uint32_t q = e0; q < e1; ++q) wall_arrays(p.walls, wt, Append{q});
  }
  for (std::size_t k = 0; k < pt.size(); ++k) {
    if (!take_pair[k]) continue;
    p.pair_first_id.push_back(from.id[pt.first[k]]);
    p.pair_second_id.push_back(from.id[pt.second[k]]);
    pair_arrays(p.pairs, pt, Append{k});
  }
  p.pairs.rolling = pt.rolling;
  p.pairs.shaped = pt.shaped;
  p.walls.walls = wt.walls;
  p.walls.rolling = wt.rolling;
  p.walls.shaped = wt.shaped;
  p.walls.meshes = wt.meshes;
  return p;
}

IdIndex::IdIndex(const std::vector<std::uint32_t>& ids) : by_id_(ids.size()) {
  for (std::size_t i = 0; i < ids.size(); ++i) by_id_[i] = {ids[i], static_cast<std::uint32_t>(i)};
  std::sort(by_id_.begin(), by_id_.end());
}

std::int64_t IdIndex::find(std::uint64_t id) const {
  const auto it =
      std::lower_bound(by_id_.begin(), by_id_.end(),
                       std::pair<std::uint32_t, std::uint32_t>{static_cast<std::uint32_t>(id), 0});
  return it != by_id_.end() && it->first == id ? static_cast<std::int64_t>(it->second)
                                               : std::int64_t{-1};
}

void copy_run_counters(const System& from, System& to) {
  to.time = from.time;
  to.step = from.step;
  to.rebuilds = from.rebuilds;
  to.initial_liquid = from.initial_liquid;
  to.removed_liquid = from.removed_liquid;
  to.removed_mass = from.removed_mass;
  to.removed_count = from.removed_count;
  to.reinserted_count = from.reinserted_count;
  to.poured_count = from.poured_count;
  to.pour_first_id = from.pour_first_id;
  to.mesh_slot_overflows = from.mesh_slot_overflows;
  to.mesh_rebuild_due = from.mesh_rebuild_due;
}

void copy_table_kinds(const System& from, System& to) {
  to.pairs.rolling = from.pairs.rolling;
  to.pairs.shaped = from.pairs.shaped;
  to.wall_table.walls = from.wall_table.walls;
  to.wall_table.rolling = from.wall_table.rolling;
  to.wall_table.shaped = from.wall_table.shaped;
  to.wall_table.meshes = from.wall_table.meshes;
}

void assemble_packets(System& s, const std::vector<StatePacket>& packets, bool copies) {
  // the particles in the one order: (packet, index) of each, sorted
  struct Place {
    std::uint64_t code;
    std::uint32_t id, packet, index;
  };
  std::vector<Place> place;
  std::size_t total_pairs = 0;
  {
    std::size_t total = 0;
    for (const StatePacket& p : packets) {
      total += p.particles.size();
      total_pairs += p.pair_first_id.size();
    }
    place.reserve(total);
  }
  for (std::uint32_t a = 0; a < packets.size(); ++a) {
    const Particles& q = packets[a].particles;
    for (std::uint32_t i = 0; i < q.size(); ++i) place.push_back({q.order_code[i], q.id[i], a, i});
  }
  std::stable_sort(place.begin(), place.end(), [](const Place& x, const Place& y) {
    return x.code != y.code ? x.code < y.code : x.id < y.id;
  });
  if (copies) {
    place.erase(std::unique(place.begin(), place.end(),
                            [](const Place& x, const Place& y) { return x.id == y.id; }),
                place.end());
  } else {
    for (std::size_t k = 1; k < place.size(); ++k)
      if (place[k].id == place[k - 1].id)
        throw RunError(fmt::format("particle {} arrived at a rank twice", place[k].id));
  }
  const std::size_t n = place.size();
  // where each packet's particles go (-1: a copy left out), and their wall entries
  std::vector<std::vector<std::int64_t>> to(packets.size());
  for (std::size_t a = 0; a < packets.size(); ++a) to[a].assign(packets[a].particles.size(), -1);
  for (std::size_t k = 0; k < n; ++k)
    to[place[k].packet][place[k].index] = static_cast<std::int64_t>(k);
  Particles parts;
  for (std::size_t a = 0; a < packets.size(); ++a)
    particle_arrays(parts, packets[a].particles, Scatter{to[a], n});
  WallTable walls;
  walls.walls = s.wall_table.walls;
  walls.rolling = s.wall_table.rolling;
  walls.shaped = s.wall_table.shaped;
  walls.meshes = s.wall_table.meshes;
  walls.start.assign(n + 1, 0);
  for (std::size_t k = 0; k < n; ++k)
    walls.start[k + 1] = walls.start[k] + packets[place[k].packet].wall_entries[place[k].index];
  const std::size_t entries = walls.start[n];
  for (std::size_t a = 0; a < packets.size(); ++a) {
    const StatePacket& p = packets[a];
    std::vector<std::int64_t> entry_to(p.walls.wall.size(), -1);
    std::size_t e = 0;
    for (std::size_t i = 0; i < p.particles.size(); ++i)
      for (std::uint32_t q = 0; q < p.wall_entries[i]; ++q, ++e)
        if (to[a][i] >= 0) entry_to[e] = walls.start[static_cast<std::size_t>(to[a][i])] + q;
    wall_arrays(walls, p.walls, Scatter{entry_to, entries});
  }
  walls.particle.resize(entries);
  for (std::size_t k = 0; k < n; ++k)
    for (std::uint32_t q = walls.start[k]; q < walls.start[k + 1]; ++q)
      walls.particle[q] = static_cast<std::uint32_t>(k);
  // the pairs whose two particles are here, by their new indices
  const IdIndex new_index(parts.id);
  struct PairPlace {
    std::uint32_t first, second, packet, index;
  };
  std::vector<PairPlace> pp;
  pp.reserve(total_pairs);
  for (std::uint32_t a = 0; a < packets.size(); ++a) {
    const StatePacket& p = packets[a];
    for (std::uint32_t k = 0; k < p.pair_first_id.size(); ++k) {
      const std::int64_t i = new_index.find(p.pair_first_id[k]),
                         j = new_index.find(p.pair_second_id[k]);
      if (i < 0 || j < 0) continue;
      pp.push_back({static_cast<std::uint32_t>(std::min(i, j)),
                    static_cast<std::uint32_t>(std::max(i, j)), a, k});
    }
  }
  std::stable_sort(pp.begin(), pp.end(), [](const PairPlace& x, const PairPlace& y) {
    return x.first != y.first ? x.first < y.first : x.second < y.second;
  });
  if (copies)
    pp.erase(std::unique(pp.begin(), pp.end(),
                         [](const PairPlace& x, const PairPlace& y) {
                           return x.first == y.first && x.second == y.second;
                         }),
             pp.end());
  for (std::size_t k = 1; k < pp.size(); ++k)
    if (pp[k].first == pp[k - 1].first && pp[k].second == pp[k - 1].second)
      throw RunError(fmt::format("the pair of particles {} and {} arrived at a rank twice",
                                 parts.id[pp[k].first], parts.id[pp[k].second]));
  PairTable pairs;
  pairs.rolling = s.pairs.rolling;
  pairs.shaped = s.pairs.shaped;
  pairs.row_start.assign(n + 1, 0);
  pairs.first.resize(pp.size());
  pairs.second.resize(pp.size());
  std::vector<std::vector<std::int64_t>> pair_to(packets.size());
  for (std::size_t a = 0; a < packets.size(); ++a)
    pair_to[a].assign(packets[a].pair_first_id.size(), -1);
  for (std::size_t k = 0; k < pp.size(); ++k) {
    pairs.first[k] = pp[k].first;
    pairs.second[k] = pp[k].second;
    ++pairs.row_start[pp[k].first + 1];
    pair_to[pp[k].packet][pp[k].index] = static_cast<std::int64_t>(k);
  }
  for (std::size_t a = 0; a < packets.size(); ++a)
    pair_arrays(pairs, packets[a].pairs, Scatter{pair_to[a], pp.size()});
  for (std::size_t i = 0; i < n; ++i) pairs.row_start[i + 1] += pairs.row_start[i];
  pairs.build_incidence(n);
  s.particles = std::move(parts);
  s.pairs = std::move(pairs);
  s.wall_table = std::move(walls);
}

namespace {

class Writer {
 public:
  explicit Writer(std::string& out) : out_(out) {}
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void put(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(static_cast<std::uint64_t>(v.size()));
    out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }

 private:
  std::string& out_;
};

class Reader {
 public:
  Reader(const char* bytes, std::size_t size) : at_(bytes), end_(bytes + size) {}
  template <class T>
  void get(T& v) {
    need(sizeof(T));
    std::memcpy(&v, at_, sizeof(T));
    at_ += sizeof(T);
  }
  template <class T>
  void get(std::vector<T>& v) {
    std::uint64_t n = 0;
    get(n);
    if (n > static_cast<std::uint64_t>(end_ - at_) / sizeof(T)) fail();
    v.resize(n);
    if (n != 0) std::memcpy(v.data(), at_, n * sizeof(T));
    at_ += n * sizeof(T);
  }
  bool done() const { return at_ == end_; }
  [[noreturn]] static void fail() {
    throw RunError("a state packet from another rank is not one (truncated or corrupt)");
  }

 private:
  void need(std::size_t n) const {
    if (n > static_cast<std::size_t>(end_ - at_)) fail();
  }
  const char* at_;
  const char* end_;
};

constexpr std::uint64_t packet_magic = 0x74656b6361707764ull;  // "dwpacket"

}  // namespace

std::string encode_packet(const StatePacket& p) {
  std::string out;
  append_packet(p, out);
  return out;
}

void append_packet(const StatePacket& p, std::string& out) {
  Writer w(out);
  w.put(packet_magic);
  particle_arrays(p.particles, p.particles, [&](const auto& v, const auto&) { w.put(v); });
  w.put(p.pair_first_id);
  w.put(p.pair_second_id);
  pair_arrays(p.pairs, p.pairs, [&](const auto& v, const auto&) { w.put(v); });
  w.put(p.wall_entries);
  wall_arrays(p.walls, p.walls, [&](const auto& v, const auto&) { w.put(v); });
  const std::uint8_t flags[5] = {p.pairs.rolling, p.pairs.shaped, p.walls.rolling, p.walls.shaped,
                                 p.walls.meshes};
  for (const std::uint8_t f : flags) w.put(f);
  w.put(static_cast<std::uint64_t>(p.walls.walls));
}

StatePacket decode_packet(const char* bytes, std::size_t size) {
  Reader r(bytes, size);
  std::uint64_t magic = 0;
  r.get(magic);
  if (magic != packet_magic) Reader::fail();
  StatePacket p;
  particle_arrays(p.particles, p.particles, [&](auto& v, auto&) { r.get(v); });
  r.get(p.pair_first_id);
  r.get(p.pair_second_id);
  pair_arrays(p.pairs, p.pairs, [&](auto& v, auto&) { r.get(v); });
  r.get(p.wall_entries);
  wall_arrays(p.walls, p.walls, [&](auto& v, auto&) { r.get(v); });
  std::uint8_t flags[5];
  for (std::uint8_t& f : flags) r.get(f);
  p.pairs.rolling = flags[0];
  p.pairs.shaped = flags[1];
  p.walls.rolling = flags[2];
  p.walls.shaped = flags[3];
  p.walls.meshes = flags[4];
  std::uint64_t walls = 0;
  r.get(walls);
  p.walls.walls = walls;
  const std::size_t n = p.particles.id.size();
  if (!r.done() || p.wall_entries.size() != n || p.pair_first_id.size() != p.pair_second_id.size())
    Reader::fail();
  return p;
}

}  // namespace wetdem
