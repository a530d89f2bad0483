// Checkpoints: the complete state of a run in one binary file, so a resumed run continues bitwise
// as if it had never stopped.
//
// Layout (little-endian):
//   "WETDEMCP" | u32 format version | u64 payload bytes | u32 CRC-32 (zlib) of the payload |
//   payload
// The payload holds the resolved case, time, step, the neighbour-list bookkeeping, every particle
// array, every contact record (sliding and rolling springs, bridge volume, was_in_contact, rupture
// distance) of the pair table in its order, the particle-wall records, and the sizes of the
// append-only output files at that moment (so a resume cuts them back to exactly that point).
// Fields are written one by one (no struct padding), so equal states give equal files.
// No random numbers are drawn after setup, so there is no generator state to keep.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "wetdem/engine/system.hpp"

namespace wetdem {

// (7: with the species of each particle, written where any particle is of another species
// than the first; else 6. 8: with the mesh walls' slots (their features, contact points and
// normals, WallTable) and whether a list build is due for them, written where the case has a
// mesh wall, with the species always; else 7 or 6. 9: with the servo walls' state
// (displacement, speed, last load), written where the case has a servo wall, with the species
// always and a flag saying whether the mesh section follows; else 8, 7 or 6)
inline constexpr std::uint32_t checkpoint_format_version = 9;

struct CheckpointMeta {
  std::string case_text;                            // resolved case file (TOML)
  std::map<std::string, std::uint64_t> file_sizes;  // append-only outputs -> bytes at this point
  std::uint64_t snapshot = 0;                       // next VTU snapshot number
};

// Serialises System + meta into the checkpoint byte layout.
std::string encode_checkpoint(const System& s, const CheckpointMeta& meta);
// Parses and checks a checkpoint; throws RunError naming `origin` and what is wrong (bad magic,
// unknown version, truncated, checksum mismatch, inconsistent sizes). Fills the state arrays of
// `s` (not its model) and `meta`.
void decode_checkpoint(const std::string& bytes, const std::string& origin, System& s,
                       CheckpointMeta& meta);
// Only the resolved case text of a checkpoint (after the same checks).
std::string checkpoint_case_text(const std::string& bytes, const std::string& origin);

// Writes atomically and durably: temporary file, fsync, rename, fsync of the directory.
void write_checkpoint_file(const std::string& path, const std::string& bytes);
std::string read_file(const std::string& path);

}  // namespace wetdem
