// The neighbour list (linked cells + Verlet skin, displacement-triggered rebuilds, Morton re-sort)
// and the persistent contact table:
//  * over a random polydisperse cloud falling into a box for thousands of steps with many rebuilds
//    and re-sorts, the set of touching pairs in the table equals the brute-force O(N^2) set at
//    every checked step (dry, and wet where bridges are carried beyond the list's reach; there,
//    no bridge outlives its rupture distance S_c = (1 + theta/2) V_b^(1/3));
//  * contact history survives a rebuild with re-sort that permutes the particles and swaps the
//    roles (first/second) of a sliding pair: the forces and torques afterwards are those of the
//    same state without the rebuild.
//  * the candidate list of the linked-cell search equals the O(N^2) list, row by row.
// No expected numbers: these are invariants (exact set equality; forces to round-off).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>
#include <set>

#include "scene.hpp"
#include "wetdem/core/simd.hpp"
#include "wetdem/neighbor/linked_cells.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

using PairKey = std::pair<std::uint32_t, std::uint32_t>;

PairKey key(const System& s, std::size_t i, std::size_t j) {
  const std::uint32_t a = s.particles.id[i], b = s.particles.id[j];
  return {std::min(a, b), std::max(a, b)};
}

std::set<PairKey> touching_brute_force(const System& s) {
  std::set<PairKey> out;
  const auto& x = s.particles.position;
  const auto& r = s.particles.radius;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j)
      if (std::sqrt(norm2(x[i] - x[j])) - r[i] - r[j] < 0.0) out.insert(key(s, i, j));
  return out;
}

std::set<PairKey> touching_in_table(const System& s) {
  std::set<PairKey> out;
  for (std::size_t k = 0; k < s.pairs.size(); ++k)
    if (s.pairs.gap[k] < 0.0) {
      EXPECT_TRUE(out.insert(key(s, s.pairs.first[k], s.pairs.second[k])).second)
          << "pair listed twice";
    }
  return out;
}

System random_cloud(bool wet) {
  const double side = 22e-3;
  std::string walls;
  walls += plane_wall("x0", {0, 0, 0}, {1, 0, 0}, wet);
  walls += plane_wall("x1", {side, 0, 0}, {-1, 0, 0}, false);
  walls += plane_wall("y0", {0, 0, 0}, {0, 1, 0}, wet);
  walls += plane_wall("z0", {0, 0, 0}, {0, 0, 1}, false);
  walls += plane_wall("z1", {0, 0, side}, {0, 0, -1}, false);
  Config c = scene_config(walls, {"simulation.gravity=[0.0, -9.81, 0.0]",
                                  "simulation.time_step=1e-6", "neighbor.sort_interval=2",
                                  std::string("liquid.enabled=") + (wet ? "true" : "false")});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Ball> balls;
  std::uint32_t id = 1000;  // ids unrelated to the internal order
  for (int ix = 0; ix < 7; ++ix)
    for (int iy = 0; iy < 7; ++iy)
      for (int iz = 0; iz < 7; ++iz) {
        Ball b;
        b.id = id;
        id += 7;
        b.radius = 1.2e-3 + 0.2e-3 * u(rng);
        b.x = {1.5e-3 + 3.1e-3 * ix + 0.1e-3 * u(rng), 1.5e-3 + 3.1e-3 * iy + 0.1e-3 * u(rng),
               1.5e-3 + 3.1e-3 * iz + 0.1e-3 * u(rng)};
        b.v = {2.0 * u(rng), 2.0 * u(rng), 2.0 * u(rng)};
        b.w = {100 * u(rng), 100 * u(rng), 100 * u(rng)};
        b.film = wet ? 300 * nl : 0.0;
        balls.push_back(b);
      }
  return make_scene(c, balls);
}

