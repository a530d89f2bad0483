// frames.bin: round trip in float64 and float32, with the rupture counts, raw and compressed; a
// file of version 1 (before the counts) written byte by byte from the documented layout reads and
// appends in its own version; a truncated last frame is left out cleanly, truncation to a frame
// count or a step, appending after a resume, errors a user can act on. Version 5 (frames coded
// against the frames before): any order of reading, particles and bridges that come and go, an
// unchanged frame costing next to nothing, a resumed run's file byte for byte the uninterrupted
// one's.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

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
  // raw (version 3), each frame compressed alone (4), against the frame before (5)
  for (const std::uint32_t expected : {3u, 4u, 5u}) {
    SCOPED_TRACE(expected);
    const auto path = temp("ruptures");
    {
      FrameWriter w(path.string(), 4, false, expected > 3, expected == 5 ? 10 : 0);
      for (std::uint64_t s : {0, 1}) w.write(sample(s, 40, 10));
    }
    std::ifstream in(path, std::ios::binary);
    char header[12];
    in.read(header, 12);
    std::uint32_t version;
    std::memcpy(&version, header + 8, 4);
    EXPECT_EQ(version, expected);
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

namespace {
// A sequence of frames in which particles move (positions drift and accelerate), a particle
// leaves and another comes, bridges form, rupture and change volume, and a wall bridge comes and
// goes; bridges in order of (a, b), as the recorder writes them.
std::vector<Frame> moving_frames(std::size_t count) {
  std::vector<Frame> out;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Frame f = sample(0, 60, 0);
  for (std::size_t k = 0; k < count; ++k) {
    f.step = 400 * k;
    f.time = 1e-3 * static_cast<double>(k);
    for (std::size_t i = 0; i < f.size(); ++i) {
      f.velocity[i] += Vec3{1e-3 * u(rng), -9.81e-3, 1e-4 * u(rng)};
      f.position[i] += 1e-3 * f.velocity[i];
      if (i % 4 == 0) f.liquid[i] *= 1.0 + 1e-3 * u(rng);
    }
    if (k == 6) {  // particle 3 leaves, particle 900 comes
      f.id.erase(f.id.begin() + 3);
      for (auto* v : {&f.position, &f.velocity}) v->erase(v->begin() + 3);
      for (auto* v : {&f.radius, &f.liquid, &f.released_liquid}) v->erase(v->begin() + 3);
      f.ruptures.erase(f.ruptures.begin() + 3);
      f.id.push_back(900);
      f.position.push_back({0.01, 0.02, 0.0});
      f.velocity.push_back({0.0, -0.1, 0.0});
      f.radius.push_back(1.25e-3);
      f.liquid.push_back(3e-10);
      f.ruptures.push_back(0);
      f.released_liquid.push_back(0.0);
    }
    f.ruptures[k % f.size()] += 1;
    f.released_liquid[k % f.size()] += 2e-11;
    // bridges: pairs (i, i + 1 + k % 3) of every third particle, a wall bridge on some frames
    f.bridge_a.clear();
    f.bridge_b.clear();
    f.bridge_volume.clear();
    for (std::size_t i = 0; i + 3 < f.size(); i += 3) {
      f.bridge_a.push_back(f.id[i]);
      f.bridge_b.push_back(f.id[i + 1 + (i / 3 + k) % 3 / 2]);
      f.bridge_volume.push_back(1e-10 * (1.0 + 0.01 * static_cast<double>((i + k / 2) % 5)));
      if (k % 4 < 2 && i == 9) {
        f.bridge_a.push_back(f.id[i]);
        f.bridge_b.push_back(frame_wall_id(1));
        f.bridge_volume.push_back(4e-11);
      }
    }
    out.push_back(f);
  }
  return out;
}

void expect_same_frame(const Frame& a, const Frame& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.velocity, b.velocity);
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_EQ(a.liquid, b.liquid);
  EXPECT_EQ(a.ruptures, b.ruptures);
  EXPECT_EQ(a.released_liquid, b.released_liquid);
  EXPECT_EQ(a.bridge_a, b.bridge_a);
  EXPECT_EQ(a.bridge_b, b.bridge_b);
  EXPECT_EQ(a.bridge_volume, b.bridge_volume);
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}
}  // namespace

