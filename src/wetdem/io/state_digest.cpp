#include "wetdem/io/state_digest.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <tuple>
#include <type_traits>
#include <vector>

namespace wetdem {

namespace {

// FNV-1a, 64 bit (offset basis 14695981039346656037, prime 1099511628211)
class Fnv1a {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_arithmetic_v<T>);
    unsigned char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    for (const unsigned char c : b) {
      h_ ^= c;
      h_ *= 1099511628211ULL;
    }
  }
  void put(const Vec3& v) {
    put(v.x);
    put(v.y);
    put(v.z);
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 14695981039346656037ULL;
};

bool zero(const Vec3& v) {
  return v.x == 0.0 && v.y == 0.0 && v.z == 0.0;
}

}  // namespace

std::uint64_t state_digest(const System& s) {
  Fnv1a h;
  h.put(s.step);
  h.put(s.time);
  h.put(s.rebuilds);
  h.put(s.initial_liquid);
  h.put(s.removed_liquid);
  h.put(s.removed_mass);
  h.put(s.removed_count);
  h.put(s.reinserted_count);
  h.put(s.poured_count);
  h.put(s.pour_first_id);
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  std::vector<std::uint32_t> by_id(n);
  std::iota(by_id.begin(), by_id.end(), 0u);
  std::sort(by_id.begin(), by_id.end(),
            [&](std::uint32_t a, std::uint32_t b) { return p.id[a] < p.id[b]; });
  // (the species enter where any particle is of another than the first: one-species runs keep
  // the digests they had before species existed)
  const bool species =
      std::any_of(p.species.begin(), p.species.end(), [](std::uint8_t a) { return a != 0; });
  for (const std::uint32_t i : by_id) {
    if (species) h.put(p.species[i]);
    h.put(p.id[i]);
    h.put(p.position[i]);
    h.put(p.velocity[i]);
    h.put(p.angular_velocity[i]);
    h.put(p.force[i]);
    h.put(p.torque[i]);
    h.put(p.radius[i]);
    h.put(p.inv_mass[i]);
    h.put(p.inv_inertia[i]);
    h.put(p.film_volume[i]);
    h.put(p.position_at_build[i]);
    for (const std::int32_t c : p.image[i].n) h.put(c);
    h.put(p.ruptures[i]);
    h.put(p.released_liquid[i]);
  }
  // the pair records with a history, by their ids
  const PairTable& t = s.pairs;
  struct Key {
    std::uint32_t a, b;
    std::size_t k;
  };
  std::vector<Key> pairs;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const bool rolling = t.rolling && !zero(t.rolling_spring[k]);
    if (!t.was_in_contact[k] && t.bridge_volume[k] == 0.0 && zero(t.record[k].sliding_spring) &&
        !rolling)
      continue;
    const std::uint32_t a = p.id[t.first[k]], b = p.id[t.second[k]];
    pairs.push_back({std::min(a, b), std::max(a, b), k});
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const Key& x, const Key& y) { return std::tie(x.a, x.b) < std::tie(y.a, y.b); });
  for (const Key& e : pairs) {
    const PairRecord& r = t.record[e.k];
    // the sliding spring is "first relative to second": as the smaller id's relative to the
    // larger's whatever the internal order
    const bool flipped = p.id[t.first[e.k]] != e.a;
    h.put(e.a);
    h.put(e.b);
    h.put(flipped ? -1.0 * r.sliding_spring : r.sliding_spring);
    h.put(t.rolling ? t.rolling_spring[e.k] : Vec3{});
    h.put(t.bridge_volume[e.k]);
    h.put(r.rupture_distance);
    h.put(r.capillary_max);
    h.put(r.separation_scale);
    h.put(t.was_in_contact[e.k]);
  }
  // the wall records with a history, by (id, wall)
  const WallTable& w = s.wall_table;
  std::vector<Key> walls;
  for (std::size_t k = 0; k < w.size(); ++k) {
    const ContactRecord& r = w.record[k];
    const bool rolling = w.rolling && !zero(w.rolling_spring[k]);
    if (!r.was_in_contact && r.bridge_volume == 0.0 && zero(r.sliding_spring) && !rolling) continue;
    walls.push_back({p.id[w.particle[k]], w.wall[k], k});
  }
  std::sort(walls.begin(), walls.end(),
            [](const Key& x, const Key& y) { return std::tie(x.a, x.b) < std::tie(y.a, y.b); });
  for (const Key& e : walls) {
    const ContactRecord& r = w.record[e.k];
    h.put(e.a);
    h.put(e.b);
    h.put(r.sliding_spring);
    h.put(w.rolling ? w.rolling_spring[e.k] : Vec3{});
    h.put(r.bridge_volume);
    h.put(r.rupture_distance);
    h.put(r.capillary_max);
    h.put(r.separation_scale);
    h.put(r.was_in_contact);
  }
  return h.value();
}

std::string state_digest_text(std::uint64_t digest) {
  return fmt::format("{:016x}", digest);
}

}  // namespace wetdem