void check_against_brute_force(bool wet) {
  System s = random_cloud(wet);
  std::size_t touching_seen = 0;
  for (int step = 0; step < 6000; ++step) {
    s.advance();
    if (step % 2) continue;
    const auto brute = touching_brute_force(s);
    const auto table = touching_in_table(s);
    ASSERT_EQ(table, brute) << "step " << step << ": table " << table.size() << " touching pairs, "
                            << "brute force " << brute.size();
    touching_seen += brute.size();
    if (wet) {
      for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        const ContactRecord r = s.pairs.contact_record(k);
        if (r.bridge_volume > 0.0) {
          ASSERT_LT(s.pairs.gap[k], r.rupture_distance) << "a bridge outlived its rupture distance";
          ASSERT_TRUE(r.was_in_contact);
        }
      }
    }
  }
  EXPECT_GE(s.rebuilds, 20u);
  EXPECT_GT(touching_seen, 2000u) << "too few contacts for a meaningful test";
  if (wet) {
    EXPECT_GT(s.diagnostics().bridges, 50);
  }
}

// Random candidate rows for n particles: partners above the row's particle, sorted, each kept
// from `base` (if given) with probability keep, plus new ones with probability add.
void random_rows(std::mt19937_64& rng, std::size_t n, const std::vector<std::uint32_t>* base_start,
                 const std::vector<std::uint32_t>* base_partner, double keep, double add,
                 std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& partner) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  start.assign(n + 1, 0);
  partner.clear();
  for (std::size_t i = 0; i < n; ++i) {
    std::set<std::uint32_t> row;
    if (base_start)
      for (std::uint32_t c = (*base_start)[i]; c < (*base_start)[i + 1]; ++c)
        if (u(rng) < keep) row.insert((*base_partner)[c]);
    for (std::size_t j = i + 1; j < std::min(n, i + 12); ++j)
      if (u(rng) < add) row.insert(static_cast<std::uint32_t>(j));
    partner.insert(partner.end(), row.begin(), row.end());
    start[i + 1] = static_cast<std::uint32_t>(partner.size());
  }
}

}  // namespace

// The in-place rebuild (particles in their old order) gives, array by array, the table that a
// rebuild into a new table gives: rows with carried records, history moved up and down, new
// pairs without history, the table growing and shrinking, on any number of threads.
TEST(NeighborList, InPlaceRebuildEqualsRebuildIntoNewTable) {
  const std::size_t n = 3000;
  for (const bool rolling : {false, true}) {
    for (const double add : {0.15, 0.35, 0.6}) {  // fewer, about as many, more pairs than before
      std::mt19937_64 rng(rolling ? 11 : 7);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      std::vector<std::uint32_t> start0, partner0, start1, partner1;
      random_rows(rng, n, nullptr, nullptr, 0.0, 0.35, start0, partner0);
      std::vector<std::uint32_t> identity(n);
      for (std::size_t i = 0; i < n; ++i) identity[i] = static_cast<std::uint32_t>(i);
      PairTable none, old;
      none.rolling = old.rolling = rolling;
      rebuild_pair_table(old, start0, partner0, none, identity, n);
      for (std::size_t k = 0; k < old.size(); ++k) {  // a history for every old pair
        ContactRecord r;
        r.sliding_spring = {u(rng), -u(rng), u(rng)};
        r.was_in_contact = u(rng) < 0.4;
        r.bridge_volume = r.was_in_contact ? u(rng) : 0.0;
        r.rupture_distance = 2.0 * r.bridge_volume;
        old.set_contact_record(k, r);
        old.gap[k] = u(rng) - 0.5;
        old.active[k] = r.was_in_contact || old.gap[k] < 0.0;
        old.force[k] = {1.0, 2.0, 3.0};
        if (rolling) old.rolling_spring[k] = {u(rng), u(rng), -u(rng)};
      }
      random_rows(rng, n, &start0, &partner0, 0.6, add, start1, partner1);
      PairTable fresh;
      rebuild_pair_table(fresh, start1, partner1, old, identity, n);
      ASSERT_NE(fresh.size(), old.size());
      // each thread moves the records of its chunk of particles: 1, 2, 3 and 5 chunks
      for (const int threads : {1, 2, 3, 5}) {
        SCOPED_TRACE(testing::Message() << threads << " threads");
        const int threads_before = omp_get_max_threads();
        omp_set_num_threads(threads);
        PairTable in_place = old;
        rebuild_pair_table_in_place(in_place, start1, partner1, n);
        omp_set_num_threads(threads_before);
        EXPECT_EQ(in_place.row_start, fresh.row_start);
        EXPECT_EQ(in_place.first, fresh.first);
        EXPECT_EQ(in_place.second, fresh.second);
        EXPECT_EQ(in_place.incidence_start, fresh.incidence_start);
        EXPECT_EQ(in_place.incidence, fresh.incidence);
        ASSERT_EQ(in_place.record.size(), fresh.size());
        ASSERT_EQ(in_place.bridge_volume.size(), fresh.size());
        ASSERT_EQ(in_place.was_in_contact.size(), fresh.size());
        std::size_t carried = 0;
        for (std::size_t k = 0; k < fresh.size(); ++k) {
          const ContactRecord a = in_place.contact_record(k), b = fresh.contact_record(k);
          ASSERT_EQ(a.sliding_spring.x, b.sliding_spring.x) << "pair " << k;
          ASSERT_EQ(a.sliding_spring.y, b.sliding_spring.y) << "pair " << k;
          ASSERT_EQ(a.sliding_spring.z, b.sliding_spring.z) << "pair " << k;
          ASSERT_EQ(a.bridge_volume, b.bridge_volume) << "pair " << k;
          ASSERT_EQ(a.rupture_distance, b.rupture_distance) << "pair " << k;
          ASSERT_EQ(a.was_in_contact, b.was_in_contact) << "pair " << k;
          ASSERT_EQ(in_place.gap[k], fresh.gap[k]) << "pair " << k;
          ASSERT_EQ(in_place.active[k], fresh.active[k]) << "pair " << k;
          ASSERT_EQ(in_place.force[k].x, 0.0) << "pair " << k;
          if (rolling) {
            ASSERT_EQ(in_place.rolling_spring[k].x, fresh.rolling_spring[k].x) << "pair " << k;
            ASSERT_EQ(in_place.rolling_spring[k].z, fresh.rolling_spring[k].z) << "pair " << k;
          }
          carried += b.was_in_contact;
        }
        EXPECT_EQ(in_place.force.size(), fresh.size());
        EXPECT_EQ(in_place.event.size(), fresh.size());
        EXPECT_EQ(in_place.rolling_spring.size(), rolling ? fresh.size() : 0);
        EXPECT_GT(carried, 100u) << "too few records carried for a meaningful test";
      }
    }
  }
}

