// frames.bin writer and reader; the layout is in frames.hpp and docs/analysis.md.
#include "wetdem/analysis/frames.hpp"

#include <fmt/format.h>
#include <zstd.h>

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
// Versions 3 and 4 are 1 and 2 with each particle's rupture count (u32) and released liquid
// (f64 whatever the value size: a sum over the run, whose differences are taken) after its values.
constexpr std::uint32_t version_raw = 1;   // frames as records, uncompressed
constexpr std::uint32_t version_zstd = 2;  // each frame's body in columns, zstd-compressed
constexpr std::uint32_t version_raw_ruptures = 3;
constexpr std::uint32_t version_zstd_ruptures = 4;
constexpr std::uint32_t version_of(bool zstd, bool ruptures) {
  return ruptures ? (zstd ? version_zstd_ruptures : version_raw_ruptures)
                  : (zstd ? version_zstd : version_raw);
}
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

std::size_t particle_bytes(int vb, bool ruptures) {
  return 4 + 8 * static_cast<std::size_t>(vb) + (ruptures ? 4 + 8 : 0);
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

std::string file_header(int vb, bool zstd, bool ruptures) {
  std::string b(file_magic, 8);
  put(b, version_of(zstd, ruptures));
  put(b, static_cast<std::uint32_t>(file_header_bytes));
  put(b, static_cast<std::uint32_t>(vb));
  put(b, std::uint32_t{0x01020304u});
  put(b, std::uint64_t{0});
  return b;
}

// Checks the file header; returns the value bytes, whether the frames are compressed and whether
// they hold rupture counts. Throws InputError naming the file.
int read_file_header(std::FILE* f, const std::string& path, bool* zstd, bool* ruptures) {
  char h[file_header_bytes];
  if (std::fseek(f, 0, SEEK_SET) != 0 ||
      std::fread(h, 1, file_header_bytes, f) != file_header_bytes)
    throw InputError(fmt::format("'{}' is too short to be a wetdem frame file", path));
  if (std::memcmp(h, file_magic, 8) != 0)
    throw InputError(fmt::format("'{}' is not a wetdem frame file (no WDMFRAME header)", path));
  const auto ver = get<std::uint32_t>(h + 8);
  if (ver < version_raw || ver > version_zstd_ruptures)
    throw InputError(fmt::format(
        "'{}' is frame format version {}; this wetdem reads versions 1 to 4", path, ver));
  *zstd = ver == version_zstd || ver == version_zstd_ruptures;
  *ruptures = ver >= version_raw_ruptures;
  const auto vb = get<std::uint32_t>(h + 16);
  if ((vb != 4 && vb != 8) || get<std::uint32_t>(h + 20) != 0x01020304u)
    throw InputError(fmt::format("'{}' has a damaged frame file header", path));
  return static_cast<int>(vb);
}

// Indexes the whole frames; stops at the first partial or damaged one and says so in `note`.
void scan(std::FILE* f, std::uint64_t file_size, int vb, bool zstd, bool ruptures,
          std::vector<FrameInfo>& index, std::string& note) {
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
    const std::uint64_t expect = frame_header_bytes + fi.particles * particle_bytes(vb, ruptures) +
                                 fi.bridges * bridge_bytes(vb) + trailer_bytes;
    const bool size_ok = zstd ? fi.bytes >= frame_header_bytes + trailer_bytes : fi.bytes == expect;
    if (std::memcmp(h, frame_tag, 4) != 0 || get<std::uint32_t>(h + 4) != frame_header_bytes ||
        !size_ok) {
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
    bool zstd = false, ruptures = false;
    const int vb = read_file_header(f, path, &zstd, &ruptures);
    scan(f, size_of(path), vb, zstd, ruptures, index, note);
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

// The body of a compressed frame before zstd: every column apart, each split into its byte
// planes (the k-th byte of every value together), the particle ids and the first bridge ids as
// differences to the one before. Floats' sign and exponent bytes then stand side by side and
// compress; the values are kept bit for bit.
void put_planes(std::string& out, const std::vector<std::uint64_t>& words, int bytes) {
  const std::size_t n = words.size(), base = out.size();
  out.resize(base + n * static_cast<std::size_t>(bytes));
  for (int b = 0; b < bytes; ++b)
    for (std::size_t i = 0; i < n; ++i)
      out[base + static_cast<std::size_t>(b) * n + i] =
          static_cast<char>((words[i] >> (8 * b)) & 0xFFu);
}
std::vector<std::uint64_t> get_planes(const char*& p, std::size_t n, int bytes) {
  std::vector<std::uint64_t> w(n, 0);
  for (int b = 0; b < bytes; ++b)
    for (std::size_t i = 0; i < n; ++i)
      w[i] |= static_cast<std::uint64_t>(
                  static_cast<unsigned char>(p[static_cast<std::size_t>(b) * n + i]))
              << (8 * b);
  p += n * static_cast<std::size_t>(bytes);
  return w;
}
std::uint64_t value_bits(double v, int vb) {
  if (vb == 4) return std::bit_cast<std::uint32_t>(static_cast<float>(v));
  return std::bit_cast<std::uint64_t>(v);
}
double value_of(std::uint64_t bits, int vb) {
  if (vb == 4) return static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(bits)));
  return std::bit_cast<double>(bits);
}
std::vector<std::uint64_t> differences(const std::vector<std::uint32_t>& ids) {
  std::vector<std::uint64_t> w(ids.size());
  std::uint32_t prev = 0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    w[i] = static_cast<std::uint32_t>(ids[i] - prev);  // modulo 2^32, undone exactly
    prev = ids[i];
  }
  return w;
}
std::vector<std::uint32_t> sums(const std::vector<std::uint64_t>& w) {
  std::vector<std::uint32_t> ids(w.size());
  std::uint32_t prev = 0;
  for (std::size_t i = 0; i < w.size(); ++i)
    ids[i] = prev = static_cast<std::uint32_t>(prev + w[i]);
  return ids;
}

