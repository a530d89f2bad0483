// The persistent contact table (SPEC section 2 "History lifetime", section 3 "State").
//
// One record per particle pair in the Verlet list (CSR rows by the smaller particle index) and one
// per particle-wall pair. A record carries the typed history of the contact: sliding (and rolling)
// springs, the bridge volume V_b and `was_in_contact`. Records with `was_in_contact` (a bridge or
// an empty contact) are carried across list rebuilds however far the pair has moved apart, until
// the bridge stage ruptures them; so the list itself only has to reach the skin, and dry runs pay
// nothing for liquid. Per-step results (forces, gaps) live beside the records for the gather, the
// bridge stage and the output.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "wetdem/contact/contact_law.hpp"
#include "wetdem/core/vec3.hpp"
#include "wetdem/liquid/bridge_laws.hpp"
#include "wetdem/walls/mesh_wall.hpp"
#include "wetdem/walls/wall.hpp"

namespace wetdem {

// A particle-wall record, one cache line. Besides V_b it keeps the terms of the bridge law that
// change only with V_b (liquid/bridge_law.hpp, BridgeTerms), so that the force pass, where most
// bridged entries are apart, needs no power, root or division of V_b: S_c, F at contact and the
// law's scale of the separation (all zero without liquid; a law with a third term keeps it beside:
// WallTable::capillary_shape). set_bridge_volume keeps them in step; checkpoints hold V_b and S_c,
// and System::restore recomputes the rest. Pair records are the same history split over three
// arrays (PairTable).
struct alignas(64) ContactRecord {
  Vec3 sliding_spring;            // xi [m] (the rolling spring lives beside, see rolling_spring)
  double bridge_volume = 0.0;     // V_b [m^3]
  double rupture_distance = 0.0;  // S_c(V_b) [m], Eq. 7
  double capillary_max = 0.0;     // F at contact while V_b > 0 [N] (Willett: F_max, Eq. 4)
  double separation_scale = 0.0;  // the law's scale of s while V_b > 0 (Willett: sqrt(r / V_b)
                                  // [1/m], S_bar = s sqrt(r/V_b), Eq. 5)
  std::uint8_t was_in_contact = 0;
};

// What the force pass reads of a particle pair's history, 48 bytes: the sliding spring and the
// terms of the bridge law kept in step with V_b (as in ContactRecord). V_b itself and
// was_in_contact live in arrays of their own (PairTable::bridge_volume, PairTable::was_in_contact):
// the force pass never reads V_b, and a flag array is read contiguously. Most of a wet run's pairs
// have a force, so the records are read densely: 48 bytes a pair instead of a 64-byte line.
struct PairRecord {
  Vec3 sliding_spring;            // xi [m]
  double rupture_distance = 0.0;  // S_c(V_b) [m], Eq. 7
  double capillary_max = 0.0;     // F at contact while V_b > 0 [N]
  double separation_scale = 0.0;  // the law's scale of s while V_b > 0
};

// The law's terms of volume V_b for bridges of `law` with pair radius r (liquid/bridge_laws.hpp,
// bridge_terms; Willett: F_max and sqrt(r / V_b), Eq. 4, 5). Returns the third term (zero for
// laws without one).
template <class Record>
inline double refresh_capillary_terms(Record& r, double volume, const BridgeLaw& law,
                                      double pair_radius) {
  const BridgeTerms t = bridge_terms(law, volume, pair_radius);
  r.capillary_max = t.capillary_max;
  r.separation_scale = t.separation_scale;
  return t.shape;
}

// The terms kept in step with volume V_b: S_c (Eq. 7) and the law's terms (returns the third).
template <class Record>
inline double set_bridge_terms(Record& r, double volume, const BridgeLaw& law, double pair_radius) {
  r.rupture_distance = rupture_distance(law, volume);
  return refresh_capillary_terms(r, volume, law, pair_radius);
}

struct PairTable {
  // topology
  std::vector<std::uint32_t>
      row_start;  // size n+1; pairs of particle i: [row_start[i], row_start[i+1])
  std::vector<std::uint32_t> first;  // i < j, internal indices
  std::vector<std::uint32_t> second;
  // the history (see PairRecord)
  std::vector<PairRecord> record;
  std::vector<double> bridge_volume;         // V_b [m^3]
  std::vector<std::uint8_t> was_in_contact;  // a bridge or an empty contact: carried until rupture
  // The pairs in which each particle is `second`, ascending. They all come before the particle's
  // own row (their `first` is smaller), so these then the row are all of its pairs in ascending
  // order (for_each_pair: the bridge stage's fixed order).
  std::vector<std::uint32_t> incidence_start;
  std::vector<std::uint32_t> incidence;
  // per particle the largest `second` of its row (its own index where the row is empty): where
  // a thread's range of rows begins to have pairs with a later range's particles (the force
  // pass's region) is then one comparison per row
  std::vector<std::uint32_t> highest_partner;
  // results of the last force pass
  // on `first` (the partner gets -force) [N]. Exact after a pass that is not fused (outputs
  // read only those); zero for pairs without a force. A fused pass keeps its blocks' forces in
  // its scratch and writes none here.
  std::vector<Vec3> force;
  std::vector<double> gap;  // s = -delta [m]
  // f_n and F_cap [N]: only outputs read them, so the AVX-512 kernel skips them in fused steps
  std::vector<double> normal_force;
  std::vector<double> capillary_force;
  std::vector<std::uint8_t> event;   // candidate for formation/rupture in the bridge stage
  std::vector<std::uint8_t> active;  // has a force this step (touching or bridged); the
                                     // force arrays of inactive pairs hold zeros
  // Rolling springs xi_r [m], one per pair, only when rolling resistance is on (else empty): most
  // runs have none, and 24 bytes a record is a fifth of the table.
  bool rolling = false;
  std::vector<Vec3> rolling_spring;
  // The bridge law's third term per pair (BridgeTerms::shape), only for a law that has one
  // (`shaped`, e.g. Lian-Seville), else empty: the others fit in the record.
  bool shaped = false;
  std::vector<double> capillary_shape;
  // Periodic boundaries: per pair the shift s of its minimum image, d = (x_first - x_second) + s
  // (boundary/periodic.hpp), set at every list build (System::set_image_shifts); else empty.
  std::vector<Vec3> image_shift;