TEST(NeighborList, FindsEveryTouchingPairDry) {
  check_against_brute_force(false);
}

TEST(NeighborList, FindsEveryTouchingPairWet) {
  check_against_brute_force(true);
}

TEST(NeighborList, ContactHistorySurvivesRebuildAndResort) {
  // bead B (id 0) leans on bead A (id 1), which sits on the floor; both slide (spins and speeds
  // given); a far bead (id 2) spreads the cell grid so that the Morton sort puts A before B and
  // the far bead first: the sort permutes all three and swaps the roles of the pair A-B
  Config c = scene_config(
      plane_wall("floor", {0, 0, 0}, {0, 1, 0}, false),
      {"simulation.gravity=[0.0, -9.81, 0.0]", "neighbor.sort_interval=0", "liquid.enabled=false"});
  // overlaps of about the weight's, velocities tangential to the contacts
  const double ya = r_p - 4e-10;
  const double dy = std::sqrt((2 * r_p - 1e-10) * (2 * r_p - 1e-10) - 1.5e-3 * 1.5e-3);
  System s = make_scene(c, {{0, {1.5e-3, ya + dy, 0}, {0, 0, 0.02}, {0, 0, 30}},
                            {1, {0, ya, 0}, {0, 0, -0.01}, {10, 0, -40}},
                            {2, {-10e-3, r_p, 0}, {}, {}}});
  ASSERT_EQ(s.particles.id, (std::vector<std::uint32_t>{0, 1, 2}));
  for (int step = 0; step < 50; ++step) s.advance();
  const std::int64_t k = pair_of(s, 0, 1);
  ASSERT_GE(k, 0);
  ASSERT_LT(s.pairs.gap[static_cast<std::size_t>(k)], 0.0);
  ASSERT_GT(norm(s.pairs.record[static_cast<std::size_t>(k)].sliding_spring), 0.0);
  ASSERT_LT(s.wall_table.gap[wall_slot(s, 1, 0)], 0.0);
  ASSERT_GT(norm(s.wall_table.record[wall_slot(s, 1, 0)].sliding_spring), 0.0);

  System same = s;
  s.rebuild_neighbors(true);
  ASSERT_EQ(s.particles.id, (std::vector<std::uint32_t>{2, 1, 0})) << "the sort did not permute";
  s.compute_forces();
  same.compute_forces();
  for (std::uint32_t id : {0u, 1u, 2u}) {
    const Vec3 f1 = s.particles.force[index_of(s, id)],
               f2 = same.particles.force[index_of(same, id)];
    const Vec3 t1 = s.particles.torque[index_of(s, id)],
               t2 = same.particles.torque[index_of(same, id)];
    EXPECT_LE(norm(f1 - f2), 1e-12 * norm(f2)) << "force on " << id;
    EXPECT_LE(norm(t1 - t2), 1e-12 * norm(t2) + 1e-30) << "torque on " << id;
  }
  // and the runs go on together
  for (int step = 0; step < 200; ++step) {
    if (step % 10 == 0) s.rebuild_neighbors(true);
    s.advance();
    same.advance();
  }
  for (std::uint32_t id : {0u, 1u}) {
    const Vec3 f1 = s.particles.force[index_of(s, id)],
               f2 = same.particles.force[index_of(same, id)];
    EXPECT_LE(norm(f1 - f2), 1e-9 * norm(f2)) << "force on " << id;
  }
}