TEST(AnalysisFrames, PredictedFramesReadBackInAnyOrderAcrossGroups) {
  const std::vector<Frame> frames = moving_frames(23);
  for (const int vb : {8, 4}) {
    SCOPED_TRACE(vb);
    const auto path = temp("predicted");
    {
      FrameWriter w(path.string(), vb, false, true, 5);
      for (const auto& f : frames) w.write(f);
    }
    const FrameReader r(path.string());
    ASSERT_EQ(r.size(), frames.size());
    EXPECT_EQ(r.version(), 5);
    EXPECT_TRUE(r.predicted());
    for (std::size_t k = 0; k < frames.size(); ++k) EXPECT_EQ(r.index()[k].predicted, k % 5 != 0);
    // float64 frames hold the values exactly; float32 ones their float32 rounding
    auto expected = [&](std::size_t k) {
      Frame f = frames[k];
      if (vb == 4) {
        for (auto* v : {&f.position, &f.velocity})
          for (auto& x : *v)
            x = {static_cast<float>(x.x), static_cast<float>(x.y), static_cast<float>(x.z)};
        for (auto* v : {&f.radius, &f.liquid, &f.bridge_volume})
          for (auto& x : *v) x = static_cast<float>(x);
      }
      return f;
    };
    std::vector<std::size_t> order(frames.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::vector<std::size_t> reverse(order.rbegin(), order.rend()), shuffled = order;
    std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(3));
    for (const auto& o : {order, reverse, shuffled})
      for (std::size_t k : o) {
        SCOPED_TRACE(k);
        expect_same_frame(r.read(k), expected(k));
      }
    fs::remove(path);
  }
}

TEST(AnalysisFrames, PredictedFrameEqualToTheOneBeforeCostsNextToNothing) {
  // 2000 particles at rest: frame 1 equals frame 0 (all residuals zero), frame 2 moves every
  // particle by one unit in the last place of x (residuals 2, zig-zag coded), which the linear
  // prediction of frame 3 continues exactly
  std::vector<Frame> f(4, sample(0, 2000, 1500));
  for (std::size_t i = 0; i < 2000; ++i) {
    f[2].position[i].x = std::nextafter(f[0].position[i].x, 1.0);
    f[3].position[i].x = std::nextafter(f[2].position[i].x, 1.0);
  }
  const auto path = temp("still");
  {
    FrameWriter w(path.string(), 8, false, true);
    for (const auto& x : f) w.write(x);
  }
  const FrameReader r(path.string());
  const auto& ix = r.index();
  EXPECT_GT(ix[0].bytes, 20000u);
  for (std::size_t k : {1, 3}) EXPECT_LT(ix[k].bytes, ix[0].bytes / 50) << k << " " << ix[k].bytes;
  EXPECT_LT(ix[2].bytes, ix[0].bytes / 10);
  for (std::size_t k = 0; k < 4; ++k) expect_same_frame(r.read(k), f[k]);
  fs::remove(path);
}

TEST(AnalysisFrames, PredictedFileResumedAfterACutIsTheUninterruptedFile) {
  const std::vector<Frame> frames = moving_frames(17);
  const auto whole = temp("whole"), resumed = temp("resumed");
  {
    FrameWriter w(whole.string(), 4, false, true, 5);
    for (const auto& f : frames) w.write(f);
  }
  // a run killed after 13 frames, resumed from its checkpoint at frame 7 (mid-group), then cut
  // back again to a group's first frame and to its second (10, 11) and resumed each time
  {
    FrameWriter w(resumed.string(), 4, false, true, 5);
    for (std::size_t k = 0; k < 13; ++k) w.write(frames[k]);
  }
  for (const std::size_t keep : {7u, 10u, 11u}) {
    EXPECT_EQ(truncate_frames(resumed.string(), keep), keep);
    FrameWriter w(resumed.string(), 4, true, true, 5);
    for (std::size_t k = keep; k < (keep == 11u ? 17u : 13u); ++k) w.write(frames[k]);
  }
  EXPECT_TRUE(bytes_of(whole) == bytes_of(resumed));
  fs::remove(whole);
  fs::remove(resumed);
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
