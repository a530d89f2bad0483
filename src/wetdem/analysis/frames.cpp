// frames.bin writer and reader; the layout is in frames.hpp and docs/analysis.md.
#include "wetdem/analysis/frames.hpp"

#include <fmt/format.h>
#include <zstd.h>

#include <algorithm>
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
// version 4's columns, most frames coded against the frames before (frames.hpp)
constexpr std::uint32_t version_predicted = 5;
constexpr std::uint32_t version_of(bool zstd, bool ruptures, bool predicted) {
  if (predicted) return version_predicted;
  return ruptures ? (zstd ? version_zstd_ruptures : version_raw_ruptures)
                  : (zstd ? version_zstd : version_raw);
}
constexpr std::size_t no_match = static_cast<std::size_t>(-1);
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

std::string file_header(int vb, bool zstd, bool ruptures, bool predicted) {
  std::string b(file_magic, 8);
  put(b, version_of(zstd, ruptures, predicted));
  put(b, static_cast<std::uint32_t>(file_header_bytes));
  put(b, static_cast<std::uint32_t>(vb));
  put(b, std::uint32_t{0x01020304u});
  put(b, std::uint64_t{0});
  return b;
}

// Checks the file header; returns the value bytes, whether the frames are compressed, whether
// they hold rupture counts and whether they are coded against the frames before, and the version.
// Throws InputError naming the file.
int read_file_header(std::FILE* f, const std::string& path, bool* zstd, bool* ruptures,
                     bool* predicted, int* version = nullptr) {
  char h[file_header_bytes];
  if (std::fseek(f, 0, SEEK_SET) != 0 ||
      std::fread(h, 1, file_header_bytes, f) != file_header_bytes)
    throw InputError(fmt::format("'{}' is too short to be a wetdem frame file", path));
  if (std::memcmp(h, file_magic, 8) != 0)
    throw InputError(fmt::format("'{}' is not a wetdem frame file (no WDMFRAME header)", path));
  const auto ver = get<std::uint32_t>(h + 8);
  if (ver < version_raw || ver > version_predicted)
    throw InputError(fmt::format(
        "'{}' is frame format version {}; this wetdem reads versions 1 to 5", path, ver));
  *zstd = ver == version_zstd || ver >= version_zstd_ruptures;
  *ruptures = ver >= version_raw_ruptures;
  *predicted = ver == version_predicted;
  if (version) *version = static_cast<int>(ver);
  const auto vb = get<std::uint32_t>(h + 16);
  if ((vb != 4 && vb != 8) || get<std::uint32_t>(h + 20) != 0x01020304u)
    throw InputError(fmt::format("'{}' has a damaged frame file header", path));
  return static_cast<int>(vb);
}

