// The checkpoint reader on damaged and crafted files (issue 6: "a truncated or altered checkpoint
// is refused with a clear message, never read as garbage"). The fixture is a real checkpoint of a
// settled wet drum of 40 particles (tests/fuzz/corpus/checkpoint/wet_drum_40.bin: contacts,
// bridges, wall records), written in format version 4, in its version 5 form (version 4 plus
// the periods each particle crossed, boundary/periodic.hpp) and version 6 (the rupture counts).
// Every damage must give a RunError "checkpoint '...' is unusable: <why>".
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "support/messages.hpp"
#include "wetdem/case/config.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/io/checkpoint.hpp"
#include "wetdem/scene/setup.hpp"

using namespace wetdem;

namespace {

constexpr std::size_t header = 24;

std::string fixture_v4() {
  std::ifstream in(std::string(WETDEM_SOURCE_DIR) + "/tests/fuzz/corpus/checkpoint/wet_drum_40.bin",
                   std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string reseal(std::string b);

// A payload of version `version`: `b`'s, then `tail`, sealed again.
std::string upgraded(std::string b, std::uint32_t version, const std::string& tail) {
  std::memcpy(b.data() + 8, &version, 4);
  return reseal(b + tail);
}
// An array of `count` zero values of `bytes` each, as the checkpoint writes it (its count first).
std::string zeros(std::uint64_t count, std::size_t bytes) {
  return std::string(reinterpret_cast<const char*>(&count), 8) + std::string(count * bytes, '\0');
}

// Version 5 by hand: version 4's payload, then the images (three int32 per particle, all zero:
// no period crossed), what left through the outlet (two doubles, two counts: none) and what was
// poured (a count and the first id: none).
std::string v5_of(const std::string& v4, std::uint64_t particles) {
  return upgraded(v4, 5, zeros(particles, 12) + std::string(8 * 4 + 8 + 4, '\0'));
}

// Version 6 by hand: version 5's payload, then the rupture counts (one uint32 per particle) and
// the released liquid (one double per particle), all zero: counted from the resume on.
std::string v6_of(const std::string& v5, std::uint64_t particles) {
  return upgraded(v5, 6, zeros(particles, 4) + zeros(particles, 8));
}

std::string fixture() {
  return v6_of(v5_of(fixture_v4(), 40), 40);
}

// The header's size and checksum made to match the payload again (a crafted file).
std::string reseal(std::string b) {
  const std::uint64_t n = b.size() - header;
  const auto sum = static_cast<std::uint32_t>(
      crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(b.data() + header),
            static_cast<uInt>(n)));
  std::memcpy(b.data() + 12, &n, 8);
  std::memcpy(b.data() + 20, &sum, 4);
  return b;
}

System decoded(const std::string& bytes, CheckpointMeta& meta) {
  System s;
  s.model = build_model(Config::from_string(checkpoint_case_text(bytes, "ck.bin"), "ck.bin"));
  decode_checkpoint(bytes, "ck.bin", s, meta);
  return s;
}

// The message of the RunError decoding `bytes` throws.
std::string refusal(const std::string& bytes) {
  return test::error_message<RunError>(
      [&] {
        CheckpointMeta meta;
        System s;
        s.model = build_model(Config());
        decode_checkpoint(bytes, "ck.bin", s, meta);
      },
      "a RunError");
}

void expect_refused(const std::string& bytes, const std::string& why) {
  const std::string m = refusal(bytes);
  EXPECT_EQ(m.rfind("checkpoint 'ck.bin' is unusable: ", 0), 0u) << m;
  EXPECT_NE(m.find(why), std::string::npos) << "'" << why << "' not in: " << m;
}

}  // namespace

TEST(CheckpointFormat, Version4ReadsWithNoPeriodCrossedAndWritesAsVersion5) {
  const std::string v4 = fixture_v4();
  ASSERT_GT(v4.size(), 10000u);
  std::uint32_t version;
  std::memcpy(&version, v4.data() + 8, 4);
  ASSERT_EQ(version, 4u);
  CheckpointMeta meta;
  System s = decoded(v4, meta);
  ASSERT_EQ(s.particles.image.size(), 40u);
  for (const Image& m : s.particles.image) EXPECT_EQ(m, Image{});
  EXPECT_TRUE(encode_checkpoint(s, meta) == v6_of(v5_of(v4, 40), 40));
}

TEST(CheckpointFormat, Version5ReadsWithNoRupturesCountedAndWritesAsVersion6) {
  const std::string v5 = v5_of(fixture_v4(), 40);
  CheckpointMeta meta;
  System s = decoded(v5, meta);
  EXPECT_EQ(s.particles.ruptures, std::vector<std::uint32_t>(40, 0));
  EXPECT_EQ(s.particles.released_liquid, std::vector<double>(40, 0.0));
  s.particles.ruptures[3] = 17;  // and the counts are kept
  s.particles.released_liquid[3] = 2.5e-10;
  const std::string v6 = encode_checkpoint(s, meta);
  CheckpointMeta meta6;
  const System back = decoded(v6, meta6);
  EXPECT_EQ(back.particles.ruptures[3], 17u);
  EXPECT_EQ(back.particles.released_liquid[3], 2.5e-10);
}

TEST(CheckpointFormat, RealCheckpointDecodesAndEncodesToTheSameBytes) {
  const std::string bytes = fixture();
  ASSERT_GT(bytes.size(), 10000u);
  CheckpointMeta meta;
  System s = decoded(bytes, meta);
  EXPECT_EQ(s.particles.size(), 40u);
  EXPECT_EQ(s.step, 60000u);
  std::size_t bridges = 0, touching = 0;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    bridges += s.pairs.bridge_volume[k] > 0;
    touching += s.pairs.was_in_contact[k];
  }
  EXPECT_GT(bridges, 0u);
  EXPECT_GT(touching, 0u);
  EXPECT_TRUE(encode_checkpoint(s, meta) == bytes);
}

