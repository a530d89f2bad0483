// frames.bin: round trip in float64 and float32, with the rupture counts, raw and compressed; a
// file of version 1 (before the counts) written byte by byte from the documented layout reads and
// appends in its own version; a truncated last frame is left out cleanly, truncation to a frame
// count or a step, appending after a resume, errors a user can act on.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "wetdem/analysis/frames.hpp"
#include "wetdem/core/error.hpp"

using namespace wetdem;
namespace fs = std::filesystem;

namespace {
Frame sample(std::uint64_t step, std::size_t n, std::size_t bridges) {
  Frame f;
  f.step = step;
  f.time = 2.5e-6 * static_cast<double>(step);
  f.drum_angular_velocity = 2.617993877991494;
  f.drum_angle = 0.1 * static_cast<double>(step);
  f.walls = 3;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = static_cast<double>(i) + 0.1 * static_cast<double>(step);
    f.id.push_back(static_cast<std::uint32_t>(i));
    f.position.push_back({1e-3 * a, -2e-3 * a, 3e-4 * a});
    f.velocity.push_back({0.1 * a, 0.01, -0.3});
    f.radius.push_back(1.25e-3);
    f.liquid.push_back(6.54e-10 * (1.0 + 1e-3 * a));
    f.ruptures.push_back(static_cast<std::uint32_t>(3 * i + step % 7 + (i == 7 ? 70000 : 0)));
    f.released_liquid.push_back(1e-10 * a + 1e-6);  // (float64 kept whatever the value size)
  }
  for (std::size_t k = 0; k < bridges; ++k) {
    f.bridge_a.push_back(static_cast<std::uint32_t>(k));
    f.bridge_b.push_back(k % 5 == 0 ? frame_wall_id(0) : static_cast<std::uint32_t>(k + 1));
    f.bridge_volume.push_back(1e-10 * static_cast<double>(k + 1));
  }
  return f;
}

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() /
         ("wetdem_test_" + name + "_" + std::to_string(getpid()) + "_frames.bin");
}
}  // namespace

TEST(AnalysisFrames, Float64RoundTripIsExact) {
  const auto path = temp("f64");
  {
    FrameWriter w(path.string(), 8, false);
    for (std::uint64_t s : {0, 4000, 8000}) w.write(sample(s, 50, 20));
  }
  const FrameReader r(path.string());
  ASSERT_EQ(r.size(), 3u);
  EXPECT_TRUE(r.note().empty());
  const Frame a = sample(4000, 50, 20), b = r.read(1);
  EXPECT_EQ(b.step, a.step);
  EXPECT_EQ(b.time, a.time);
  EXPECT_EQ(b.drum_angular_velocity, a.drum_angular_velocity);
  EXPECT_EQ(b.walls, 3u);
  EXPECT_EQ(b.id, a.id);
  EXPECT_EQ(b.position, a.position);
  EXPECT_EQ(b.velocity, a.velocity);
  EXPECT_EQ(b.liquid, a.liquid);
  EXPECT_EQ(b.bridge_b, a.bridge_b);
  EXPECT_EQ(b.bridge_volume, a.bridge_volume);
  EXPECT_TRUE(frame_is_wall(b.bridge_b[0]));
  fs::remove(path);
}

TEST(AnalysisFrames, RuptureCountsRoundTripRawAndCompressed) {
  for (const bool zstd : {false, true}) {
    SCOPED_TRACE(zstd ? "compressed" : "raw");
    const auto path = temp("ruptures");
    {
      FrameWriter w(path.string(), 4, false, zstd);
      for (std::uint64_t s : {0, 1}) w.write(sample(s, 40, 10));
    }
    std::ifstream in(path, std::ios::binary);
    char header[12];
    in.read(header, 12);
    std::uint32_t version;
    std::memcpy(&version, header + 8, 4);
    EXPECT_EQ(version, zstd ? 4u : 3u);
    const FrameReader r(path.string());
    EXPECT_TRUE(r.has_ruptures());
    EXPECT_EQ(r.read(1).ruptures, sample(1, 40, 10).ruptures);
    EXPECT_EQ(r.read(0).ruptures[7], 70021u);  // 3 * 7 + 70000: beyond 16 bits
    EXPECT_EQ(r.read(1).released_liquid, sample(1, 40, 10).released_liquid);
    Frame short_of_counts = sample(2, 40, 10);
    short_of_counts.released_liquid.pop_back();
    EXPECT_THROW(FrameWriter(path.string(), 4, true).write(short_of_counts), RunError);
    fs::remove(path);
  }
}