// Indexes the whole frames; stops at the first partial or damaged one and says so in `note`.
void scan(std::FILE* f, std::uint64_t file_size, int vb, bool zstd, bool ruptures, bool predicted,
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
    const auto reference = get<std::uint32_t>(h + 60);
    fi.predicted = reference == 1;
    const std::uint64_t expect = frame_header_bytes + fi.particles * particle_bytes(vb, ruptures) +
                                 fi.bridges * bridge_bytes(vb) + trailer_bytes;
    const bool size_ok = zstd ? fi.bytes >= frame_header_bytes + trailer_bytes : fi.bytes == expect;
    // a frame coded against the one before needs one before it (and only version 5 has them)
    const bool reference_ok = reference == 0 || (predicted && reference == 1 && !index.empty());
    if (std::memcmp(h, frame_tag, 4) != 0 || get<std::uint32_t>(h + 4) != frame_header_bytes ||
        !size_ok || !reference_ok) {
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
    bool zstd = false, ruptures = false, predicted = false;
    const int vb = read_file_header(f, path, &zstd, &ruptures, &predicted);
    scan(f, size_of(path), vb, zstd, ruptures, predicted, index, note);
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

// The eight value columns of a frame, c = 0-7: x, y, z, vx, vy, vz, radius, liquid.
double& column_ref(Frame& f, int c, std::size_t i) {
  switch (c) {
    case 0:
      return f.position[i].x;
    case 1:
      return f.position[i].y;
    case 2:
      return f.position[i].z;
    case 3:
      return f.velocity[i].x;
    case 4:
      return f.velocity[i].y;
    case 5:
      return f.velocity[i].z;
    case 6:
      return f.radius[i];
    default:
      return f.liquid[i];
  }
}
double column_value(const Frame& f, int c, std::size_t i) {
  return column_ref(const_cast<Frame&>(f), c, i);  // (read only)
}
void set_column_value(Frame& f, int c, std::size_t i, double v) {
  column_ref(f, c, i) = v;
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
  for (int c = 0; c < 8; ++c) column([&](std::size_t i) { return column_value(fr, c, i); });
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
  fr.radius.resize(n);
  fr.liquid.resize(n);
  for (int c = 0; c < 8; ++c) {
    const auto w = get_planes(p, n, vb);
    for (std::size_t i = 0; i < n; ++i) set_column_value(fr, c, i, value_of(w[i], vb));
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

// Version 5: a frame coded against the frames before it. Each value's bits (as the frame holds
// them, vb bytes) minus a prediction of them, modulo 2^(8 vb), zig-zag coded so that small
// differences of either sign have zero high bytes; then byte planes, as in version 4.
std::uint64_t word_mask(int bytes) {
  return bytes == 8 ? ~std::uint64_t{0} : (std::uint64_t{1} << (8 * bytes)) - 1;
}
std::uint64_t residual(std::uint64_t bits, std::uint64_t prediction, int bytes) {
  const std::uint64_t mask = word_mask(bytes), d = (bits - prediction) & mask;
  const bool negative = (d >> (8 * bytes - 1)) & 1u;
  return ((d << 1) & mask) ^ (negative ? mask : 0);
}
std::uint64_t unresidual(std::uint64_t z, std::uint64_t prediction, int bytes) {
  const std::uint64_t mask = word_mask(bytes), d = (z >> 1) ^ ((z & 1u) ? mask : 0);
  return (prediction + d) & mask;
}

// For each id of `ids`, the index of the same id in `before` (both increasing), or no_match.
std::vector<std::size_t> match_ids(const std::vector<std::uint32_t>& ids,
                                   const std::vector<std::uint32_t>& before) {
  std::vector<std::size_t> m(ids.size(), no_match);
  std::size_t j = 0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    while (j < before.size() && before[j] < ids[i]) ++j;
    if (j < before.size() && before[j] == ids[i]) m[i] = j;
  }
  return m;
}

std::uint64_t bridge_key(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

// The particle columns' predictions, one per value column (x, y, z, vx, vy, vz, radius, liquid):
// the same particle's bits one frame before; positions extrapolated linearly from the two frames
// before when `before_previous` is given and holds the particle.
struct ParticlePrediction {
  std::vector<std::size_t> previous, before_previous;  // matches, or no_match
};
ParticlePrediction particle_prediction(const std::vector<std::uint32_t>& ids, const Frame& previous,
                                       const Frame* before_previous) {
  ParticlePrediction p;
  p.previous = match_ids(ids, previous.id);
  if (before_previous) p.before_previous = match_ids(ids, before_previous->id);
  return p;
}
std::uint64_t predict(const ParticlePrediction& p, const Frame& previous,
                      const Frame* before_previous, int c, std::size_t i, int vb) {
  const std::size_t j = p.previous[i];
  if (j == no_match) return 0;
  const std::uint64_t b1 = value_bits(column_value(previous, c, j), vb);
  if (c >= 3 || !before_previous || p.before_previous[i] == no_match) return b1;
  const std::uint64_t b2 = value_bits(column_value(*before_previous, c, p.before_previous[i]), vb);
  return (2 * b1 - b2) & word_mask(vb);
}

// The bridges against the frame before: for each of its bridges whether it is still there (a bit
// mask), and the bridges not there before (both lists in order of (a, b)).
struct BridgeMatch {
  std::vector<std::size_t> previous;  // per bridge, its index one frame before, or no_match
  std::vector<unsigned char> kept;    // per bridge of the frame before, 1 if still present
};
BridgeMatch match_bridges(const Frame& fr, const Frame& previous) {
  BridgeMatch m;
  const std::size_t n = fr.bridge_a.size(), np = previous.bridge_a.size();
  m.previous.assign(n, no_match);
  m.kept.assign(np, 0);
  std::size_t j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t key = bridge_key(fr.bridge_a[k], fr.bridge_b[k]);
    while (j < np && bridge_key(previous.bridge_a[j], previous.bridge_b[j]) < key) ++j;
    if (j < np && bridge_key(previous.bridge_a[j], previous.bridge_b[j]) == key) {
      m.previous[k] = j;
      m.kept[j] = 1;
      ++j;
    }
  }
  return m;
}

// Body of a version-5 frame coded against `previous` (and `before_previous` for the positions),
// before zstd: u32 new bridges, id differences, the eight value columns, ruptures, released
// liquid, the kept mask of the previous frame's bridges (bit k % 8 of byte k / 8), the new
// bridges' a differences and b, every bridge's volume.
std::string predicted_body(const Frame& fr, const Frame& previous, const Frame* before_previous,
                           int vb) {
  const std::size_t n = fr.size(), m = fr.bridge_volume.size();
  const ParticlePrediction pp = particle_prediction(fr.id, previous, before_previous);
  const BridgeMatch bm = match_bridges(fr, previous);
  std::vector<std::uint32_t> new_a, new_b;
  for (std::size_t k = 0; k < m; ++k)
    if (bm.previous[k] == no_match) {
      new_a.push_back(fr.bridge_a[k]);
      new_b.push_back(fr.bridge_b[k]);
    }
  std::string out;
  out.reserve(4 + n * particle_bytes(vb, true) + m * bridge_bytes(vb));
  put(out, static_cast<std::uint32_t>(new_a.size()));
  put_planes(out, differences(fr.id), 4);
  std::vector<std::uint64_t> w(n);
  for (int c = 0; c < 8; ++c) {
    for (std::size_t i = 0; i < n; ++i)
      w[i] = residual(value_bits(column_value(fr, c, i), vb),
                      predict(pp, previous, before_previous, c, i, vb), vb);
    put_planes(out, w, vb);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = pp.previous[i];
    w[i] = residual(fr.ruptures[i], j == no_match ? 0 : previous.ruptures[j], 4);
  }
  put_planes(out, w, 4);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = pp.previous[i];
    w[i] =
        residual(std::bit_cast<std::uint64_t>(fr.released_liquid[i]),
                 j == no_match ? 0 : std::bit_cast<std::uint64_t>(previous.released_liquid[j]), 8);
  }
  put_planes(out, w, 8);
  std::string mask((bm.kept.size() + 7) / 8, '\0');
  for (std::size_t k = 0; k < bm.kept.size(); ++k)
    if (bm.kept[k]) mask[k / 8] = static_cast<char>(mask[k / 8] | (1 << (k % 8)));
  out += mask;
  put_planes(out, differences(new_a), 4);
  put_planes(out, std::vector<std::uint64_t>(new_b.begin(), new_b.end()), 4);
  std::vector<std::uint64_t> v(m);
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t j = bm.previous[k];
    v[k] = residual(value_bits(fr.bridge_volume[k], vb),
                    j == no_match ? 0 : value_bits(previous.bridge_volume[j], vb), vb);
  }
  put_planes(out, v, vb);
  return out;
}

// The largest body a version-5 frame of n particles and m bridges after one of m_before bridges
// can have (all its bridges new), and its exact size once the new bridges are known.
std::size_t predicted_body_bytes(std::size_t n, std::size_t m, std::size_t m_before,
                                 std::size_t m_new, int vb) {
  return 4 + n * particle_bytes(vb, true) + (m_before + 7) / 8 + m_new * 8 +
         m * static_cast<std::size_t>(vb);
}

// Decodes predicted_body; returns false when the body does not fit the frame's counts.
bool read_predicted_body(const std::string& body, Frame& fr, std::size_t n, std::size_t m, int vb,
                         const Frame& previous, const Frame* before_previous) {
  if (body.size() < 4) return false;
  const std::size_t m_new = get<std::uint32_t>(body.data());
  const std::size_t m_before = previous.bridge_volume.size();
  if (m_new > m || body.size() != predicted_body_bytes(n, m, m_before, m_new, vb)) return false;
  const char* p = body.data() + 4;
  fr.id = sums(get_planes(p, n, 4));
  for (std::size_t i = 1; i < n; ++i)
    if (fr.id[i] <= fr.id[i - 1]) return false;
  fr.position.resize(n);
  fr.velocity.resize(n);
  fr.radius.resize(n);
  fr.liquid.resize(n);
  const ParticlePrediction pp = particle_prediction(fr.id, previous, before_previous);
  for (int c = 0; c < 8; ++c) {
    const auto w = get_planes(p, n, vb);
    for (std::size_t i = 0; i < n; ++i)
      set_column_value(
          fr, c, i,
          value_of(unresidual(w[i], predict(pp, previous, before_previous, c, i, vb), vb), vb));
  }
  const auto r = get_planes(p, n, 4);
  fr.ruptures.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = pp.previous[i];
    fr.ruptures[i] =
        static_cast<std::uint32_t>(unresidual(r[i], j == no_match ? 0 : previous.ruptures[j], 4));
  }
  const auto rl = get_planes(p, n, 8);
  fr.released_liquid.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = pp.previous[i];
    fr.released_liquid[i] = std::bit_cast<double>(unresidual(
        rl[i], j == no_match ? 0 : std::bit_cast<std::uint64_t>(previous.released_liquid[j]), 8));
  }
  std::vector<std::size_t> kept;  // the previous frame's bridges still present, in order
  for (std::size_t k = 0; k < m_before; ++k)
    if ((static_cast<unsigned char>(p[k / 8]) >> (k % 8)) & 1u) kept.push_back(k);
  p += (m_before + 7) / 8;
  if (kept.size() + m_new != m) return false;
  const std::vector<std::uint32_t> new_a = sums(get_planes(p, m_new, 4));
  const auto new_b = get_planes(p, m_new, 4);
  // merge the kept and the new bridges by (a, b); on equal keys the kept one first, as written
  fr.bridge_a.resize(m);
  fr.bridge_b.resize(m);
  std::vector<std::size_t> from(m, no_match);
  std::size_t ik = 0, in = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const bool take_kept =
        ik < kept.size() &&
        (in == m_new || bridge_key(previous.bridge_a[kept[ik]], previous.bridge_b[kept[ik]]) <=
                            bridge_key(new_a[in], static_cast<std::uint32_t>(new_b[in])));
    if (take_kept) {
      from[k] = kept[ik];
      fr.bridge_a[k] = previous.bridge_a[kept[ik]];
      fr.bridge_b[k] = previous.bridge_b[kept[ik]];
      ++ik;
    } else {
      fr.bridge_a[k] = new_a[in];
      fr.bridge_b[k] = static_cast<std::uint32_t>(new_b[in]);
      ++in;
    }
  }
  const auto v = get_planes(p, m, vb);
  fr.bridge_volume.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t j = from[k];
    fr.bridge_volume[k] = value_of(
        unresidual(v[k], j == no_match ? 0 : value_bits(previous.bridge_volume[j], vb), vb), vb);
  }
  return true;
}