std::string column_body(const Frame& fr, int vb, bool ruptures) {
  const std::size_t n = fr.size(), m = fr.bridge_volume.size();
  std::string out;
  out.reserve(n * particle_bytes(vb, ruptures) + m * bridge_bytes(vb));
  put_planes(out, differences(fr.id), 4);
  std::vector<std::uint64_t> w(n);
  auto column = [&](auto value) {
    for (std::size_t i = 0; i < n; ++i) w[i] = value_bits(value(i), vb);
    put_planes(out, w, vb);
  };
  column([&](std::size_t i) { return fr.position[i].x; });
  column([&](std::size_t i) { return fr.position[i].y; });
  column([&](std::size_t i) { return fr.position[i].z; });
  column([&](std::size_t i) { return fr.velocity[i].x; });
  column([&](std::size_t i) { return fr.velocity[i].y; });
  column([&](std::size_t i) { return fr.velocity[i].z; });
  column([&](std::size_t i) { return fr.radius[i]; });
  column([&](std::size_t i) { return fr.liquid[i]; });
  if (ruptures) {
    put_planes(out, std::vector<std::uint64_t>(fr.ruptures.begin(), fr.ruptures.end()), 4);
    for (std::size_t i = 0; i < n; ++i) w[i] = std::bit_cast<std::uint64_t>(fr.released_liquid[i]);
    put_planes(out, w, 8);
  }
  put_planes(out, differences(fr.bridge_a), 4);
  put_planes(out, std::vector<std::uint64_t>(fr.bridge_b.begin(), fr.bridge_b.end()), 4);
  std::vector<std::uint64_t> v(m);
  for (std::size_t k = 0; k < m; ++k) v[k] = value_bits(fr.bridge_volume[k], vb);
  put_planes(out, v, vb);
  return out;
}

void read_column_body(const std::string& body, Frame& fr, std::size_t n, std::size_t m, int vb,
                      bool ruptures) {
  const char* p = body.data();
  fr.id = sums(get_planes(p, n, 4));
  fr.position.resize(n);
  fr.velocity.resize(n);
  std::vector<double>* scalars[] = {&fr.radius, &fr.liquid};
  for (int c = 0; c < 8; ++c) {
    const auto w = get_planes(p, n, vb);
    for (std::size_t i = 0; i < n; ++i) {
      const double v = value_of(w[i], vb);
      switch (c) {
        case 0:
          fr.position[i].x = v;
          break;
        case 1:
          fr.position[i].y = v;
          break;
        case 2:
          fr.position[i].z = v;
          break;
        case 3:
          fr.velocity[i].x = v;
          break;
        case 4:
          fr.velocity[i].y = v;
          break;
        case 5:
          fr.velocity[i].z = v;
          break;
        default:
          scalars[c - 6]->resize(n);
          (*scalars[c - 6])[i] = v;
      }
    }
  }
  if (ruptures) {
    const auto r = get_planes(p, n, 4);
    fr.ruptures.assign(r.begin(), r.end());
    const auto v = get_planes(p, n, 8);
    fr.released_liquid.resize(n);
    for (std::size_t i = 0; i < n; ++i) fr.released_liquid[i] = std::bit_cast<double>(v[i]);
  }
  fr.bridge_a = sums(get_planes(p, m, 4));
  const auto b = get_planes(p, m, 4);
  fr.bridge_b.assign(b.begin(), b.end());
  const auto v = get_planes(p, m, vb);
  fr.bridge_volume.resize(m);
  for (std::size_t k = 0; k < m; ++k) fr.bridge_volume[k] = value_of(v[k], vb);
}

}  // namespace