// The candidate list itself against the O(N^2) list: every pair i < j with |x_i - x_j| at most
// r_i + r_j + skin, rows sorted by partner. Polydisperse clouds, in the cell order of a re-sort
// and in a random order (where many pairs are found from their larger index), on 1 and 2 threads
// (the search takes the parallel path from 1024 particles).
TEST(NeighborList, CandidateListEqualsBruteForce) {
  const double skin = 0.1e-3;
  const int threads_before = omp_get_max_threads();
  for (const std::size_t n : {300u, 3000u}) {
    for (const bool shuffled : {false, true}) {
      std::mt19937_64 rng(20261217 + n + (shuffled ? 1 : 0));
      std::uniform_real_distribution<double> along(0.0, 1.0);
      std::vector<Vec3> x(n);
      std::vector<double> r(n);
      // a dense block and a sparse tail (the grid's cells then span more than the reach along
      // one axis only where the points are few)
      for (std::size_t i = 0; i < n; ++i) {
        const double side = 0.9e-3 * std::cbrt(static_cast<double>(n));  // about packed
        x[i] = {side * along(rng), side * along(rng),
                side * along(rng) * (i % 10 == 0 ? 4.0 : 1.0)};
        r[i] = 0.5e-3 * (0.8 + 0.4 * along(rng));
      }
      if (!shuffled) {
        const auto order = sort_order(x, 2.0 * 0.6e-3 + skin, SortOrder::Cells);
        std::vector<Vec3> xs(n);
        std::vector<double> rs(n);
        for (std::size_t k = 0; k < n; ++k) {
          xs[k] = x[order[k]];
          rs[k] = r[order[k]];
        }
        x = xs;
        r = rs;
      }
      std::vector<std::uint32_t> want_start(n + 1, 0), want;
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = i + 1; j < n; ++j) {
          const double reach = r[i] + r[j] + skin;
          if (norm2(x[j] - x[i]) <= reach * reach) want.push_back(static_cast<std::uint32_t>(j));
        }
        want_start[i + 1] = static_cast<std::uint32_t>(want.size());
      }
      ASSERT_GT(want.size(), n) << "too few pairs for a meaningful test";
      // every candidate test: the vector one on each target this processor has, and the
      // portable one (target 0)
      const SimdTarget before = simd_target();
      for (const SimdTarget target : simd_targets()) {
        set_simd_target(target);
        for (const int threads : {1, 2}) {
          omp_set_num_threads(threads);
          std::vector<std::uint32_t> start, partner;
          find_pairs(x, r, skin, start, partner, true);
          const std::string what = fmt::format("{} particles, shuffled {}, {} threads, {}", n,
                                               shuffled, threads, simd_target_name(target));
          EXPECT_EQ(start, want_start) << what;
          EXPECT_EQ(partner, want) << what;
        }
      }
      set_simd_target(before);
      omp_set_num_threads(threads_before);
    }
  }
}
