// A part of a run's state that travels between ranks (parallel/mpi_team.hpp): particles with
// every per-particle array, the pair records that the receiver keeps (by the ids of their two
// particles, who may travel in other packets) and the particles' wall entries. Assembling the
// packets a rank receives gives its tables in the one order of the run (Particles::order_code),
// as if cut out of the one-rank state; gathering every rank's owned part gives the one-rank
// state itself, bit for bit (outputs and checkpoints are written from it).
// Pure data and functions: no MPI here (tests/unit/test_state_packet.cpp splits and joins states
// without it).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "wetdem/contact/contact_table.hpp"
#include "wetdem/state/particles.hpp"

namespace wetdem {

class System;

// Where each particle of a list of ids stands: its index by its id (a binary search).
class IdIndex {
 public:
  explicit IdIndex(const std::vector<std::uint32_t>& ids = {});
  // the index of the particle of this id, or -1
  std::int64_t find(std::uint64_t id) const;

 private:
  std::vector<std::pair<std::uint32_t, std::uint32_t>> by_id_;  // (id, index), by id
};

struct StatePacket {
  Particles particles;  // in the one order
  // the pairs: their particles' ids (first before second in the one order), and every per-pair
  // array of PairTable (its topology unused)
  std::vector<std::uint32_t> pair_first_id, pair_second_id;
  PairTable pairs;
  // the wall entries of the packet's particles: how many each has (in particle order), and every
  // per-entry array of WallTable (`wall` included, `start` and `particle` unused)
  std::vector<std::uint32_t> wall_entries;
  WallTable walls;
};

// The particles of `s` with take[i] != 0, the pairs k with take_pair[k] != 0 (their particles
// travel in this packet or another), and the taken particles' wall entries.
StatePacket extract_packet(const System& s, const std::vector<std::uint8_t>& take,
                           const std::vector<std::uint8_t>& take_pair);

// Replaces the particles, pair table and wall table of `s` with the packets' (each particle in
// one packet only): particles in the one order (ascending order_code, then id), every pair whose
// two particles arrived (CSR rows, incidence lists), the wall entries of each particle. The
// per-pair and per-entry arrays are copied as they were. Throws RunError for a particle or pair
// that arrives twice, unless `copies` (copies of one state from several ranks, all alike: the
// first is kept).
void assemble_packets(System& s, const std::vector<StatePacket>& packets, bool copies = false);

// The run's counters, the same on every rank (time, step, list builds, the liquid audit's
// totals, the outlet's and pour's counts), from one System to another.
void copy_run_counters(const System& from, System& to);
// What kind of records the tables keep (rolling springs, a bridge law's third term, mesh slots,
// the walls' number), from one System to another whose tables packets will fill.
void copy_table_kinds(const System& from, System& to);

// Bytes, and back (within one build: the same layout on every rank). decode throws RunError for
// bytes that are not a packet.
std::string encode_packet(const StatePacket& p);
void append_packet(const StatePacket& p, std::string& out);  // (encode_packet, appended)
StatePacket decode_packet(const char* bytes, std::size_t size);

}  // namespace wetdem
