#include "wetdem/contact/contact_table.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <type_traits>

#include "wetdem/core/error.hpp"

namespace wetdem {

namespace {
// Splits [0, n) into `chunks` contiguous chunks and calls f(begin, end, out) for each (or
// f(k, begin, end, out), k the chunk's number), with the chunk's own output vector; the vectors
// come back in chunk order, so that their concatenation is the same for any chunk count. The chunks
// do not depend on the team the runtime gives: a smaller one (OMP_DYNAMIC, OMP_THREAD_LIMIT) takes
// several chunks a thread, and a caller may read the chunk k as [n k / chunks, n (k + 1) / chunks).
// (Each chunk fills a vector of its own and moves it in at the end: the vectors side by side in the
// result share cache lines.)
template <class T, class F>
std::vector<std::vector<T>> collect_in_chunks(std::size_t n, int chunks, F f) {
  const auto count = static_cast<std::size_t>(chunks);
  std::vector<std::vector<T>> part(count);
#pragma omp parallel for schedule(static, 1) num_threads(chunks)
  for (std::size_t t = 0; t < count; ++t) {
    std::vector<T> out;
    if constexpr (std::is_invocable_v<F, std::size_t, std::size_t, std::size_t, std::vector<T>&>)
      f(t, n * t / count, n * (t + 1) / count, out);
    else
      f(n * t / count, n * (t + 1) / count, out);
    part[t] = std::move(out);
  }
  return part;
}
}  // namespace

void PairTable::finish_topology(std::size_t n) {
  const std::size_t p = first.size();
  // (the arrays are filled by two threads where there are many pairs)
#pragma omp parallel sections num_threads(std::min(2, omp_get_max_threads())) if (p >= 4096)
  {
#pragma omp section
    {
      record.assign(p, {});
      bridge_volume.assign(p, 0.0);
      gap.assign(p, 0.0);
      normal_force.assign(p, 0.0);
      capillary_force.assign(p, 0.0);
    }
#pragma omp section
    {
      force.assign(p, {});
      event.assign(p, 0);
      active.assign(p, 0);
      was_in_contact.assign(p, 0);
      rolling_spring.assign(rolling ? p : 0, {});
      capillary_shape.assign(shaped ? p : 0, 0.0);
    }
  }
  build_incidence(n);
}

void PairTable::build_incidence(std::size_t n) {
  const std::size_t p = first.size();
  incidence_start.assign(n + 1, 0);
  highest_partner.resize(n);
  for (std::size_t i = 0; i < n; ++i) highest_partner[i] = static_cast<std::uint32_t>(i);
  for (std::size_t k = 0; k < p; ++k) {
    ++incidence_start[second[k] + 1];
    highest_partner[first[k]] = std::max(highest_partner[first[k]], second[k]);
  }
  for (std::size_t i = 0; i < n; ++i) incidence_start[i + 1] += incidence_start[i];
  incidence.resize(p);
  std::vector<std::uint32_t> fill(incidence_start.begin(), incidence_start.end() - 1);
  for (std::size_t k = 0; k < p; ++k) incidence[fill[second[k]]++] = static_cast<std::uint32_t>(k);
}

std::int64_t PairTable::find(std::uint32_t i, std::uint32_t j) const {
  if (i + 1 >= row_start.size()) return -1;
  const auto b = second.begin() + row_start[i];
  const auto e = second.begin() + row_start[i + 1];
  const auto it = std::lower_bound(b, e, j);
  if (it == e || *it != j) return -1;
  return it - second.begin();
}

void WallTable::finish_topology() {
  const std::size_t e = wall.size();
  record.assign(e, {});
  gap.assign(e, 0.0);
  normal_force.assign(e, 0.0);
  capillary_force.assign(e, 0.0);
  tangential_force.assign(e, {});
  event.assign(e, 0);
  active.assign(e, 0);
  rolling_spring.assign(rolling ? e : 0, {});
  capillary_shape.assign(shaped ? e : 0, 0.0);
  mesh_feature.assign(meshes ? e : 0, no_mesh_feature);
  mesh_point.assign(meshes ? e : 0, {});
  mesh_normal.assign(meshes ? e : 0, {});
  mesh_gap.assign(meshes ? e : 0, INFINITY);
  particle.resize(e);
  for (std::size_t p = 0; p + 1 < start.size(); ++p)
    for (std::uint32_t q = start[p]; q < start[p + 1]; ++q)
      particle[q] = static_cast<std::uint32_t>(p);
}

std::int64_t WallTable::find(std::uint32_t p, std::uint32_t w) const {
  if (static_cast<std::size_t>(p) + 1 >= start.size()) return -1;
  for (std::uint32_t q = start[p]; q < start[p + 1]; ++q)
    if (wall[q] == w) return q;
  return -1;
}

// The contacts of the sphere (x, r) with mesh wall w where it is now: a mesh that moves is
// queried in its own frame (Wall::posed), and its contacts' points and normals come back here.
static void wall_mesh_contacts(const Wall& w, const Vec3& x, double r, double reach,
                               MeshQueryScratch& scratch, std::vector<MeshContact>& out) {
  if (!w.posed) {
    mesh_wall_contacts(*w.mesh, x, r, reach, scratch, out);
    return;
  }
  mesh_wall_contacts(*w.mesh, w.to_mesh_frame(x), r, reach, scratch, out);
  for (MeshContact& c : out) {
    c.point = w.from_mesh_frame(c.point);
    c.normal = w.turn.apply(c.normal);
  }
}

void rebuild_wall_table(WallTable& table, const std::vector<Wall>& walls,
                        const std::vector<Vec3>& x, const std::vector<double>& r, double skin,
                        const WallTable& old, const std::vector<std::uint32_t>& old_index) {
  const std::size_t n = x.size();
  const int threads = n >= 1024 ? omp_get_max_threads() : 1;
  table.walls = walls.size();
  table.rolling = old.rolling;
  table.shaped = old.shaped;
  table.meshes = std::any_of(walls.begin(), walls.end(),
                             [](const Wall& w) { return w.shape == WallShape::Mesh; });
  table.start.assign(n + 1, 0);
  // each thread finds the entries of a contiguous block of particles; the blocks are joined in
  // order. An entry: its wall, its old entry (UINT32_MAX for a new one) and, on the first slot of
  // a mesh group, its candidate triangles (the chunk's group, else UINT32_MAX).
  struct Entry {
    std::uint32_t wall, from, group = UINT32_MAX;
  };
  struct Group {
    Vec3 anchor;
    double radius, clear;
    std::uint32_t begin, end;  // in the chunk's triangles
  };
  struct ChunkCache {
    std::vector<Group> groups;
    std::vector<std::uint32_t> triangles;
  };
  std::vector<ChunkCache> caches(static_cast<std::size_t>(threads));
  const auto part = collect_in_chunks<Entry>(
      n, threads, [&](std::size_t chunk, std::size_t b, std::size_t e, std::vector<Entry>& out) {
        MeshQueryScratch mesh_scratch;
        std::vector<MeshContact> near_contacts;
        std::vector<std::uint32_t> candidates;
        ChunkCache& cache = caches[chunk];
        for (std::size_t p = b; p < e; ++p) {
          const std::uint32_t op = old_index[p];
          const bool had = op != no_old_index && op + 1 < old.start.size();
          std::uint32_t q = had ? old.start[op] : 0;
          const std::uint32_t q_end = had ? old.start[op + 1] : 0;
          const std::size_t before = out.size();
          for (std::uint32_t w = 0; w < walls.size(); ++w) {
            while (q < q_end && old.wall[q] < w) ++q;
            if (walls[w].shape == WallShape::Mesh) {
              // the slots (WallTable, above): the carried records first, in their order, then
              // fresh ones up to the contacts within the skin, and a spare
              const std::size_t first = out.size();
              std::size_t kept = 0;
              for (; q < q_end && old.wall[q] == w; ++q)
                if (old.record[q].was_in_contact || old.active[q]) {
                  out.push_back({w, q});
                  ++kept;
                }
              // the candidates (cache_mesh_candidates) and, among them, the contacts within the
              // skin
              const Wall& wall = walls[w];
              const MeshWallGeometry& g = *wall.mesh;
              const Vec3 at = wall.posed ? wall.to_mesh_frame(x[p]) : x[p];
              Group group{at, r[p] + g.query_margin + skin, 0.0, 0, 0};
              group.clear = group.radius;
              g.grid.triangles_within(g.mesh, at, group.radius, candidates, &group.clear);
              near_contacts.clear();
              if (r[p] + skin + g.grid.query_pad(r[p] + skin) <= group.radius)
                mesh_wall_contacts_among(g, at, r[p], skin, candidates, mesh_scratch,
                                         near_contacts);
              else  // (a margin below the skin: not from the cache)
                mesh_wall_contacts(g, at, r[p], skin, mesh_scratch, near_contacts);
              if (kept == 0 && near_contacts.empty()) continue;
              const std::size_t slots = std::max(kept, near_contacts.size()) + 1;
              for (std::size_t k = kept; k < slots; ++k) out.push_back({w, UINT32_MAX});
              group.begin = static_cast<std::uint32_t>(cache.triangles.size());
              cache.triangles.insert(cache.triangles.end(), candidates.begin(), candidates.end());
              group.end = static_cast<std::uint32_t>(cache.triangles.size());
              out[first].group = static_cast<std::uint32_t>(cache.groups.size());
              cache.groups.push_back(group);
              continue;
            }
            const bool found = q < q_end && old.wall[q] == w;
            const bool kept = found && (old.record[q].was_in_contact || old.active[q]);
            double gap;
            Vec3 unused;
            walls[w].gap(x[p], r[p], gap, unused);
            const bool near = gap < skin;
            if (near || kept) out.push_back({w, found ? q : UINT32_MAX});
          }
          table.start[p + 1] = static_cast<std::uint32_t>(out.size() - before);
        }
      });
  std::size_t total = 0;
  for (std::size_t p = 0; p < n; ++p) total += table.start[p + 1];
  check_32bit_count(total, "wall table");
  for (std::size_t p = 0; p < n; ++p) table.start[p + 1] += table.start[p];
  std::vector<std::uint32_t> from;
  from.reserve(table.start[n]);
  table.wall.clear();
  table.wall.reserve(table.start[n]);
  for (const auto& entries : part) {
    for (const Entry& e : entries) {
      table.wall.push_back(e.wall);
      from.push_back(e.from);
    }
  }
  table.finish_topology();
  // the mesh groups' candidates, as cache_mesh_candidates finds them
  WallTable::MeshCandidates& c = table.mesh_candidates;
  c = {};
  if (table.meshes) {
    const std::size_t entries = table.size();
    c.begin.assign(entries, 0);
    c.end.assign(entries, 0);
    c.anchor.assign(entries, {});
    c.radius.assign(entries, -1.0);
    c.clear.assign(entries, 0.0);
    std::size_t listed = 0;
    for (const ChunkCache& cc : caches) listed += cc.triangles.size();
    check_32bit_count(listed, "mesh candidate list");
    c.triangles.reserve(listed);
    std::size_t e = 0;
    for (std::size_t k = 0; k < part.size(); ++k) {
      const ChunkCache& cc = caches[k];
      for (const Entry& entry : part[k]) {
        if (entry.group != UINT32_MAX) {
          const Group& g = cc.groups[entry.group];
          c.begin[e] = static_cast<std::uint32_t>(c.triangles.size());
          c.triangles.insert(c.triangles.end(),
                             cc.triangles.begin() + static_cast<std::ptrdiff_t>(g.begin),
                             cc.triangles.begin() + static_cast<std::ptrdiff_t>(g.end));
          c.end[e] = static_cast<std::uint32_t>(c.triangles.size());
          c.anchor[e] = g.anchor;
          c.radius[e] = g.radius;
          c.clear[e] = g.clear;
        }
        ++e;
      }
    }
  }
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t e = 0; e < table.size(); ++e) {
    if (from[e] == UINT32_MAX) {
      table.gap[e] = 1.0;  // unknown: not touching
      continue;
    }
    const std::uint32_t q = from[e];
    table.record[e] = old.record[q];
    table.gap[e] = old.gap[q];
    table.active[e] = old.active[q];
    if (table.rolling) table.rolling_spring[e] = old.rolling_spring[q];
    if (table.shaped) table.capillary_shape[e] = old.capillary_shape[q];
    if (table.meshes && old.meshes) {
      table.mesh_feature[e] = old.mesh_feature[q];
      table.mesh_point[e] = old.mesh_point[q];
      table.mesh_normal[e] = old.mesh_normal[q];
      table.mesh_gap[e] = old.mesh_gap[q];
    }
  }
}

