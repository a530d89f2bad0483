// frames.bin writer and reader; the layout is in frames.hpp and docs/analysis.md.
#include "wetdem/analysis/frames.hpp"

#include <fmt/format.h>

#include <bit>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "wetdem/core/error.hpp"

namespace wetdem {

static_assert(std::endian::native == std::endian::little,
              "frames.bin is little endian; this writer assumes a little-endian machine");

namespace {

constexpr char file_magic[8] = {'W', 'D', 'M', 'F', 'R', 'A', 'M', 'E'};
constexpr char frame_tag[4] = {'F', 'R', 'A', 'M'};
constexpr char end_tag[4] = {'E', 'N', 'D', 'F'};
constexpr std::uint32_t version = 1;
constexpr std::size_t file_header_bytes = 32;
constexpr std::size_t frame_header_bytes = 64;
constexpr std::size_t trailer_bytes = 8;

template <class T>
void put(std::string& b, T v) {
  b.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
T get(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

std::size_t particle_bytes(int vb) {
  return 4 + 8 * static_cast<std::size_t>(vb);
}
std::size_t bridge_bytes(int vb) {
  return 8 + static_cast<std::size_t>(vb);
}

void put_value(std::string& b, double v, int vb) {
  if (vb == 4)
    put(b, static_cast<float>(v));
  else
    put(b, v);
}
double get_value(const char*& p, int vb) {
  double v;
  if (vb == 4)
    v = static_cast<double>(get<float>(p));
  else
    v = get<double>(p);
  p += vb;
  return v;
}

std::string file_header(int vb) {
  std::string b(file_magic, 8);
  put(b, version);
  put(b, static_cast<std::uint32_t>(file_header_bytes));
  put(b, static_cast<std::uint32_t>(vb));
  put(b, std::uint32_t{0x01020304u});
  put(b, std::uint64_t{0});
  return b;
}

// Checks the file header; returns the value bytes. Throws InputError naming the file.
int read_file_header(std::FILE* f, const std::string& path) {
  char h[file_header_bytes];
  if (std::fseek(f, 0, SEEK_SET) != 0 ||
      std::fread(h, 1, file_header_bytes, f) != file_header_bytes)
    throw InputError(fmt::format("'{}' is too short to be a wetdem frame file", path));
  if (std::memcmp(h, file_magic, 8) != 0)
    throw InputError(fmt::format("'{}' is not a wetdem frame file (no WDMFRAME header)", path));
  const auto ver = get<std::uint32_t>(h + 8);
  if (ver != version)
    throw InputError(fmt::format("'{}' is frame format version {}; this wetdem reads version {}",
                                 path, ver, version));
  const auto vb = get<std::uint32_t>(h + 16);
  if ((vb != 4 && vb != 8) || get<std::uint32_t>(h + 20) != 0x01020304u)
    throw InputError(fmt::format("'{}' has a damaged frame file header", path));
  return static_cast<int>(vb);
}

// Indexes the whole frames; stops at the first partial or damaged one and says so in `note`.
void scan(std::FILE* f, std::uint64_t file_size, int vb, std::vector<FrameInfo>& index,
          std::string& note) {
  index.clear();
  note.clear();
  std::uint64_t off = file_header_bytes;
  char h[frame_header_bytes];
  while (off < file_size) {
    const std::uint64_t left = file_size - off;
    if (left < frame_header_bytes + trailer_bytes ||
        std::fseek(f, static_cast<long>(off), SEEK_SET) != 0 ||
        std::fread(h, 1, frame_header_bytes, f) != frame_header_bytes) {
      note =
          fmt::format("the last {} bytes (a frame being written, or cut off) were left out", left);
      return;
    }
    FrameInfo fi;
    fi.offset = off;
    fi.bytes = get<std::uint64_t>(h + 8);
    fi.step = get<std::uint64_t>(h + 16);
    fi.time = get<double>(h + 24);
    fi.drum_angular_velocity = get<double>(h + 32);
    fi.drum_angle = get<double>(h + 40);
    fi.particles = get<std::uint32_t>(h + 48);
    fi.bridges = get<std::uint32_t>(h + 52);
    const std::uint64_t expect = frame_header_bytes + fi.particles * particle_bytes(vb) +
                                 fi.bridges * bridge_bytes(vb) + trailer_bytes;
    if (std::memcmp(h, frame_tag, 4) != 0 || get<std::uint32_t>(h + 4) != frame_header_bytes ||
        fi.bytes != expect) {
      note =
          fmt::format("frame {} at byte {} is damaged; it and the {} bytes after it were left out",
                      index.size(), off, left);
      return;
    }
    if (fi.bytes > left) {
      note =
          fmt::format("the last frame (t = {} s) is incomplete ({} of {} bytes) and was left out",
                      fi.time, left, fi.bytes);
      return;
    }
    char t[trailer_bytes];
    if (std::fseek(f, static_cast<long>(off + fi.bytes - trailer_bytes), SEEK_SET) != 0 ||
        std::fread(t, 1, trailer_bytes, f) != trailer_bytes || std::memcmp(t, end_tag, 4) != 0 ||
        get<std::uint32_t>(t + 4) != fi.particles) {
      note = fmt::format("frame {} (t = {} s) has no valid end mark; it and the rest were left out",
                         index.size(), fi.time);
      return;
    }
    index.push_back(fi);
    off += fi.bytes;
  }
}

std::uint64_t size_of(const std::string& path) {
  std::error_code ec;
  const auto s = std::filesystem::file_size(path, ec);
  return ec ? 0 : s;
}

std::size_t cut(const std::string& path, std::size_t keep_frames, std::uint64_t keep_step,
                bool by_step) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw RunError(fmt::format("cannot open '{}': {}", path, std::strerror(errno)));
  std::vector<FrameInfo> index;
  std::string note;
  try {
    const int vb = read_file_header(f, path);
    scan(f, size_of(path), vb, index, note);
  } catch (const InputError& e) {
    std::fclose(f);
    throw RunError(e.what());
  }
  std::fclose(f);
  std::size_t keep = 0;
  if (by_step) {
    while (keep < index.size() && index[keep].step <= keep_step) ++keep;
  } else {
    keep = std::min(keep_frames, index.size());
  }
  const std::uint64_t end =
      keep == 0 ? file_header_bytes : index[keep - 1].offset + index[keep - 1].bytes;
  std::error_code ec;
  std::filesystem::resize_file(path, end, ec);
  if (ec) throw RunError(fmt::format("cannot truncate '{}': {}", path, ec.message()));
  return keep;
}

}  // namespace

FrameWriter::FrameWriter(const std::string& path, int value_bytes, bool append)
    : path_(path), value_bytes_(value_bytes == 8 ? 8 : 4) {
  if (append && std::filesystem::exists(path)) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    int vb = 0;
    if (f) {
      try {
        vb = read_file_header(f, path);
      } catch (const InputError& e) {
        std::fclose(f);
        throw RunError(fmt::format("cannot append to '{}': {}", path, e.what()));
      }
      std::fclose(f);
    }
    if (vb != value_bytes_)
      throw RunError(
          fmt::format("cannot append to '{}': it holds {}-byte values, the case asks "
                      "for {}-byte values (analysis.frame_precision)",
                      path, vb, value_bytes_));
    cut(path, static_cast<std::size_t>(-1), 0, false);  // drop a partial last frame
    file_ = std::fopen(path.c_str(), "ab");
  } else {
    file_ = std::fopen(path.c_str(), "wb");
    if (file_) {
      const std::string h = file_header(value_bytes_);
      if (std::fwrite(h.data(), 1, h.size(), file_) != h.size() || std::fflush(file_) != 0) {
        std::fclose(file_);
        file_ = nullptr;
        throw RunError(fmt::format("writing '{}' failed (disk full?)", path));
      }
    }
  }
  if (!file_) throw RunError(fmt::format("cannot write '{}': {}", path, std::strerror(errno)));
}

FrameWriter::~FrameWriter() {
  if (file_) std::fclose(file_);
}

void FrameWriter::write(const Frame& fr) {
  const int vb = value_bytes_;
  const std::size_t n = fr.size(), m = fr.bridge_volume.size();
  std::string& b = buffer_;
  b.clear();
  const std::uint64_t total =
      frame_header_bytes + n * particle_bytes(vb) + m * bridge_bytes(vb) + trailer_bytes;
  b.reserve(total);
  b.append(frame_tag, 4);
  put(b, static_cast<std::uint32_t>(frame_header_bytes));
  put(b, total);
  put(b, fr.step);
  put(b, fr.time);
  put(b, fr.drum_angular_velocity);
  put(b, fr.drum_angle);
  put(b, static_cast<std::uint32_t>(n));
  put(b, static_cast<std::uint32_t>(m));
  put(b, fr.walls);
  put(b, std::uint32_t{0});
  for (std::size_t i = 0; i < n; ++i) {
    put(b, fr.id[i]);
    for (double v : {fr.position[i].x, fr.position[i].y, fr.position[i].z, fr.velocity[i].x,
                     fr.velocity[i].y, fr.velocity[i].z, fr.radius[i], fr.liquid[i]})
      put_value(b, v, vb);
  }
  for (std::size_t k = 0; k < m; ++k) {
    put(b, fr.bridge_a[k]);
    put(b, fr.bridge_b[k]);
    put_value(b, fr.bridge_volume[k], vb);
  }
  b.append(end_tag, 4);
  put(b, static_cast<std::uint32_t>(n));
  if (std::fwrite(b.data(), 1, b.size(), file_) != b.size() || std::fflush(file_) != 0)
    throw RunError(fmt::format("writing '{}' failed (disk full?)", path_));
}

FrameReader::FrameReader(const std::string& path) : path_(path) {
  if (!std::filesystem::exists(path))
    throw InputError(fmt::format(
        "'{}' is missing: the run saved no analysis frames (it was made before frames existed, "
        "with analysis.save_frames = false, or it has not written its first output yet)",
        path));
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw InputError(fmt::format("cannot read '{}': {}", path, std::strerror(errno)));
  try {
    value_bytes_ = read_file_header(file_, path);
    scan(file_, size_of(path), value_bytes_, index_, note_);
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
  if (index_.empty()) {
    std::fclose(file_);
    file_ = nullptr;
    throw InputError(
        fmt::format("'{}' holds no whole frame yet{}{}", path, note_.empty() ? "" : ": ", note_));
  }
}

FrameReader::~FrameReader() {
  if (file_) std::fclose(file_);
}

Frame FrameReader::read(std::size_t k) const {
  const FrameInfo& fi = index_.at(k);
  std::string buf(fi.bytes, '\0');
  if (std::fseek(file_, static_cast<long>(fi.offset), SEEK_SET) != 0 ||
      std::fread(buf.data(), 1, buf.size(), file_) != buf.size())
    throw InputError(fmt::format("reading frame {} of '{}' failed", k, path_));
  Frame fr;
  fr.step = fi.step;
  fr.time = fi.time;
  fr.drum_angular_velocity = fi.drum_angular_velocity;
  fr.drum_angle = fi.drum_angle;
  fr.walls = get<std::uint32_t>(buf.data() + 56);
  const std::size_t n = fi.particles, m = fi.bridges;
  const int vb = value_bytes_;
  fr.id.resize(n);
  fr.position.resize(n);
  fr.velocity.resize(n);
  fr.radius.resize(n);
  fr.liquid.resize(n);
  const char* p = buf.data() + frame_header_bytes;
  for (std::size_t i = 0; i < n; ++i) {
    fr.id[i] = get<std::uint32_t>(p);
    p += 4;
    fr.position[i].x = get_value(p, vb);
    fr.position[i].y = get_value(p, vb);
    fr.position[i].z = get_value(p, vb);
    fr.velocity[i].x = get_value(p, vb);
    fr.velocity[i].y = get_value(p, vb);
    fr.velocity[i].z = get_value(p, vb);
    fr.radius[i] = get_value(p, vb);
    fr.liquid[i] = get_value(p, vb);
  }
  fr.bridge_a.resize(m);
  fr.bridge_b.resize(m);
  fr.bridge_volume.resize(m);
  for (std::size_t k2 = 0; k2 < m; ++k2) {
    fr.bridge_a[k2] = get<std::uint32_t>(p);
    fr.bridge_b[k2] = get<std::uint32_t>(p + 4);
    p += 8;
    fr.bridge_volume[k2] = get_value(p, vb);
  }
  return fr;
}

std::size_t truncate_frames(const std::string& path, std::size_t frames) {
  return cut(path, frames, 0, false);
}
std::size_t truncate_frames_after_step(const std::string& path, std::uint64_t step) {
  return cut(path, 0, step, true);
}

}  // namespace wetdem