// Version 1 by hand, float64: file header; one frame of 2 particles and 1 bridge.
TEST(AnalysisFrames, VersionOneFileReadsWithoutCountsAndAppendsInVersionOne) {
  const auto path = temp("v1");
  std::string b("WDMFRAME", 8);
  auto u32 = [&](std::uint32_t v) { b.append(reinterpret_cast<const char*>(&v), 4); };
  auto u64 = [&](std::uint64_t v) { b.append(reinterpret_cast<const char*>(&v), 8); };
  auto f64 = [&](double v) { b.append(reinterpret_cast<const char*>(&v), 8); };
  u32(1);
  u32(32);
  u32(8);
  u32(0x01020304u);
  u64(0);
  const std::uint64_t frame_bytes = 64 + 2 * (4 + 8 * 8) + 1 * (8 + 8) + 8;
  b += "FRAM";
  u32(64);
  u64(frame_bytes);
  u64(400);     // step
  f64(1e-3);    // time
  f64(2.5);     // drum angular velocity
  f64(0.0025);  // drum angle
  u32(2);       // particles
  u32(1);       // bridges
  u32(3);       // walls
  u32(0);
  for (std::uint32_t id : {5u, 9u}) {
    u32(id);
    for (int c = 0; c < 8; ++c) f64(id + 0.125 * c);
  }
  u32(5);
  u32(9);
  f64(2e-10);
  b += "ENDF";
  u32(2);
  { std::ofstream(path, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size())); }
  {
    const FrameReader r(path.string());
    ASSERT_EQ(r.size(), 1u);
    EXPECT_FALSE(r.has_ruptures());
    const Frame f = r.read(0);
    EXPECT_TRUE(f.ruptures.empty());
    EXPECT_EQ(f.id, (std::vector<std::uint32_t>{5, 9}));
    EXPECT_EQ(f.liquid[1], 9 + 0.125 * 7);
    EXPECT_EQ(f.bridge_volume, std::vector<double>{2e-10});
  }
  FrameWriter(path.string(), 8, true).write(sample(800, 2, 1));  // (its counts are not written)
  EXPECT_EQ(fs::file_size(path), b.size() + frame_bytes);
  const FrameReader r(path.string());
  EXPECT_EQ(r.size(), 2u);
  EXPECT_FALSE(r.has_ruptures());
  fs::remove(path);
}

TEST(AnalysisFrames, Float32KeepsSevenDigits) {
  const auto path = temp("f32");
  { FrameWriter(path.string(), 4, false).write(sample(10, 30, 9)); }
  const FrameReader r(path.string());
  EXPECT_EQ(r.value_bytes(), 4);
  const Frame a = sample(10, 30, 9), b = r.read(0);
  EXPECT_EQ(b.time, a.time);  // header values stay float64
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(b.position[i].x, a.position[i].x, 1e-7 * std::fabs(a.position[i].x) + 1e-30);
    EXPECT_NEAR(b.liquid[i], a.liquid[i], 1e-7 * a.liquid[i]);
  }
  fs::remove(path);
}

TEST(AnalysisFrames, PartialLastFrameIsLeftOutAndAppendCutsIt) {
  const auto path = temp("partial");
  {
    FrameWriter w(path.string(), 4, false);
    for (std::uint64_t s : {0, 1, 2}) w.write(sample(s, 40, 10));
  }
  const auto whole = fs::file_size(path);
  {  // half a frame, as a killed run leaves it
    FrameWriter w(temp("tmp").string(), 4, false);
    w.write(sample(3, 40, 10));
  }
  {
    std::ifstream in(temp("tmp"), std::ios::binary);
    std::string s((std::istreambuf_iterator<char>(in)), {});
    std::ofstream out(path, std::ios::binary | std::ios::app);
    out.write(s.data() + 32, static_cast<std::streamsize>((s.size() - 32) / 2));
  }
  fs::remove(temp("tmp"));
  {
    const FrameReader r(path.string());
    EXPECT_EQ(r.size(), 3u);
    EXPECT_FALSE(r.note().empty());
    EXPECT_EQ(r.read(2).step, 2u);
  }
  {  // a resumed run appends after the last whole frame
    FrameWriter w(path.string(), 4, true);
    EXPECT_EQ(fs::file_size(path), whole);
    w.write(sample(3, 40, 10));
  }
  const FrameReader r(path.string());
  EXPECT_EQ(r.size(), 4u);
  EXPECT_TRUE(r.note().empty());
  EXPECT_EQ(truncate_frames_after_step(path.string(), 1), 2u);
  EXPECT_EQ(FrameReader(path.string()).size(), 2u);
  EXPECT_EQ(truncate_frames(path.string(), 1), 1u);
  EXPECT_EQ(FrameReader(path.string()).index().back().step, 0u);
  EXPECT_THROW(FrameWriter(path.string(), 8, true), RunError);  // precision must match
  fs::remove(path);
}

TEST(AnalysisFrames, MissingOrForeignFilesSayWhatIsWrong) {
  const auto path = temp("foreign");
  fs::remove(path);
  try {
    FrameReader r(path.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
  { std::ofstream(path) << "time,kinetic_energy\n0,1\n1,2\n3,4 and more text to be long enough"; }
  try {
    FrameReader r(path.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a wetdem frame file"), std::string::npos) << e.what();
  }
  { FrameWriter(path.string(), 4, false); }  // header only: no whole frame yet
  EXPECT_THROW(FrameReader(path.string()), InputError);
  fs::remove(path);
}