// The frame two before is read for its ids and positions only (the linear prediction): the rest
// goes, so that the writer holds about one and a half frames.
void keep_positions_only(Frame& f) {
  f.velocity = {};
  f.radius = {};
  f.liquid = {};
  f.ruptures = {};
  f.released_liquid = {};
  f.bridge_a = {};
  f.bridge_b = {};
  f.bridge_volume = {};
}

bool bridges_sorted(const Frame& f) {
  for (std::size_t k = 1; k < f.bridge_a.size(); ++k)
    if (bridge_key(f.bridge_a[k], f.bridge_b[k]) < bridge_key(f.bridge_a[k - 1], f.bridge_b[k - 1]))
      return false;
  return true;
}

}  // namespace

void sort_bridges(Frame& f) {
  if (bridges_sorted(f)) return;
  std::vector<std::size_t> order(f.bridge_a.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return bridge_key(f.bridge_a[x], f.bridge_b[x]) < bridge_key(f.bridge_a[y], f.bridge_b[y]);
  });
  std::vector<std::uint32_t> a(order.size()), b(order.size());
  std::vector<double> v(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    a[k] = f.bridge_a[order[k]];
    b[k] = f.bridge_b[order[k]];
    v[k] = f.bridge_volume[order[k]];
  }
  f.bridge_a = std::move(a);
  f.bridge_b = std::move(b);
  f.bridge_volume = std::move(v);
}

