// The pieces of a run on several ranks that need no MPI (parallel/): a state cut into packets,
// sent as bytes and joined again is the state it was, bit for bit (so a rank's part, and rank 0's
// gathered whole, are the one-rank state); the slabs' cuts, owners and ghost layers by hand; and
// the re-sort's order, which must not depend on where the particles stand in the arrays.
#include <gtest/gtest.h>

#include <cmath>

#include "physics/same_state.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/io/state_digest.hpp"
#include "wetdem/neighbor/linked_cells.hpp"
#include "wetdem/parallel/slabs.hpp"
#include "wetdem/parallel/state_packet.hpp"
#include "wetdem/scene/setup.hpp"

using namespace wetdem;

namespace {
// A wet bed that has landed and turns: contacts, bridges, springs, wall entries.
System flowing_bed() {
  Config c;
  c.set("particles.count=600");
  c.set("drum.rotation_start=0.0");
  c.set("particle_particle.rolling_friction=0.05");
  System s = build_system(c);
  s.initialize();
  s.advance_many(6000);
  return s;
}
}  // namespace

TEST(StatePacket, AStateCutInThreeAndJoinedIsTheStateItWas) {
  const System whole = flowing_bed();
  std::size_t bridges = 0;
  for (const double v : whole.pairs.bridge_volume) bridges += v > 0.0;
  ASSERT_GT(bridges, 50u);
  // three parts by id (not by place: every part holds particles from all over the arrays); each
  // pair travels with the part of its first particle
  std::vector<StatePacket> parts;
  for (std::uint32_t r = 0; r < 3; ++r) {
    std::vector<std::uint8_t> take(whole.particles.size()), take_pair(whole.pairs.size());
    for (std::size_t i = 0; i < take.size(); ++i) take[i] = whole.particles.id[i] % 3 == r;
    for (std::size_t k = 0; k < take_pair.size(); ++k) take_pair[k] = take[whole.pairs.first[k]];
    const std::string bytes = encode_packet(extract_packet(whole, take, take_pair));
    parts.push_back(decode_packet(bytes.data(), bytes.size()));
  }
  System joined;
  joined.model = whole.model;
  copy_run_counters(whole, joined);
  copy_table_kinds(whole, joined);
  assemble_packets(joined, {parts[2], parts[0], parts[1]});  // (any order of the packets)
  test::expect_identical(joined, whole, "joined");
  EXPECT_TRUE(test::same_bits(joined.particles.order_code, whole.particles.order_code));
  EXPECT_TRUE(test::same_bits(joined.pairs.row_start, whole.pairs.row_start));
  EXPECT_TRUE(test::same_bits(joined.pairs.incidence, whole.pairs.incidence));
  EXPECT_TRUE(test::same_bits(joined.pairs.force, whole.pairs.force));
  EXPECT_TRUE(test::same_bits(joined.pairs.active, whole.pairs.active));
  EXPECT_TRUE(test::same_bits(joined.pairs.rolling_spring, whole.pairs.rolling_spring));
  EXPECT_TRUE(test::same_bits(joined.wall_table.start, whole.wall_table.start));
  EXPECT_TRUE(test::same_records(joined.wall_table.record, whole.wall_table.record));
  EXPECT_EQ(state_digest(joined), state_digest(whole));
  // a particle in two packets is refused, unless they are copies of one state
  EXPECT_THROW(assemble_packets(joined, {parts[0], parts[0]}), RunError);
  assemble_packets(joined, {parts[0], parts[1], parts[0], parts[2], parts[1]}, true);
  test::expect_identical(joined, whole, "joined from copies");
}

TEST(StatePacket, BytesThatAreNoPacketAreRefused) {
  const std::string none = "not a packet at all, but long enough to be read";
  EXPECT_THROW(decode_packet(none.data(), none.size()), RunError);
  const System whole = flowing_bed();
  std::vector<std::uint8_t> take(whole.particles.size(), 1), take_pair(whole.pairs.size(), 1);
  const std::string bytes = encode_packet(extract_packet(whole, take, take_pair));
  EXPECT_THROW(decode_packet(bytes.data(), bytes.size() - 9), RunError);  // truncated
}

TEST(Slabs, CutsOwnersAndGhostLayersByHand) {
  // 10 bins over [0, 1] along y, 10 particles in each but 40 in bin 7 (130 in all): 4 slabs of
  // 32.5 each. Cut 1 at the first edge with at least 32.5 below: 0.4 (40); cut 2, 65: 0.7 (70);
  // cut 3, 97.5: 0.8 (110).
  std::vector<double> count(10, 10.0);
  count[7] = 40.0;
  const Slabs s = balanced_slabs(1, 0.0, 1.0, count, 4, 0.05);
  ASSERT_EQ(s.ranks(), 4);
  EXPECT_EQ(s.cut[0], -INFINITY);
  EXPECT_DOUBLE_EQ(s.cut[1], 0.4);
  EXPECT_DOUBLE_EQ(s.cut[2], 0.7);
  EXPECT_DOUBLE_EQ(s.cut[3], 0.8);
  EXPECT_EQ(s.cut[4], INFINITY);
  EXPECT_EQ(s.owner({9.0, -3.0, 9.0}), 0);  // (below the box: the first slab)
  EXPECT_EQ(s.owner({0.0, 0.4, 0.0}), 1);   // a cut belongs to the slab above it
  EXPECT_EQ(s.owner({0.0, 0.75, 0.0}), 2);
  EXPECT_EQ(s.owner({0.0, 5.0, 0.0}), 3);
  // slab 1 holds [0.35, 0.75) with its ghosts
  EXPECT_TRUE(s.reaches(1, {0.0, 0.36, 0.0}));
  EXPECT_TRUE(s.reaches(1, {0.0, 0.74, 0.0}));
  EXPECT_FALSE(s.reaches(1, {0.0, 0.34, 0.0}));
  EXPECT_FALSE(s.reaches(1, {0.0, 0.76, 0.0}));
  EXPECT_EQ(longest_axis({0, 0, 0}, {1, 3, 2}), 1);
  const bool not_y[3] = {true, false, true};  // (y periodic: the slabs go along z)
  EXPECT_EQ(longest_axis({0, 0, 0}, {1, 3, 2}, not_y), 2);
  const bool none[3] = {false, false, false};
  EXPECT_EQ(longest_axis({0, 0, 0}, {1, 3, 2}, none), -1);
  // no particles: every cut at the bottom, all owned by the last slab (none empty reversed)
  const Slabs e = balanced_slabs(0, 0.0, 1.0, std::vector<double>(10, 0.0), 3, 0.1);
  EXPECT_LE(e.cut[1], e.cut[2]);
}

TEST(SortOrder, TiesInACellGoByIdNotByPlace) {
  // three particles in one cell and one in the next: the order is (cell, id) wherever they are
  // in the arrays
  const std::vector<Vec3> x = {
      {0.15, 0.1, 0.1}, {0.1, 0.1, 0.1}, {0.9, 0.1, 0.1}, {0.12, 0.1, 0.1}};
  const std::vector<std::uint32_t> id = {7, 9, 1, 3};
  const CellGrid g = make_grid({0, 0, 0}, {1, 0.2, 0.2}, 4, 0.5);
  std::vector<std::uint64_t> key;
  const std::vector<std::uint32_t> order = sort_order(x, id, g, SortOrder::Cells, key);
  EXPECT_EQ(order, (std::vector<std::uint32_t>{3, 0, 1, 2}));  // ids 3, 7, 9, then 1
  EXPECT_EQ(key[0], key[1]);
  EXPECT_LT(key[0], key[2]);
}
