// Whether two runs are in the same state, bit for bit: the determinism tests (thread counts,
// vector targets, fused steps, resume) compare a run with its reference by these.
#pragma once

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "wetdem/engine/system.hpp"

namespace wetdem::test {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// The wall records' sliding springs, bridge volumes and was_in_contact.
inline bool same_records(const std::vector<ContactRecord>& a, const std::vector<ContactRecord>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const ContactRecord &x = a[k], &y = b[k];
    if (std::memcmp(&x.sliding_spring, &y.sliding_spring, sizeof(Vec3)) != 0 ||
        std::memcmp(&x.bridge_volume, &y.bridge_volume, sizeof(double)) != 0 ||
        x.was_in_contact != y.was_in_contact)
      return false;
  }
  return true;
}

// The pair records' sliding springs, bridge volumes and was_in_contact.
inline bool same_records(const PairTable& a, const PairTable& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const PairRecord &x = a.record[k], &y = b.record[k];
    if (std::memcmp(&x.sliding_spring, &y.sliding_spring, sizeof(Vec3)) != 0 ||
        std::memcmp(&a.bridge_volume[k], &b.bridge_volume[k], sizeof(double)) != 0 ||
        a.was_in_contact[k] != b.was_in_contact[k])
      return false;
  }
  return true;
}

// Every part of the state that a step computes: the particles, the pair list and its records and
// outputs, the wall entries, their records, outputs and mesh slots.
inline void expect_identical(const System& a, const System& b, const std::string& what) {
  EXPECT_EQ(a.step, b.step) << what;
  EXPECT_TRUE(a.particles.id == b.particles.id) << what << ": internal order";
  EXPECT_TRUE(same_bits(a.particles.position, b.particles.position)) << what << ": positions";
  EXPECT_TRUE(same_bits(a.particles.velocity, b.particles.velocity)) << what << ": velocities";
  EXPECT_TRUE(same_bits(a.particles.angular_velocity, b.particles.angular_velocity))
      << what << ": angular velocities";
  EXPECT_TRUE(same_bits(a.particles.film_volume, b.particles.film_volume)) << what << ": films";
  EXPECT_TRUE(a.pairs.first == b.pairs.first && a.pairs.second == b.pairs.second)
      << what << ": pair list";
  EXPECT_TRUE(same_records(a.pairs, b.pairs)) << what << ": pair records";
  EXPECT_TRUE(same_bits(a.pairs.normal_force, b.pairs.normal_force)) << what << ": f_n";
  EXPECT_TRUE(same_bits(a.pairs.capillary_force, b.pairs.capillary_force)) << what << ": F_cap";
  EXPECT_TRUE(same_bits(a.pairs.bridge_volume, b.pairs.bridge_volume)) << what << ": V_b";
  EXPECT_TRUE(a.wall_table.wall == b.wall_table.wall && a.wall_table.start == b.wall_table.start)
      << what << ": wall entries";
  EXPECT_TRUE(same_records(a.wall_table.record, b.wall_table.record)) << what << ": wall records";
  EXPECT_TRUE(same_bits(a.wall_table.normal_force, b.wall_table.normal_force))
      << what << ": wall f_n";
  EXPECT_TRUE(same_bits(a.wall_table.capillary_force, b.wall_table.capillary_force))
      << what << ": wall F_cap";
  EXPECT_TRUE(same_bits(a.wall_table.tangential_force, b.wall_table.tangential_force))
      << what << ": wall f_t";
  EXPECT_TRUE(same_bits(a.wall_table.mesh_feature, b.wall_table.mesh_feature))
      << what << ": mesh features";
  EXPECT_TRUE(same_bits(a.wall_table.mesh_point, b.wall_table.mesh_point))
      << what << ": mesh contact points";
}

}  // namespace wetdem::test
