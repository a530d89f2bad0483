// What compressing a run's outputs costs and saves, measured on a real run directory written
// uncompressed (a run with analysis.frame_compression = "none" and output.vtu_compression =
// "none", or any run made before compression existed):
//
//   wetdem_bench_outputs RUN_DIR [--frames N]
//
// Re-encodes the last N frames of RUN_DIR/frames.bin (any version) in frame versions 4 and 5,
// checks that version 5 reads back bit for bit, and compresses every appended array of every
// uncompressed VTU snapshot with the zlib block writer; prints the bytes before and after and the
// CPU time per frame and per snapshot (the time the run would spend on it; the run's own time per
// frame and snapshot is in docs/performance.md).
#include <fmt/format.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "wetdem/analysis/frames.hpp"
#include "wetdem/io/vtu.hpp"

namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: wetdem_bench_outputs RUN_DIR [--frames N]\n");
    return 2;
  }
  const fs::path dir = argv[1];
  std::size_t max_frames = 200;
  for (int i = 2; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--frames") max_frames = std::stoul(argv[i + 1]);
  try {
    // frames: version 4 (each frame alone) and version 5 (against the frames before), the same
    // frames; version 5 read back and compared bit for bit
    const wetdem::FrameReader in((dir / "frames.bin").string());
    const std::size_t n = std::min(max_frames, in.size());
    const std::size_t skip = in.size() - n;  // the last frames: the flowing drum
    std::uint64_t raw = 0;
    for (std::size_t k = skip; k < in.size(); ++k) {
      const auto& fi = in.index()[k];
      raw += 72 + fi.particles * (4 + 8 * static_cast<std::uint64_t>(in.value_bytes()) + 12) +
             fi.bridges * (8 + static_cast<std::uint64_t>(in.value_bytes()));
    }
    std::vector<wetdem::Frame> frames;
    for (std::size_t k = skip; k < in.size(); ++k) {
      frames.push_back(in.read(k));
      wetdem::sort_bridges(frames.back());
      if (frames.back().ruptures.empty()) {  // frames of versions 1 and 2: counts of zero
        frames.back().ruptures.assign(frames.back().size(), 0);
        frames.back().released_liquid.assign(frames.back().size(), 0.0);
      }
    }
    const fs::path out = fs::temp_directory_path() / "wetdem_bench_outputs_frames.bin";
    for (const int key_interval : {0, wetdem::default_frame_key_interval}) {
      double seconds = 0.0;
      {
        wetdem::FrameWriter w(out.string(), in.value_bytes(), false, true, key_interval);
        for (const auto& f : frames) {
          const double t0 = seconds_now();
          w.write(f);
          seconds += seconds_now() - t0;
        }
      }
      const double packed = static_cast<double>(fs::file_size(out)) - 32.0;
      const wetdem::FrameReader back(out.string());
      std::size_t differ = 0;
      const double t0 = seconds_now();
      for (std::size_t k = 0; k < back.size(); ++k) {
        const wetdem::Frame a = back.read(k), &b = frames[k];
        const auto same = [](const auto& x, const auto& y) {
          return x.size() == y.size() &&
                 (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof x[0]) == 0);
        };
        if (!same(a.id, b.id) || !same(a.position, b.position) || !same(a.velocity, b.velocity) ||
            !same(a.radius, b.radius) || !same(a.liquid, b.liquid) ||
            !same(a.ruptures, b.ruptures) || !same(a.released_liquid, b.released_liquid) ||
            !same(a.bridge_a, b.bridge_a) || !same(a.bridge_b, b.bridge_b) ||
            !same(a.bridge_volume, b.bridge_volume))
          ++differ;
      }
      const double read_seconds = seconds_now() - t0;
      std::printf(
          "frames, version %d: %zu of %zu (the last), %.1f kB raw per frame, %.1f kB compressed "
          "(ratio %.3f), %.2f ms per frame to compress and write, %.2f ms to read in order; "
          "%zu frames read back differ\n",
          key_interval > 0 ? 5 : 4, n, in.size(),
          static_cast<double>(raw) / static_cast<double>(n) / 1e3,
          packed / static_cast<double>(n) / 1e3, packed / static_cast<double>(raw),
          1e3 * seconds / static_cast<double>(n), 1e3 * read_seconds / static_cast<double>(n),
          differ);
      fs::remove(out);
      if (differ) return 1;
    }

    // snapshots
    std::size_t files = 0;
    double vtu_raw = 0.0, vtu_packed = 0.0, vtu_seconds = 0.0;
    for (const auto& e : fs::directory_iterator(dir / "snapshots")) {
      if (e.path().extension() != ".vtu") continue;
      const std::string file = slurp(e.path());
      if (file.find("compressor=") != std::string::npos) continue;
      const std::string tag = "<AppendedData encoding=\"raw\">\n_";
      const auto start = file.find(tag);
      if (start == std::string::npos) continue;
      const std::size_t base = start + tag.size();
      const std::string head = file.substr(0, start);
      double packed_file = static_cast<double>(start + tag.size() + 30);
      const double t0 = seconds_now();
      const std::string key = "format=\"appended\" offset=\"";
      for (std::size_t at = head.find(key); at != std::string::npos; at = head.find(key, at + 1)) {
        const std::size_t off = base + std::stoull(head.substr(at + key.size()));
        std::uint64_t bytes = 0;
        std::memcpy(&bytes, file.data() + off, 8);
        packed_file +=
            static_cast<double>(wetdem::vtk_zlib_block(file.data() + off + 8, bytes).size());
      }
      vtu_seconds += seconds_now() - t0;
      vtu_raw += static_cast<double>(file.size());
      vtu_packed += packed_file;
      ++files;
    }
    if (files > 0)
      std::printf(
          "snapshots: %zu files, %.1f kB raw per file, %.1f kB compressed (ratio %.3f), "
          "%.2f ms per file to compress\n",
          files, vtu_raw / static_cast<double>(files) / 1e3,
          vtu_packed / static_cast<double>(files) / 1e3, vtu_packed / vtu_raw,
          1e3 * vtu_seconds / static_cast<double>(files));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wetdem_bench_outputs: %s\n", e.what());
    return 1;
  }
  return 0;
}