void cache_mesh_candidates(WallTable& table, const std::vector<Wall>& walls,
                           const std::vector<Vec3>& x, const std::vector<double>& r, double skin) {
  WallTable::MeshCandidates& c = table.mesh_candidates;
  if (!table.meshes) {
    c = {};
    return;
  }
  const std::size_t entries = table.size();
  c.begin.assign(entries, 0);
  c.end.assign(entries, 0);
  c.anchor.assign(entries, {});
  c.radius.assign(entries, -1.0);  // (no cache: every query reads the grid)
  c.clear.assign(entries, 0.0);
  c.triangles.clear();
  const std::size_t n = table.start.empty() ? 0 : table.start.size() - 1;
  const int threads = n >= 1024 ? omp_get_max_threads() : 1;
  // each chunk of particles lists its groups, each as (entry, count, its triangles); the lists
  // are joined in order
  const auto part = collect_in_chunks<std::uint32_t>(
      n, threads, [&](std::size_t b, std::size_t e, std::vector<std::uint32_t>& out) {
        std::vector<std::uint32_t> found;
        for (std::size_t p = b; p < e; ++p) {
          for (std::uint32_t q = table.start[p]; q < table.start[p + 1]; ++q) {
            const Wall& w = walls[table.wall[q]];
            if (w.shape != WallShape::Mesh ||
                (q > table.start[p] && table.wall[q - 1] == table.wall[q]))
              continue;
            const MeshWallGeometry& g = *w.mesh;
            const Vec3 at = w.posed ? w.to_mesh_frame(x[p]) : x[p];
            const double radius = r[p] + g.query_margin + skin;
            double nearest = radius;
            g.grid.triangles_within(g.mesh, at, radius, found, &nearest);
            c.anchor[q] = at;
            c.radius[q] = radius;
            c.clear[q] = nearest;
            out.push_back(q);
            out.push_back(static_cast<std::uint32_t>(found.size()));
            out.insert(out.end(), found.begin(), found.end());
          }
        }
      });
  std::size_t total = 0;
  for (const auto& l : part) total += l.size();
  check_32bit_count(total, "mesh candidate list");
  c.triangles.reserve(total);
  for (const auto& l : part) {
    for (std::size_t k = 0; k < l.size();) {
      const std::uint32_t q = l[k], count = l[k + 1];
      c.begin[q] = static_cast<std::uint32_t>(c.triangles.size());
      c.triangles.insert(c.triangles.end(), l.begin() + static_cast<std::ptrdiff_t>(k + 2),
                         l.begin() + static_cast<std::ptrdiff_t>(k + 2 + count));
      c.end[q] = static_cast<std::uint32_t>(c.triangles.size());
      k += 2 + count;
    }
  }
}