FrameWriter::FrameWriter(const std::string& path, int value_bytes, bool append, bool zstd,
                         int key_interval)
    : path_(path),
      value_bytes_(value_bytes == 8 ? 8 : 4),
      zstd_(zstd),
      predicted_(zstd && key_interval > 0),
      key_interval_(std::max(key_interval, 1)) {
  if (append && std::filesystem::exists(path)) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    int vb = 0;
    if (f) {
      try {
        // a resumed run goes on in the file's own format (a run begun before compression
        // existed stays uncompressed)
        vb = read_file_header(f, path, &zstd_, &ruptures_, &predicted_);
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
    const std::size_t frames = cut(path, static_cast<std::size_t>(-1), 0, false);  // a partial
    // last frame goes; version 5 goes on from the frames before, as if never interrupted
    if (predicted_ && frames > 0) {
      try {
        const FrameReader r(path);
        std::size_t first = frames - 1;
        while (r.index()[first].predicted) --first;
        group_frames_ = frames - first;
        previous_ = r.read(frames - 1);
        if (group_frames_ >= 2) {
          before_previous_ = r.read(frames - 2);
          keep_positions_only(before_previous_);
        }
      } catch (const InputError& e) {
        throw RunError(fmt::format("cannot append to '{}': {}", path, e.what()));
      }
    }
    file_ = std::fopen(path.c_str(), "ab");
  } else {
    file_ = std::fopen(path.c_str(), "wb");
    if (file_) {
      const std::string h = file_header(value_bytes_, zstd_, ruptures_, predicted_);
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

void FrameWriter::write(const Frame& frame) {
  const int vb = value_bytes_;
  const std::size_t n = frame.size(), m = frame.bridge_volume.size();
  if (ruptures_ && (frame.ruptures.size() != n || frame.released_liquid.size() != n))
    throw RunError(fmt::format(
        "a frame for '{}' has {} rupture counts and {} released volumes for {} particles", path_,
        frame.ruptures.size(), frame.released_liquid.size(), n));
  Frame sorted;
  const Frame* in = &frame;
  if (predicted_) {
    for (std::size_t i = 1; i < n; ++i)
      if (frame.id[i] <= frame.id[i - 1])
        throw RunError(
            fmt::format("a frame for '{}' has its particle ids out of order at {}", path_, i));
    if (!bridges_sorted(frame)) {
      sorted = frame;
      sort_bridges(sorted);
      in = &sorted;
    }
  }
  const Frame& fr = *in;
  // version 5: coded against the frame before unless it starts a group
  const bool reference =
      predicted_ && group_frames_ > 0 && group_frames_ < static_cast<std::size_t>(key_interval_);
  std::string& b = buffer_;
  b.clear();
  std::string packed;
  if (zstd_) {
    const std::string body =
        reference
            ? predicted_body(fr, previous_, group_frames_ >= 2 ? &before_previous_ : nullptr, vb)
            : column_body(fr, vb, ruptures_);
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
  put(b, static_cast<std::uint32_t>(reference ? 1 : 0));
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
  if (predicted_) {
    group_frames_ = reference ? group_frames_ + 1 : 1;
    before_previous_ = std::move(previous_);
    keep_positions_only(before_previous_);
    previous_ = fr;
  }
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
    value_bytes_ = read_file_header(file_, path, &zstd_, &ruptures_, &predicted_, &version_);
    scan(file_, size_of(path), value_bytes_, zstd_, ruptures_, predicted_, index_, note_);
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
  if (!predicted_) return decode(k, nullptr, nullptr);
  if (k >= index_.size())
    throw InputError(
        fmt::format("frame {} of '{}' does not exist ({} frames)", k, path_, index_.size()));
  if (cached_ != no_match && k == cached_) return cache_[0];
  if (cached_ != no_match && k + 1 == cached_ && index_[cached_].predicted) return cache_[1];
  std::size_t first = k;  // the key frame of k's group
  while (index_[first].predicted) --first;
  std::size_t j = cached_ != no_match && cached_ >= first && cached_ < k ? cached_ + 1 : first;
  for (; j <= k; ++j) {
    Frame f;
    if (index_[j].predicted)
      f = decode(j, &cache_[0], index_[j - 1].predicted ? &cache_[1] : nullptr);
    else
      f = decode(j, nullptr, nullptr);
    cache_[1] = std::move(cache_[0]);
    cache_[0] = std::move(f);
    cached_ = j;
  }
  return cache_[0];
}

Frame FrameReader::decode(std::size_t k, const Frame* previous,
                          const Frame* before_previous) const {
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
  if (zstd_ && previous) {
    const char* packed = buf.data() + frame_header_bytes;
    const std::size_t packed_bytes = fi.bytes - frame_header_bytes - trailer_bytes;
    const auto raw = ZSTD_getFrameContentSize(packed, packed_bytes);
    const std::size_t most = predicted_body_bytes(n, m, previous->bridge_volume.size(), m, vb);
    const auto damaged = [&] {
      return InputError(
          fmt::format("frame {} of '{}' is damaged (its compressed data do not hold {} particles "
                      "and {} bridges coded against the frame before)",
                      k, path_, n, m));
    };
    // the zstd frame states its content size: a damaged count cannot make the body huge
    if (raw == ZSTD_CONTENTSIZE_UNKNOWN || raw == ZSTD_CONTENTSIZE_ERROR || raw > most)
      throw damaged();
    std::string body(raw, '\0');
    const std::size_t z = ZSTD_decompress(body.data(), body.size(), packed, packed_bytes);
    if (ZSTD_isError(z) || z != raw ||
        !read_predicted_body(body, fr, n, m, vb, *previous, before_previous))
      throw damaged();
    return fr;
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