TEST(CheckpointFormat, BadMagicIsRefused) {
  std::string b = fixture();
  b[3] = 'x';
  expect_refused(b, "not a wetdem checkpoint");
  expect_refused("", "not a wetdem checkpoint");
  expect_refused("WETDEMCP", "not a wetdem checkpoint");
}

TEST(CheckpointFormat, WrongVersionIsRefused) {
  std::string b = fixture();
  const std::uint32_t v = checkpoint_format_version + 1;
  std::memcpy(b.data() + 8, &v, 4);
  expect_refused(b, "format version " + std::to_string(v) + " (this wetdem reads versions 4 to " +
                        std::to_string(checkpoint_format_version) + ")");
}

TEST(CheckpointFormat, EveryTruncationIsRefused) {
  const std::string b = fixture();
  expect_refused(b.substr(0, b.size() / 2), "truncated");
  for (std::size_t n = 0; n < b.size(); n += (n < 64 ? 1 : 97)) {
    const std::string m = refusal(b.substr(0, n));
    EXPECT_EQ(m.rfind("checkpoint 'ck.bin' is unusable: ", 0), 0u) << n << ": " << m;
  }
  expect_refused(b + "x", "padded");
}

TEST(CheckpointFormat, FlippedBytesAreRefusedByTheChecksum) {
  const std::string b = fixture();
  for (std::size_t at = header; at < b.size(); at += 131) {
    std::string d = b;
    d[at] = static_cast<char>(d[at] ^ 0x01);
    expect_refused(d, "the checksum does not match (corrupted)");
  }
  std::string d = b;
  d[20] = static_cast<char>(d[20] ^ 0x80);  // the stored checksum itself
  expect_refused(d, "checksum does not match");
}