std::uint32_t match_mesh_contacts(WallTable& t, const Wall& w, std::size_t s0, std::size_t s1,
                                  const Vec3& x, double r, bool bridges,
                                  MeshMatchScratch& scratch) {
  const std::size_t slots = s1 - s0;
  // the contacts: touching, and (with bridges) out to the longest rupture distance of the
  // group's bridges
  double reach = 0.0;
  if (bridges)
    for (std::size_t s = s0; s < s1; ++s)
      if (t.active[s] && t.record[s].was_in_contact)
        reach = std::max(reach, t.record[s].rupture_distance);
  std::vector<MeshContact>& found = scratch.found;
  // the group's cached candidates where the particle is still close enough to their anchor (a
  // query out to r + reach, widened by the pad, lies within the cache's radius), else the grid
  const WallTable::MeshCandidates& cache = t.mesh_candidates;
  bool cached = false;
  if (cache.begin.size() == t.size() && cache.radius[s0] > 0.0) {
    const MeshWallGeometry& g = *w.mesh;
    const Vec3 at = w.posed ? w.to_mesh_frame(x) : x;
    const double d = r + reach + g.grid.query_pad(r + reach);
    const double moved = norm(at - cache.anchor[s0]);
    if (moved + d <= cache.radius[s0]) {
      cached = true;
      found.clear();
      // (every triangle lies at least clear - moved from the particle: none within reach)
      if (cache.clear[s0] - moved <= d) {
        mesh_wall_contacts_among(
            g, at, r, reach,
            {cache.triangles.data() + cache.begin[s0], cache.triangles.data() + cache.end[s0]},
            scratch.query, found);
        if (w.posed)
          for (MeshContact& c : found) {
            c.point = w.from_mesh_frame(c.point);
            c.normal = w.turn.apply(c.normal);
          }
      }
    }
  }
  if (!cached) wall_mesh_contacts(w, x, r, reach, scratch.query, found);
  scratch.slot_of.assign(found.size(), -1);
  scratch.taken.assign(slots, 0);
  auto held = [&](std::size_t k) { return t.active[s0 + k] != 0; };
  // 1. the same feature as a slot's last contact
  for (std::size_t c = 0; c < found.size(); ++c) {
    const std::uint32_t key = mesh_feature_key(found[c]);
    for (std::size_t k = 0; k < slots; ++k) {
      if (!held(k) || scratch.taken[k] || t.mesh_feature[s0 + k] != key) continue;
      scratch.slot_of[c] = static_cast<std::int32_t>(k);
      scratch.taken[k] = 1;
      break;
    }
  }
  // 2. moved onto a neighbouring feature: the nearest last contact point, within r / 2, normals
  // less than 90 degrees apart (ties: the first slot)
  const double near2 = 0.25 * r * r;
  for (std::size_t c = 0; c < found.size(); ++c) {
    if (scratch.slot_of[c] >= 0) continue;
    std::int32_t best = -1;
    double best_d2 = near2;
    for (std::size_t k = 0; k < slots; ++k) {
      const std::size_t s = s0 + k;
      if (!held(k) || scratch.taken[k] || !(dot(found[c].normal, t.mesh_normal[s]) > 0.0)) continue;
      const double d2 = norm2(found[c].point - t.mesh_point[s]);
      if (d2 <= best_d2 && (best < 0 || d2 < best_d2)) {
        best = static_cast<std::int32_t>(k);
        best_d2 = d2;
      }
    }
    if (best < 0) continue;
    scratch.slot_of[c] = best;
    scratch.taken[static_cast<std::size_t>(best)] = 1;
  }
  // 3. a touching contact new this pass: a free slot
  std::uint32_t overflow = 0;
  for (std::size_t c = 0; c < found.size(); ++c) {
    if (scratch.slot_of[c] >= 0 || !(found[c].gap < 0.0)) continue;
    std::size_t k = 0;
    while (k < slots && (held(k) || scratch.taken[k])) ++k;
    if (k == slots) {
      ++overflow;
      continue;
    }
    scratch.slot_of[c] = static_cast<std::int32_t>(k);
    scratch.taken[k] = 1;
  }
  // the slots' geometry for the wall kernels, and their history for the next pass
  for (std::size_t k = 0; k < slots; ++k) {
    if (scratch.taken[k]) continue;
    const std::size_t s = s0 + k;
    // no contact: a bridge ends (its gap S_c: ruptured in the bridge stage), other records too
    const bool bridged = held(k) && t.record[s].was_in_contact;
    t.mesh_gap[s] = bridged ? t.record[s].rupture_distance : INFINITY;
    if (!held(k)) t.mesh_feature[s] = no_mesh_feature;
  }
  for (std::size_t c = 0; c < found.size(); ++c) {
    if (scratch.slot_of[c] < 0) continue;
    const std::size_t s = s0 + static_cast<std::size_t>(scratch.slot_of[c]);
    t.mesh_gap[s] = found[c].gap;
    t.mesh_normal[s] = found[c].normal;
    t.mesh_point[s] = found[c].point;
    t.mesh_feature[s] = mesh_feature_key(found[c]);
  }
  return overflow;
}

