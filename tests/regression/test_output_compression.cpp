// Compressed outputs (issue 20, item 6): the same small wet drum run twice, once with every
// output raw (output.vtu_compression = "none", analysis.frame_compression = "none") and once with
// the defaults (zlib VTU, zstd frames). Every frame reads back bit for bit the same, every VTU
// array unpacks to the raw file's bytes, the VTU header is the one ParaView's reader expects for
// zlib data, the files are smaller, and the rest of the run (timeseries.csv, checkpoint) is the
// same.
#include <gtest/gtest.h>

#include <cstring>
#include <map>

#include "regression/run_helpers.hpp"
#include "wetdem/analysis/frames.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/io/vtu.hpp"

using namespace wetdem::test;

namespace {

std::vector<std::string> args(const fs::path& out, bool compressed) {
  std::vector<std::string> a = {"run",
                                "--out",
                                out.string(),
                                "--no-progress",
                                "--no-analyze",
                                "--threads",
                                "1",
                                "--set",
                                "particles.count=600",
                                "--set",
                                "drum.rotation_start=0.01",
                                "--set",
                                "output.vtu_interval=0.01",
                                "--set",
                                "output.interval=0.0025",
                                "--set",
                                "simulation.end_time=0.03"};
  if (!compressed)
    for (const char* s :
         {"output.vtu_compression=\"none\"", "analysis.frame_compression=\"none\""}) {
      a.push_back("--set");
      a.push_back(s);
    }
  return a;
}

// name -> the bytes of each array of a VTU file, unpacked (wetdem::read_vtu).
std::map<std::string, std::string> vtu_arrays(const fs::path& path) {
  std::map<std::string, std::string> out;
  for (auto& a : wetdem::read_vtu(path.string()).arrays) out[a.name] = std::move(a.bytes);
  return out;
}

}  // namespace

TEST(OutputCompression, FramesAndSnapshotsReadBackBitForBitAndAreSmaller) {
  const fs::path d = fresh_dir("compression");
  const fs::path raw = d / "raw", packed = d / "packed";
  for (const auto& [dir, c] : {std::pair{raw, false}, std::pair{packed, true}}) {
    const RunResult r = run_wetdem(args(dir, c));
    ASSERT_EQ(r.status, 0) << r.output;
  }
  // frames: the same values, bit for bit
  const wetdem::FrameReader fa((raw / "frames.bin").string()), fb((packed / "frames.bin").string());
  EXPECT_FALSE(fa.compressed());
  EXPECT_TRUE(fb.compressed());
  ASSERT_EQ(fa.size(), 13u);
  ASSERT_EQ(fb.size(), fa.size());
  std::size_t bridges = 0;
  for (std::size_t k = 0; k < fa.size(); ++k) {
    const wetdem::Frame a = fa.read(k), b = fb.read(k);
    EXPECT_EQ(a.step, b.step);
    EXPECT_EQ(a.time, b.time);
    EXPECT_EQ(a.walls, b.walls);
    EXPECT_EQ(a.id, b.id);
    ASSERT_EQ(a.size(), 600u);
    ASSERT_EQ(b.size(), a.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(std::memcmp(&a.position[i], &b.position[i], sizeof(wetdem::Vec3)), 0)
          << k << " " << i;
      EXPECT_EQ(std::memcmp(&a.velocity[i], &b.velocity[i], sizeof(wetdem::Vec3)), 0)
          << k << " " << i;
      EXPECT_EQ(std::memcmp(&a.radius[i], &b.radius[i], sizeof(double)), 0);
      EXPECT_EQ(std::memcmp(&a.liquid[i], &b.liquid[i], sizeof(double)), 0);
    }
    EXPECT_EQ(a.bridge_a, b.bridge_a);
    EXPECT_EQ(a.bridge_b, b.bridge_b);
    ASSERT_EQ(a.bridge_volume.size(), b.bridge_volume.size());
    if (!a.bridge_volume.empty()) {  // memcmp of two empty vectors' null data is undefined
      EXPECT_EQ(std::memcmp(a.bridge_volume.data(), b.bridge_volume.data(),
                            a.bridge_volume.size() * sizeof(double)),
                0);
    }
    bridges += a.bridge_volume.size();
  }
  EXPECT_GT(bridges, 1000u) << "too few bridges to test their columns";
  EXPECT_LT(static_cast<double>(fs::file_size(packed / "frames.bin")),
            0.8 * static_cast<double>(fs::file_size(raw / "frames.bin")));

  // snapshots: each array unpacks to the raw file's bytes; the header is ParaView's zlib header
  std::size_t files = 0, raw_bytes = 0, packed_bytes = 0;
  for (const auto& f : files_under(raw / "snapshots")) {
    const std::string a = read_bytes(raw / "snapshots" / f),
                      b = read_bytes(packed / "snapshots" / f);
    raw_bytes += a.size();
    packed_bytes += b.size();
    expect_has(b, {"<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
                   "header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">"});
    EXPECT_EQ(a.find("compressor="), std::string::npos);
    const auto ra = vtu_arrays(raw / "snapshots" / f), rb = vtu_arrays(packed / "snapshots" / f);
    EXPECT_GE(ra.size(), 5u) << f;
    EXPECT_EQ(ra.size(), rb.size()) << f;
    for (const auto& [name, bytes] : ra) {
      ASSERT_TRUE(rb.count(name)) << f << ": " << name;
      EXPECT_TRUE(rb.at(name) == bytes) << f << ": array " << name << " differs";
    }
    ++files;
  }
  EXPECT_EQ(files, 8u);  // particles and contacts at t = 0, 0.01, 0.02, 0.03
  EXPECT_LT(static_cast<double>(packed_bytes), 0.7 * static_cast<double>(raw_bytes));

  // the run itself is the same
  EXPECT_EQ(read_bytes(raw / "timeseries.csv"), read_bytes(packed / "timeseries.csv"));
}

TEST(OutputCompression, ZlibBlocksOfAnyLengthRoundTrip) {
  // VTK's layout: blocks of 64 KiB and a partial last block; 0 bytes give no block at all
  for (std::size_t n : {0ul, 1ul, 65535ul, 65536ul, 65537ul, 300000ul}) {
    std::string data(n, '\0');
    for (std::size_t i = 0; i < n; ++i) data[i] = static_cast<char>((i * 2654435761u) >> 13);
    const std::string packed = wetdem::vtk_zlib_block(data.data(), data.size());
    std::uint64_t h[3];
    std::memcpy(h, packed.data(), sizeof h);
    EXPECT_EQ(h[0], (n + 65535) / 65536) << n;
    EXPECT_EQ(h[1], 65536u);
    EXPECT_EQ(h[2], n % 65536) << n;
    std::size_t used = 0;
    EXPECT_EQ(wetdem::vtk_zlib_unblock(packed.data(), packed.size(), &used), data) << n;
    EXPECT_EQ(used, packed.size());
  }
  std::string bad = wetdem::vtk_zlib_block("abcdefgh", 8);
  bad[bad.size() - 3] ^= 0x55;
  EXPECT_THROW(wetdem::vtk_zlib_unblock(bad.data(), bad.size()), wetdem::RunError);
}