  std::size_t size() const { return first.size(); }
  // Pair k's V_b and the terms kept in step with it (as set_bridge_volume).
  void set_bridge_volume(std::size_t k, double volume, const BridgeLaw& law, double pair_radius) {
    bridge_volume[k] = volume;
    const double shape = set_bridge_terms(record[k], volume, law, pair_radius);
    if (shaped) capillary_shape[k] = shape;
  }
  // Pair k's history as one record (checkpoints keep this form), and back.
  ContactRecord contact_record(std::size_t k) const {
    ContactRecord r;
    r.sliding_spring = record[k].sliding_spring;
    r.bridge_volume = bridge_volume[k];
    r.rupture_distance = record[k].rupture_distance;
    r.capillary_max = record[k].capillary_max;
    r.separation_scale = record[k].separation_scale;
    r.was_in_contact = was_in_contact[k];
    return r;
  }
  void set_contact_record(std::size_t k, const ContactRecord& r) {
    record[k] = {r.sliding_spring, r.rupture_distance, r.capillary_max, r.separation_scale};
    bridge_volume[k] = r.bridge_volume;
    was_in_contact[k] = r.was_in_contact;
  }
  // Calls f(k) for every pair k of particle p, in ascending order.
  template <class F>
  void for_each_pair(std::uint32_t p, F&& f) const {
    for (std::uint32_t q = incidence_start[p]; q < incidence_start[p + 1]; ++q) f(incidence[q]);
    for (std::uint32_t k = row_start[p]; k < row_start[p + 1]; ++k) f(k);
  }
  // Sizes the per-pair arrays to first.size() and builds the incidence lists for n particles.
  void finish_topology(std::size_t n);
  // Builds the incidence lists of the rows for n particles.
  void build_incidence(std::size_t n);
  // Index of pair (i, j), i < j, or -1.
  std::int64_t find(std::uint32_t i, std::uint32_t j) const;
};

// Particle-wall records: one entry per particle and wall within the skin at the last list build
// (like the Verlet list), plus the carried entries with a record (was_in_contact) however far
// they have moved, until the bridge stage ruptures them. Entries are ordered by particle, then
// wall; most particles touch no wall and have none.
//
// A mesh wall (walls/mesh_wall.hpp) may touch a particle in several places (a concave edge: two
// contacts; a box's corner: three), each a contact with a history of its own: a particle has a
// group of entries for a mesh, its contact *slots*, side by side (same particle, same wall). At
// a list build the group gets max(the contacts found within the skin, the entries with a record
// carried) + 1 slots (one spare for a contact that appears between builds), the carried records
// first. Every force pass (match_mesh_contacts) finds the particle's contacts and gives each the
// slot whose record it continues:
//   1. the slot whose contact last pass was on the same feature (face, edge or vertex);
//   2. else (the contact slid onto a neighbouring triangle, edge or vertex) the slot whose last
//      contact point is nearest, within half the particle's radius and with normals less than
//      90 degrees apart;
//   3. else, for a touching contact, a free slot (a fresh record).
// Slots with a record that no contact continues end: a dry one as any contact that separates; a
// bridged one is given the gap S_c, so the bridge stage ruptures it. A touching contact that
// finds no free slot (more contacts appeared since the build than the spare holds) has no force
// this pass and asks for a list build before the next step (System::mesh_rebuild_due_), which
// gives it a slot; this is counted (System::mesh_slot_overflows).
struct WallTable {
  std::size_t walls = 0;
  std::vector<std::uint32_t> start;     // size n+1: entries of particle p: [start[p], start[p+1])
  std::vector<std::uint32_t> particle;  // per entry (follows from start)
  std::vector<std::uint32_t> wall;      // per entry, ascending within a particle
  std::vector<ContactRecord> record;
  std::vector<double> gap;
  std::vector<double> normal_force;
  std::vector<double> capillary_force;
  std::vector<Vec3> tangential_force;
  std::vector<std::uint8_t> event;
  std::vector<std::uint8_t> active;     // touching or bridged this step; other entries hold zeros
  bool rolling = false;                 // rolling springs kept (rolling resistance on)
  std::vector<Vec3> rolling_spring;     // per entry when rolling, else empty
  bool shaped = false;                  // the bridge law's third term kept (PairTable::shaped)
  std::vector<double> capillary_shape;  // per entry when shaped, else empty
  // Mesh walls (`meshes`: any wall is a mesh; else all empty), per entry: the feature of the
  // contact it holds (mesh_feature_key, walls/mesh_wall.hpp; no_mesh_feature: none, and for the
  // entries of other walls), its contact point and normal in the last pass (the history the
  // matching reads), and this pass's gap (the geometry the wall kernels read).
  bool meshes = false;
  std::vector<std::uint32_t> mesh_feature;
  std::vector<Vec3> mesh_point, mesh_normal;
  std::vector<double> mesh_gap;
  // Each mesh group's candidate triangles, found at the list build (cache_mesh_candidates) so
  // that a force pass reads no grid: per entry (set on a group's first slot) the triangles
  // [begin, end) of `triangles`, every triangle within `radius` of `anchor` (the particle's place
  // in the mesh's frame then), and `clear`, a lower bound of the distance from the anchor to the
  // mesh. Derived state, not in checkpoints or packets: a table without it (begin.size() !=
  // size()), or a particle that has moved too far from its anchor, queries the grid, to the same
  // contacts (walls/mesh_wall.hpp).
  struct MeshCandidates {
    std::vector<std::uint32_t> begin, end;
    std::vector<Vec3> anchor;
    std::vector<double> radius, clear;
    std::vector<std::uint32_t> triangles;
  } mesh_candidates;