namespace {
// Sizes v to `size` elements, keeping [0, min(size, v.size())). Where the capacity must grow it
// grows by 1/32 beyond `size` (not the doubling of std::vector), and a vector that has become an
// eighth larger than its contents is cut to size: the state stays near its size.
template <class T>
void resize_keeping(std::vector<T>& v, std::size_t size) {
  if (size > v.capacity()) v.reserve(size + size / 32);
  v.resize(size);
  if (v.capacity() > size + size / 8) v.shrink_to_fit();
}

// Moves element from[k] of each array to place k for k in [k0, k1), for a map that is
// increasing where defined (from[k] == none: a new pair, set by `fresh(k)` afterwards). Those
// moving to a lower place go in ascending order, those moving up in descending order: with an
// increasing map no element is overwritten before it has moved.
template <class Move, class Fresh>
void move_in_place(const std::vector<std::uint32_t>& from, std::uint32_t none, std::size_t k0,
                   std::size_t k1, Move move, Fresh fresh) {
  for (std::size_t k = k0; k < k1; ++k)
    if (from[k] != none && from[k] > k) move(from[k], k);
  for (std::size_t k = k1; k-- > k0;)
    if (from[k] != none && from[k] < k) move(from[k], k);
  for (std::size_t k = k0; k < k1; ++k)
    if (from[k] == none) fresh(k);
}
}  // namespace