TEST(CheckpointFormat, BadTopologyWithACorrectChecksumIsRefused) {
  const std::string bytes = fixture();
  CheckpointMeta meta;
  const System good = decoded(bytes, meta);
  ASSERT_GT(good.pairs.first.size(), 2u);
  const auto n = static_cast<std::uint32_t>(good.particles.size());
  {  // a pair with a particle that does not exist
    System s = good;
    s.pairs.second[1] = n + 3;
    expect_refused(encode_checkpoint(s, meta), "a pair refers to a particle that does not exist");
  }
  {  // a pair listed under the wrong particle
    System s = good;
    s.pairs.first[0] = s.pairs.first[0] + 1;
    expect_refused(encode_checkpoint(s, meta), "a pair refers to a particle that does not exist");
  }
  {  // pair rows that do not add up to the pair count
    System s = good;
    s.pairs.row_start[n] -= 1;
    expect_refused(encode_checkpoint(s, meta), "the pair rows do not add up");
  }
  {  // rows that go backwards
    System s = good;
    std::size_t i = 1;
    while (i < n && s.pairs.row_start[i] == 0) ++i;
    s.pairs.row_start[i - 1] = s.pairs.row_start[i] + 1;
    expect_refused(encode_checkpoint(s, meta), "");
  }
  {  // a row past the end, then one going back (read out of bounds before; fuzz_checkpoint)
    System s = good;
    s.pairs.row_start[1] = static_cast<std::uint32_t>(s.pairs.first.size() + 50);
    expect_refused(encode_checkpoint(s, meta), "the pair rows are not ascending");
  }
  {  // a particle array of another length
    System s = good;
    s.particles.radius.pop_back();
    expect_refused(encode_checkpoint(s, meta), "an array has 39 entries where 40 were expected");
  }
  {  // a wall record for a wall that does not exist
    System s = good;
    ASSERT_GT(s.wall_table.size(), 0u);
    s.wall_table.wall.back() = static_cast<std::uint32_t>(s.wall_table.walls);
    expect_refused(encode_checkpoint(s, meta), "refers to a wall that does not exist");
  }
  {  // wall rows that do not add up
    System s = good;
    s.wall_table.start.back() += 1;
    expect_refused(encode_checkpoint(s, meta), "the particle-wall rows do not add up");
  }
  {  // bytes after the last section
    expect_refused(reseal(bytes + std::string(8, '\0')), "bytes after the last section");
  }
  {  // an absurd array size: refused before anything is allocated
    std::string b = bytes;
    std::uint64_t len;  // the case text comes first: u64 length, then the text
    std::memcpy(&len, b.data() + header, 8);
    const std::uint64_t huge = std::uint64_t(1) << 62;
    std::memcpy(b.data() + header, &huge, 8);
    expect_refused(reseal(b), "truncated");
  }
}

TEST(CheckpointFormat, NonFiniteOrImpossibleStateWithACorrectChecksumIsRefused) {
  const std::string bytes = fixture();
  CheckpointMeta meta;
  const System good = decoded(bytes, meta);
  {
    System s = good;
    s.particles.position[7].y = std::nan("");
    expect_refused(encode_checkpoint(s, meta), "particle");
  }
  {
    System s = good;
    s.particles.velocity[3].x = INFINITY;
    expect_refused(encode_checkpoint(s, meta), "particle");
  }
  {
    System s = good;
    s.particles.radius[2] = -1e-3;
    expect_refused(encode_checkpoint(s, meta), "particle");
  }
  {
    System s = good;
    s.particles.film_volume[5] = -1e-12;
    expect_refused(encode_checkpoint(s, meta), "particle");
  }
  {
    System s = good;
    s.pairs.bridge_volume[0] = std::nan("");
    expect_refused(encode_checkpoint(s, meta), "contact");
  }
  {
    System s = good;
    s.time = -1.0;
    expect_refused(encode_checkpoint(s, meta), "time");
  }
}