  std::size_t size() const { return wall.size(); }
  // Entry s's V_b and the terms kept in step with it.
  void set_bridge_volume(std::size_t s, double volume, const BridgeLaw& law, double pair_radius) {
    record[s].bridge_volume = volume;
    const double shape = set_bridge_terms(record[s], volume, law, pair_radius);
    if (shaped) capillary_shape[s] = shape;
  }
  // Entry of particle p and wall w (a mesh: its first slot), or -1.
  std::int64_t find(std::uint32_t p, std::uint32_t w) const;
  // The unit normal of entry s's contact (from the wall to the particle at x, radius r) as the
  // last pass had it: a mesh slot's from the table, another wall's from its shape.
  Vec3 contact_normal(std::size_t s, const Wall& w, const Vec3& x, double r) const {
    if (w.shape == WallShape::Mesh) return mesh_normal[s];
    double unused;
    Vec3 n;
    w.gap(x, r, unused, n);
    return n;
  }
  // Sizes the per-entry arrays to wall.size() (zeros) and fills `particle` from `start`.
  void finish_topology();
};

// The old index of a particle added since the last build (it has no history).
inline constexpr std::uint32_t no_old_index = 0xFFFFFFFFu;

// Rebuilds `table` from the candidate pairs of the new list (CSR rows in the new particle order)
// and the records of `old` (in the old order). `old_index[k]` is the old index of new particle k,
// or no_old_index for one added since; old particles not in it were removed, and must have no
// record with was_in_contact left.
// Records with history are found and copied; records with was_in_contact that are not among the
// candidates are kept as extra pairs.
void rebuild_pair_table(PairTable& table, const std::vector<std::uint32_t>& cand_start,
                        const std::vector<std::uint32_t>& cand_partner, const PairTable& old,
                        const std::vector<std::uint32_t>& old_index, std::size_t n_particles);

// The same rebuild for particles that kept their order since the last one (old_index the
// identity): the records move within `table`'s own arrays, so a rebuild allocates no new table.
// Gives the same table as rebuild_pair_table.
void rebuild_pair_table_in_place(PairTable& table, const std::vector<std::uint32_t>& cand_start,
                                 const std::vector<std::uint32_t>& cand_partner,
                                 std::size_t n_particles);
// Rebuilds the wall table for the particles (x, r, in the new order): an entry for every
// particle within `skin` of a wall (a mesh: its slots, above), plus the entries of `old` (in the
// old order) that have a record (was_in_contact) or a force, with their history. `old_index` as
// above (no_old_index: a particle added since).
void rebuild_wall_table(WallTable& table, const std::vector<Wall>& walls,
                        const std::vector<Vec3>& x, const std::vector<double>& r, double skin,
                        const WallTable& old, const std::vector<std::uint32_t>& old_index);

// Finds and keeps each mesh group's candidate triangles (WallTable::mesh_candidates) for the
// particles (x, r) where they are now: those within r + query_margin + skin of the particle in
// the mesh's frame, enough for the contacts and bridges of every pass until a list build, in
// which a particle and the mesh move apart by less than the skin (a particle that moves farther
// from its anchor queries the grid instead).
void cache_mesh_candidates(WallTable& table, const std::vector<Wall>& walls,
                           const std::vector<Vec3>& x, const std::vector<double>& r, double skin);

// Buffers of a thread's mesh matching (no allocation per call once grown).
struct MeshMatchScratch {
  MeshQueryScratch query;
  std::vector<MeshContact> found;
  std::vector<std::int32_t> slot_of;  // per contact found: its slot in the group, or -1
  std::vector<std::uint8_t> taken;    // per slot
};

// This pass's contacts of particle (x, r) with mesh wall `w`, matched to its slots [s0, s1) by
// the rule above: each slot's mesh_gap, mesh_normal, mesh_point and mesh_feature set (a slot
// without a contact: gap +infinity, or S_c for a bridge, which ends). `bridges`: wall bridges on
// (the contacts are then sought out to the longest rupture distance of the group's bridges).
// Returns how many touching contacts found no slot.
std::uint32_t match_mesh_contacts(WallTable& t, const Wall& w, std::size_t s0, std::size_t s1,
                                  const Vec3& x, double r, bool bridges, MeshMatchScratch& scratch);

}  // namespace wetdem