void rebuild_pair_table_in_place(PairTable& table, const std::vector<std::uint32_t>& cand_start,
                                 const std::vector<std::uint32_t>& cand_partner, std::size_t n) {
  const int threads = n >= 1024 ? omp_get_max_threads() : 1;
  constexpr std::uint32_t none = UINT32_MAX;
  // the new rows: per particle the union of its candidates and the partners of its old row that
  // have a record (sorted sets: one merge); each new pair's old index, or none. Each thread
  // merges the rows of a contiguous block of particles; the blocks are joined in order.
  struct Entry {
    std::uint32_t partner, from;
  };
  std::vector<std::uint32_t> row_count(n + 1, 0);
  const auto part = collect_in_chunks<Entry>(
      n, threads, [&](std::size_t b, std::size_t e, std::vector<Entry>& out) {
        out.reserve(cand_start[e] - cand_start[b] + table.row_start[e] - table.row_start[b]);
        for (std::size_t i = b; i < e; ++i) {
          const std::size_t before = out.size();
          std::uint32_t c = cand_start[i];
          const std::uint32_t c_end = cand_start[i + 1];
          std::uint32_t o = table.row_start[i];
          const std::uint32_t o_end = table.row_start[i + 1];
          while (c < c_end || o < o_end) {
            const std::uint32_t cj = c < c_end ? cand_partner[c] : none;
            const std::uint32_t oj = o < o_end ? table.second[o] : none;
            if (oj < cj) {  // an old pair no longer a candidate: kept while it has a record
              if (table.was_in_contact[o]) out.push_back({oj, o});
              ++o;
            } else if (cj < oj) {
              out.push_back({cj, none});
              ++c;
            } else {
              out.push_back({cj, o});
              ++c;
              ++o;
            }
          }
          row_count[i + 1] = static_cast<std::uint32_t>(out.size() - before);
        }
      });
  std::size_t total = 0;
  for (std::size_t i = 0; i < n; ++i) total += row_count[i + 1];
  check_32bit_count(total, "pair table");
  for (std::size_t i = 0; i < n; ++i) row_count[i + 1] += row_count[i];
  const std::size_t p = row_count[n];
  std::vector<std::uint32_t> from(p);
  resize_keeping(table.first, p);
  resize_keeping(table.second, p);
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (std::size_t t = 0; t < part.size(); ++t) {
    const std::size_t b = n * t / part.size(), e = n * (t + 1) / part.size();
    std::size_t k = row_count[b];
    for (const Entry& entry : part[t]) {
      table.second[k] = entry.partner;
      from[k++] = entry.from;
    }
    for (std::size_t i = b; i < e; ++i)
      std::fill(table.first.begin() + row_count[i], table.first.begin() + row_count[i + 1],
                static_cast<std::uint32_t>(i));
  }
  // each thread's chunk of particles: where its rows start in the new table and in the old
  const std::size_t chunks = part.size();
  std::vector<std::size_t> new_at(chunks + 1), old_at(chunks + 1);
  for (std::size_t t = 0; t <= chunks; ++t) {
    new_at[t] = row_count[n * t / chunks];
    old_at[t] = table.row_start[n * t / chunks];
  }
  table.row_start = std::move(row_count);

  // The history moves in place (the same pair keeps its orientation: the particles kept their
  // order); new pairs start without one, as in rebuild_pair_table. Each thread moves its
  // chunk's records (its new rows come from its old rows). The places between a chunk's old
  // and new start hold old records of one chunk that the other overwrites: those are copied
  // aside first, and read from there.
  const std::size_t old_size = table.record.size();
  struct History {  // a pair's entries that move with it
    PairRecord record;
    double bridge_volume, gap;
    Vec3 rolling_spring;
    double capillary_shape;
    std::uint8_t was_in_contact, active;
  };
  auto take = [&](std::size_t a) {
    return History{table.record[a],
                   table.bridge_volume[a],
                   table.gap[a],
                   table.rolling ? table.rolling_spring[a] : Vec3{},
                   table.shaped ? table.capillary_shape[a] : 0.0,
                   table.was_in_contact[a],
                   table.active[a]};
  };
  auto put = [&](std::size_t k, const History& h) {
    table.record[k] = h.record;
    table.bridge_volume[k] = h.bridge_volume;
    table.was_in_contact[k] = h.was_in_contact;
    table.gap[k] = h.gap;
    table.active[k] = h.active;
    if (table.rolling) table.rolling_spring[k] = h.rolling_spring;
    if (table.shaped) table.capillary_shape[k] = h.capillary_shape;
  };
  std::vector<std::size_t> saved_from(chunks, 0), saved_to(chunks, 0);
  std::vector<std::vector<History>> saved(chunks);
  for (std::size_t b = 1; b < chunks; ++b) {
    saved_from[b] = std::min(new_at[b], old_at[b]);
    saved_to[b] = std::min(std::max(new_at[b], old_at[b]), old_size);
    for (std::size_t a = saved_from[b]; a < saved_to[b]; ++a) saved[b].push_back(take(a));
  }
  const std::size_t kept = std::max(p, old_size);
  resize_keeping(table.record, kept);
  resize_keeping(table.bridge_volume, kept);
  resize_keeping(table.was_in_contact, kept);
  resize_keeping(table.gap, kept);
  resize_keeping(table.active, kept);
  if (table.rolling) resize_keeping(table.rolling_spring, kept);
  if (table.shaped) resize_keeping(table.capillary_shape, kept);
  auto move = [&](std::size_t a, std::size_t k) {
    for (std::size_t b = 1; b < chunks; ++b) {
      if (a >= saved_from[b] && a < saved_to[b]) return put(k, saved[b][a - saved_from[b]]);
    }
    put(k, take(a));
  };
  // (gap 1: unknown, not touching)
  auto fresh = [&](std::size_t k) { put(k, History{{}, 0.0, 1.0, {}, 0.0, 0, 0}); };
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (std::size_t t = 0; t < chunks; ++t)
    move_in_place(from, none, new_at[t], new_at[t + 1], move, fresh);
  resize_keeping(table.record, p);
  resize_keeping(table.bridge_volume, p);
  resize_keeping(table.was_in_contact, p);
  resize_keeping(table.gap, p);
  resize_keeping(table.active, p);
  if (table.rolling) resize_keeping(table.rolling_spring, p);
  if (table.shaped) resize_keeping(table.capillary_shape, p);
  // the results of the last pass: zero, as in a new table (the next pass writes those of the
  // pairs with a force; events are written before they are read)
  resize_keeping(table.force, p);
  resize_keeping(table.normal_force, p);
  resize_keeping(table.capillary_force, p);
  resize_keeping(table.event, p);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t k = 0; k < p; ++k) {
    table.force[k] = {};
    table.normal_force[k] = 0.0;
    table.capillary_force[k] = 0.0;
  }
  table.build_incidence(n);
}