FrameWriter::FrameWriter(const std::string& path, int value_bytes, bool append, bool zstd)
    : path_(path), value_bytes_(value_bytes == 8 ? 8 : 4), zstd_(zstd) {
  if (append && std::filesystem::exists(path)) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    int vb = 0;
    if (f) {
      try {
        // a resumed run goes on in the file's own format (a run begun before compression
        // existed stays uncompressed)
        vb = read_file_header(f, path, &zstd_, &ruptures_);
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
      const std::string h = file_header(value_bytes_, zstd_, ruptures_);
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
  if (ruptures_ && (fr.ruptures.size() != n || fr.released_liquid.size() != n))
    throw RunError(fmt::format(
        "a frame for '{}' has {} rupture counts and {} released volumes for {} particles", path_,
        fr.ruptures.size(), fr.released_liquid.size(), n));
  std::string& b = buffer_;
  b.clear();
  std::string packed;
  if (zstd_) {
    const std::string body = column_body(fr, vb, ruptures_);
    packed.resize(ZSTD_compressBound(body.size()));
    const std::size_t z = ZSTD_compress(packed.data(), packed.size(), body.data(), body.size(), 3);
    if (ZSTD_isError(z))
      throw RunError(
          fmt::format("zstd failed on a frame of '{}': {}", path_, ZSTD_getErrorName(z)));
    packed.resize(z);
  }
  const std::uint64_t total = zstd_ ? frame_header_bytes + packed.size() + trailer_bytes
                                    : frame_header_bytes + n * particle_bytes(vb, ruptures_) +
                                          m * bridge_bytes(vb) + trailer_bytes;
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
  for (std::size_t i = 0; !zstd_ && i < n; ++i) {
    put(b, fr.id[i]);
    for (double v : {fr.position[i].x, fr.position[i].y, fr.position[i].z, fr.velocity[i].x,
                     fr.velocity[i].y, fr.velocity[i].z, fr.radius[i], fr.liquid[i]})
      put_value(b, v, vb);
    if (ruptures_) {
      put(b, fr.ruptures[i]);
      put(b, fr.released_liquid[i]);
    }
  }
  for (std::size_t k = 0; !zstd_ && k < m; ++k) {
    put(b, fr.bridge_a[k]);
    put(b, fr.bridge_b[k]);
    put_value(b, fr.bridge_volume[k], vb);
  }
  b += packed;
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
    value_bytes_ = read_file_header(file_, path, &zstd_, &ruptures_);
    scan(file_, size_of(path), value_bytes_, zstd_, ruptures_, index_, note_);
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
  if (ruptures_) {
    fr.ruptures.resize(n);
    fr.released_liquid.resize(n);
  }
  if (zstd_) {
    const std::size_t raw = n * particle_bytes(vb, ruptures_) + m * bridge_bytes(vb);
    const char* packed = buf.data() + frame_header_bytes;
    const std::size_t packed_bytes = fi.bytes - frame_header_bytes - trailer_bytes;
    // the zstd frame states its content size: a damaged count cannot make the body huge
    if (ZSTD_getFrameContentSize(packed, packed_bytes) != raw)
      throw InputError(
          fmt::format("frame {} of '{}' is damaged (its compressed data do not hold "
                      "{} particles and {} bridges)",
                      k, path_, n, m));
    std::string body(raw, '\0');
    const std::size_t z = ZSTD_decompress(body.data(), raw, packed, packed_bytes);
    if (ZSTD_isError(z) || z != raw)
      throw InputError(
          fmt::format("frame {} of '{}' is damaged (its compressed data do not "
                      "unpack to {} particles and {} bridges)",
                      k, path_, n, m));
    read_column_body(body, fr, n, m, vb, ruptures_);
    return fr;
  }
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
    if (ruptures_) {
      fr.ruptures[i] = get<std::uint32_t>(p);
      fr.released_liquid[i] = get<double>(p + 4);
      p += 12;
    }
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