void rebuild_pair_table(PairTable& table, const std::vector<std::uint32_t>& cand_start,
                        const std::vector<std::uint32_t>& cand_partner, const PairTable& old,
                        const std::vector<std::uint32_t>& old_index, std::size_t n) {
  const int threads = n >= 1024 ? omp_get_max_threads() : 1;
  // new index of each old particle (particles removed since: none; they have no carried records)
  const std::size_t n_old = old.row_start.empty() ? n : old.row_start.size() - 1;
  std::vector<std::uint32_t> new_index(std::max(n, n_old), UINT32_MAX);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t k = 0; k < n; ++k)
    if (old_index[k] != no_old_index) new_index[old_index[k]] = static_cast<std::uint32_t>(k);

  // live records (bridges and empty contacts) to carry, bucketed by their new row: found by the
  // threads in chunks of the old table (in order), then counted into rows
  struct Carried {
    std::uint32_t row, partner;
  };
  const auto carried = collect_in_chunks<Carried>(
      old.size(), threads, [&](std::size_t b, std::size_t e, std::vector<Carried>& out) {
        for (std::size_t k = b; k < e; ++k) {
          if (!old.was_in_contact[k]) continue;
          const std::uint32_t i = new_index[old.first[k]], j = new_index[old.second[k]];
          out.push_back({std::min(i, j), std::max(i, j)});
        }
      });
  std::vector<std::uint32_t> extra_count(n + 1, 0);
  for (const auto& chunk : carried)
    for (const Carried& c : chunk) ++extra_count[c.row + 1];
  for (std::size_t i = 0; i < n; ++i) extra_count[i + 1] += extra_count[i];
  std::vector<std::uint32_t> extra(extra_count[n]);
  {
    std::vector<std::uint32_t> fill(extra_count.begin(), extra_count.end() - 1);
    for (const auto& chunk : carried)
      for (const Carried& c : chunk) extra[fill[c.row]++] = c.partner;
  }

  // the rows: candidates and carried records, sorted and without repeats; each thread builds the
  // rows of a contiguous block of particles, and the blocks are joined in order
  table.rolling = old.rolling;
  table.shaped = old.shaped;
  table.row_start.assign(n + 1, 0);
  std::vector<std::vector<std::uint32_t>> part(static_cast<std::size_t>(threads));
  std::vector<std::size_t> part_begin(static_cast<std::size_t>(threads) + 1, n);
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t b = n * t / nt, e = n * (t + 1) / nt;
    part_begin[t] = b;
    std::vector<std::uint32_t>& out = part[t];
    out.reserve(cand_start[e] - cand_start[b] + extra_count[e] - extra_count[b]);
    for (std::size_t i = b; i < e; ++i) {
      const std::size_t row = out.size();
      const auto c0 = cand_partner.begin() + cand_start[i];
      const auto c1 = cand_partner.begin() + cand_start[i + 1];
      const auto e0 = extra.begin() + extra_count[i], e1 = extra.begin() + extra_count[i + 1];
      if (e0 == e1) {
        out.insert(out.end(), c0, c1);
      } else {
        // both sorted sets (the carried partners are, unless the particles were re-sorted):
        // one merge, a partner in both once
        if (!std::is_sorted(e0, e1)) std::sort(e0, e1);
        std::set_union(c0, c1, e0, e1, std::back_inserter(out));
      }
      table.row_start[i + 1] = static_cast<std::uint32_t>(out.size() - row);
    }
  }
  std::size_t total = 0;
  for (std::size_t i = 0; i < n; ++i) total += table.row_start[i + 1];
  check_32bit_count(total, "pair table");
  for (std::size_t i = 0; i < n; ++i) table.row_start[i + 1] += table.row_start[i];
  const std::size_t p = table.row_start[n];
  table.first.resize(p);  // exact sizes: no capacity slack in the table
  table.second.resize(p);
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (std::size_t t = 0; t < part.size(); ++t) {
    const std::size_t b = part_begin[t], e = t + 1 < part.size() ? part_begin[t + 1] : n;
    std::copy(part[t].begin(), part[t].end(), table.second.begin() + table.row_start[b]);
    for (std::size_t i = b; i < e; ++i)
      std::fill(table.first.begin() + table.row_start[i],
                table.first.begin() + table.row_start[i + 1], static_cast<std::uint32_t>(i));
  }
  table.finish_topology(n);

  // copy the history of pairs that had a record
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t k = 0; k < p; ++k) {
    const std::uint32_t oa = old_index[table.first[k]], ob = old_index[table.second[k]];
    const std::int64_t ok = oa == no_old_index || ob == no_old_index
                                ? -1  // (a particle new since: no history)
                                : old.find(std::min(oa, ob), std::max(oa, ob));
    if (ok >= 0) {
      const auto o = static_cast<std::size_t>(ok);
      PairRecord r = old.record[o];
      if (oa > ob) {
        // the pair's roles swapped: the sliding spring is "first relative to second" and turns
        // over; the rolling displacement -r* (w_i - w_j) x n is symmetric and stays
        r.sliding_spring = -r.sliding_spring;
      }
      table.record[k] = r;
      table.bridge_volume[k] = old.bridge_volume[o];
      table.was_in_contact[k] = old.was_in_contact[o];
      table.gap[k] = old.gap[static_cast<std::size_t>(ok)];
      table.active[k] = old.active[static_cast<std::size_t>(ok)];
      if (table.rolling) table.rolling_spring[k] = old.rolling_spring[static_cast<std::size_t>(ok)];
      if (table.shaped) table.capillary_shape[k] = old.capillary_shape[o];
    } else {
      table.gap[k] = 1.0;  // unknown: not touching
    }
  }
}

}  // namespace wetdem
