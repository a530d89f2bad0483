#include "wetdem/io/checkpoint.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "wetdem/core/error.hpp"

namespace wetdem {

namespace {

constexpr char magic[8] = {'W', 'E', 'T', 'D', 'E', 'M', 'C', 'P'};
constexpr std::size_t header_size = 8 + 4 + 8 + 4;

class Writer {
 public:
  std::string bytes;
  template <class T>
  void put(const T& v) {
    static_assert(std::is_arithmetic_v<T>);
    bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put(const Vec3& v) {
    put(v.x);
    put(v.y);
    put(v.z);
  }
  void put(const std::string& s) {
    put<std::uint64_t>(s.size());
    bytes.append(s);
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    for (const auto& x : v) put(x);
  }
  void put(const Image& m) {
    for (const std::int32_t c : m.n) put(c);
  }
  void put(const ContactRecord& r) {
    put(r.sliding_spring);
    put(r.bridge_volume);
    put(r.rupture_distance);
    put(r.was_in_contact);
  }
  void put(const ServoState& st) {
    put(st.displacement);
    put(st.speed);
    put(st.load);
  }
};

class Reader {
 public:
  Reader(const std::string& b, std::size_t pos, const std::string& origin)
      : bytes_(b), pos_(pos), origin_(origin) {}
  template <class T>
  void get(T& v) {
    static_assert(std::is_arithmetic_v<T>);
    need(sizeof v);
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
  }
  void get(Vec3& v) {
    get(v.x);
    get(v.y);
    get(v.z);
  }
  void get(std::string& s) {
    std::uint64_t n;
    get(n);
    need(n);
    s.assign(bytes_, pos_, n);
    pos_ += n;
  }
  void get(Image& m) {
    for (std::int32_t& c : m.n) get(c);
  }
  void get(ContactRecord& r) {
    get(r.sliding_spring);
    get(r.bridge_volume);
    get(r.rupture_distance);
    get(r.was_in_contact);
  }
  void get(ServoState& st) {
    get(st.displacement);
    get(st.speed);
    get(st.load);
  }
  template <class T>
  void get_vector(std::vector<T>& v, std::uint64_t expected = UINT64_MAX) {
    std::uint64_t n;
    get(n);
    if (expected != UINT64_MAX && n != expected)
      fail(fmt::format("an array has {} entries where {} were expected", n, expected));
    need(n);  // every entry is at least one byte: guards against absurd sizes before allocating
    v.resize(n);
    for (auto& x : v) get(x);
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw RunError(fmt::format("checkpoint '{}' is unusable: {}", origin_, why));
  }
  bool at_end() const { return pos_ == bytes_.size(); }

 private:
  void need(std::uint64_t n) const {
    if (n > bytes_.size() - pos_) fail("it ends early (truncated)");
  }
  const std::string& bytes_;
  std::size_t pos_;
  std::string origin_;
};

constexpr std::uint64_t max_walls = 1u << 16;

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool positive(double x) {
  return std::isfinite(x) && x > 0.0;
}
bool usable(const ContactRecord& c) {
  return finite(c.sliding_spring) && std::isfinite(c.bridge_volume) && c.bridge_volume >= 0.0 &&
         std::isfinite(c.rupture_distance) && c.rupture_distance >= 0.0 && c.was_in_contact <= 1;
}

std::uint32_t crc(const char* data, std::size_t n) {
  uLong c = crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const auto chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    c = crc32(c, reinterpret_cast<const Bytef*>(data), chunk);
    data += chunk;
    n -= chunk;
  }
  return static_cast<std::uint32_t>(c);
}

// Checks the header and checksum; returns the payload offset (and the format version).
std::size_t check_header(const std::string& b, const std::string& origin,
                         std::uint32_t* version_out = nullptr) {
  Reader r(b, 0, origin);
  if (b.size() < header_size || std::memcmp(b.data(), magic, 8) != 0)
    r.fail("it is not a wetdem checkpoint (no WETDEMCP header)");
  std::uint32_t version;
  std::uint64_t size;
  std::uint32_t sum;
  std::memcpy(&version, b.data() + 8, 4);
  std::memcpy(&size, b.data() + 12, 8);
  std::memcpy(&sum, b.data() + 20, 4);
  if (version > checkpoint_format_version || version < 4)
    r.fail(fmt::format("format version {} (this wetdem reads versions 4 to {})", version,
                       checkpoint_format_version));
  if (version_out != nullptr) *version_out = version;
  if (size != b.size() - header_size)
    r.fail(fmt::format("{} payload bytes where the header says {} (truncated or padded)",
                       b.size() - header_size, size));
  if (crc(b.data() + header_size, size) != sum) r.fail("the checksum does not match (corrupted)");
  return header_size;
}

}  // namespace

namespace {

// The encoded size, from above: what encode_checkpoint writes (a few bytes more, never less, is
// fine: the buffer is only reserved).
std::size_t checkpoint_size_estimate(const System& s, const CheckpointMeta& meta) {
  const std::size_t n = s.particles.size(), np = s.pairs.size(), nw = s.wall_table.wall.size();
  std::size_t bytes = header_size + 1024 + meta.case_text.size();
  for (const auto& [name, size] : meta.file_sizes) bytes += 16 + name.size() + sizeof size;
  bytes += n * (4 + 6 * 24 + 4 * 8 + 24 + 12 + 4 + 8) + 30 * 8;  // the particles' arrays
  bytes += (n + 1) * 8 + np * (8 + 49 + 8 + 1) + np * 24;        // the pairs, their springs
  bytes += nw * (4 + 49 + 8 + 1 + 24 + 52) + n + 16;             // the wall entries, meshes
  return bytes;
}

}  // namespace

std::string encode_checkpoint(const System& s, const CheckpointMeta& meta) {
  // a state between steps (System::advance(true)) is no state of any step
  if (s.drifted())
    throw std::logic_error("encode_checkpoint: the system is between two fused steps");
  // One buffer: the header's place first (filled in at the end), then the payload, reserved at
  // its size so that it never moves (the checkpoint is held once, not two or three times).
  Writer w;
  w.bytes.reserve(checkpoint_size_estimate(s, meta));
  w.bytes.append(header_size, '\0');
  w.put(meta.case_text);
  w.put<std::uint64_t>(meta.file_sizes.size());
  for (const auto& [name, size] : meta.file_sizes) {
    w.put(name);
    w.put(size);
  }
  w.put(meta.snapshot);
  w.put(s.step);
  w.put(s.time);
  w.put(s.rebuilds);
  w.put(s.initial_liquid);
  const Particles& p = s.particles;
  w.put_vector(p.id);
  w.put_vector(p.position);
  w.put_vector(p.velocity);
  w.put_vector(p.angular_velocity);
  w.put_vector(p.force);
  w.put_vector(p.torque);
  w.put_vector(p.radius);
  w.put_vector(p.inv_mass);
  w.put_vector(p.inv_inertia);
  w.put_vector(p.film_volume);
  w.put_vector(p.position_at_build);
  w.put_vector(s.pairs.row_start);
  w.put_vector(s.pairs.first);
  w.put_vector(s.pairs.second);
  w.put<std::uint64_t>(s.pairs.size());  // the pair history in one record each, as walls'
  for (std::size_t k = 0; k < s.pairs.size(); ++k) w.put(s.pairs.contact_record(k));
  w.put_vector(s.pairs.gap);
  w.put_vector(s.pairs.active);
  w.put<std::uint64_t>(s.wall_table.walls);
  w.put_vector(s.wall_table.start);
  w.put_vector(s.wall_table.wall);
  w.put_vector(s.wall_table.record);
  w.put_vector(s.wall_table.gap);
  w.put_vector(s.wall_table.active);
  w.put_vector(s.pairs.rolling_spring);  // empty without rolling resistance
  w.put_vector(s.wall_table.rolling_spring);
  w.put_vector(p.image);  // (version 5: the periods crossed, and what left through the outlet)
  w.put(s.removed_liquid);
  w.put(s.removed_mass);
  w.put(s.removed_count);
  w.put(s.reinserted_count);
  w.put(s.poured_count);
  w.put(s.pour_first_id);
  w.put_vector(p.ruptures);  // (version 6: the bridge ruptures of each particle)
  w.put_vector(p.released_liquid);
  // (version 7: the species of each particle; a run of one species writes version 6, byte for
  // byte the checkpoint of before species)
  const bool species =
      std::any_of(p.species.begin(), p.species.end(), [](std::uint8_t a) { return a != 0; });
  // (version 8: the mesh walls' slots; a run without mesh walls writes version 6 or 7, byte for
  // byte the checkpoint of before meshes)
  const bool meshes = s.wall_table.meshes;
  // (version 9: the servo walls' state, after a flag for the mesh section; a run without servo
  // walls writes version 6, 7 or 8, byte for byte the checkpoint of before servos)
  const bool servos = !s.servo_states.empty();
  if (species || meshes || servos) w.put_vector(p.species);
  if (servos) w.put<std::uint8_t>(meshes ? 1 : 0);
  if (meshes) {
    w.put_vector(s.wall_table.mesh_feature);
    w.put_vector(s.wall_table.mesh_point);
    w.put_vector(s.wall_table.mesh_normal);
    w.put<std::uint8_t>(s.mesh_rebuild_due ? 1 : 0);
  }
  if (servos) w.put_vector(s.servo_states);

  const std::uint32_t version = servos ? 9 : meshes ? 8 : species ? 7 : 6;
  const std::uint64_t size = w.bytes.size() - header_size;
  const std::uint32_t sum = crc(w.bytes.data() + header_size, size);
  char* h = w.bytes.data();
  std::memcpy(h, magic, 8);
  std::memcpy(h + 8, &version, 4);
  std::memcpy(h + 12, &size, 8);
  std::memcpy(h + 20, &sum, 4);
  return std::move(w.bytes);
}

std::string checkpoint_case_text(const std::string& bytes, const std::string& origin) {
  Reader r(bytes, check_header(bytes, origin), origin);
  std::string text;
  r.get(text);
  return text;
}

void decode_checkpoint(const std::string& bytes, const std::string& origin, System& s,
                       CheckpointMeta& meta) {
  std::uint32_t version = 0;
  Reader r(bytes, check_header(bytes, origin, &version), origin);
  r.get(meta.case_text);
  std::uint64_t files;
  r.get(files);
  meta.file_sizes.clear();
  for (std::uint64_t k = 0; k < files; ++k) {
    std::string name;
    std::uint64_t size;
    r.get(name);
    r.get(size);
    meta.file_sizes[name] = size;
  }
  r.get(meta.snapshot);
  r.get(s.step);
  r.get(s.time);
  r.get(s.rebuilds);
  r.get(s.initial_liquid);
  Particles& p = s.particles;
  r.get_vector(p.id);
  const std::uint64_t n = p.id.size();
  r.get_vector(p.position, n);
  r.get_vector(p.velocity, n);
  r.get_vector(p.angular_velocity, n);
  r.get_vector(p.force, n);
  r.get_vector(p.torque, n);
  r.get_vector(p.radius, n);
  r.get_vector(p.inv_mass, n);
  r.get_vector(p.inv_inertia, n);
  r.get_vector(p.film_volume, n);
  r.get_vector(p.position_at_build, n);
  PairTable& t = s.pairs;
  r.get_vector(t.row_start, n + 1);
  r.get_vector(t.first);
  const std::uint64_t np = t.first.size();
  r.get_vector(t.second, np);
  std::vector<ContactRecord> records;
  r.get_vector(records, np);
  std::vector<double> gap;
  r.get_vector(gap, np);
  std::vector<std::uint8_t> active;
  r.get_vector(active, np);
  std::uint64_t walls;
  r.get(walls);
  if (walls > max_walls) r.fail(fmt::format("it lists {} walls (at most {})", walls, max_walls));
  std::vector<std::uint32_t> wall_start, wall_of;
  r.get_vector(wall_start, n + 1);
  r.get_vector(wall_of);
  const std::uint64_t nwe = wall_of.size();
  std::vector<ContactRecord> wall_records;
  r.get_vector(wall_records, nwe);
  std::vector<double> wall_gap;
  r.get_vector(wall_gap, nwe);
  std::vector<std::uint8_t> wall_active;
  r.get_vector(wall_active, nwe);
  std::vector<Vec3> rolling, wall_rolling;
  r.get_vector(rolling);
  r.get_vector(wall_rolling);
  if (version >= 5) {
    r.get_vector(p.image, n);
    r.get(s.removed_liquid);
    r.get(s.removed_mass);
    r.get(s.removed_count);
    r.get(s.reinserted_count);
    r.get(s.poured_count);
    r.get(s.pour_first_id);
  } else {  // (version 4, before periodic boundaries and outlets)
    p.image.assign(n, Image{});
    s.removed_liquid = s.removed_mass = 0.0;
    s.removed_count = s.reinserted_count = s.poured_count = 0;
    s.pour_first_id = 0;
  }
  if (version >= 6) {
    r.get_vector(p.ruptures, n);
    r.get_vector(p.released_liquid, n);
  } else {  // (versions 4 and 5, before the rupture counts: counted from the resume on)
    p.ruptures.assign(n, 0);
    p.released_liquid.assign(n, 0.0);
  }
  if (version >= 7)
    r.get_vector(p.species, n);
  else  // (versions 4 to 6, before species: one species)
    p.species.assign(n, 0);
  p.order_code.resize(n);
  p.number_in_order();  // (the saved order is the one order of the run)
  std::vector<std::uint32_t> mesh_feature;
  std::vector<Vec3> mesh_point, mesh_normal;
  std::uint8_t mesh_rebuild_due = 0;
  bool mesh_section = version == 8;
  if (version >= 9) {
    std::uint8_t flag = 0;
    r.get(flag);
    if (flag > 1) r.fail("the mesh section's flag is neither 0 nor 1");
    mesh_section = flag == 1;
  }
  if (mesh_section) {  // (the mesh walls' slots)
    r.get_vector(mesh_feature, nwe);
    r.get_vector(mesh_point, nwe);
    r.get_vector(mesh_normal, nwe);
    r.get(mesh_rebuild_due);
    for (std::size_t k = 0; k < nwe; ++k)
      if (!finite(mesh_point[k]) || !finite(mesh_normal[k]))
        r.fail("a mesh wall's contact point or normal is not finite");
    if (mesh_rebuild_due > 1) r.fail("the mesh walls' rebuild flag is neither 0 nor 1");
  }
  std::vector<ServoState> servo_states;
  if (version >= 9) {  // (the servo walls' state)
    r.get_vector(servo_states);
    for (const ServoState& st : servo_states)
      if (!std::isfinite(st.displacement) || !std::isfinite(st.speed) || !std::isfinite(st.load))
        r.fail("a servo wall's state is not finite");
  }
  if (!rolling.empty() && rolling.size() != np)
    r.fail("the rolling springs do not match the pairs");
  if (!wall_rolling.empty() && wall_rolling.size() != nwe)
    r.fail("the particle-wall rolling springs do not match the records");
  for (const auto* springs : {&rolling, &wall_rolling})
    for (const Vec3& v : *springs)
      if (!finite(v)) r.fail("a rolling spring is not finite");
  if (!r.at_end()) r.fail("there are bytes after the last section");
  // consistency of the topology, so a crafted file cannot index out of bounds
  if (t.row_start[0] != 0 || t.row_start[n] != np) r.fail("the pair rows do not add up");
  // all rows first: a row past the end followed by a descending one was read out of bounds
  // (found by fuzz_checkpoint)
  for (std::uint64_t i = 0; i < n; ++i)
    if (t.row_start[i + 1] < t.row_start[i]) r.fail("the pair rows are not ascending");
  for (std::uint64_t i = 0; i < n; ++i) {
    for (std::uint64_t k = t.row_start[i]; k < t.row_start[i + 1]; ++k)
      if (t.first[k] != i || t.second[k] <= i || t.second[k] >= n)
        r.fail("a pair refers to a particle that does not exist");
  }
  if (wall_start[0] != 0 || wall_start[n] != nwe) r.fail("the particle-wall rows do not add up");
  for (std::uint64_t i = 0; i < n; ++i)
    if (wall_start[i + 1] < wall_start[i]) r.fail("the particle-wall rows are not ascending");
  // (ascending walls in a row; a mesh wall's slots, version 8, repeat their wall: System::restore
  // checks that only mesh walls do)
  for (std::uint64_t i = 0; i < n; ++i)
    for (std::uint64_t q = wall_start[i]; q < wall_start[i + 1]; ++q)
      if (wall_of[q] >= walls ||
          (q > wall_start[i] &&
           (version >= 8 ? wall_of[q] < wall_of[q - 1] : wall_of[q] <= wall_of[q - 1])))
        r.fail("a particle-wall record refers to a wall that does not exist");
  // values the time loop can use: a crafted file with a correct checksum is refused here too
  if (!std::isfinite(s.time) || s.time < 0.0)
    r.fail(fmt::format("the time {} s is not a time of a run", s.time));
  if (!std::isfinite(s.removed_liquid) || s.removed_liquid < 0.0 ||
      !std::isfinite(s.removed_mass) || s.removed_mass < 0.0)
    r.fail("the liquid or mass that left through the outlet is not a volume or a mass");
  if (!std::isfinite(s.initial_liquid) || s.initial_liquid < 0.0)
    r.fail(fmt::format("the initial liquid {} m^3 is not a volume", s.initial_liquid));
  for (std::uint64_t i = 0; i < n; ++i) {
    const bool ok = finite(p.position[i]) && finite(p.velocity[i]) &&
                    finite(p.angular_velocity[i]) && finite(p.force[i]) && finite(p.torque[i]) &&
                    finite(p.position_at_build[i]) && positive(p.radius[i]) &&
                    // (a fixed particle: both 0)
                    ((positive(p.inv_mass[i]) && positive(p.inv_inertia[i])) ||
                     (p.inv_mass[i] == 0.0 && p.inv_inertia[i] == 0.0)) &&
                    std::isfinite(p.film_volume[i]) && p.film_volume[i] >= 0.0 &&
                    std::isfinite(p.released_liquid[i]) && p.released_liquid[i] >= 0.0;
    if (!ok)
      r.fail(fmt::format(
          "particle {} has a non-finite or impossible value (radius {} m, inverse mass {} 1/kg, "
          "film volume {} m^3, released liquid {} m^3; allowed: finite, radius > 0, volumes "
          ">= 0)",
          p.id[i], p.radius[i], p.inv_mass[i], p.film_volume[i], p.released_liquid[i]));
  }
  for (const auto& c : records)
    if (!usable(c)) r.fail("a contact record has a non-finite or impossible value");
  for (const auto& c : wall_records)
    if (!usable(c)) r.fail("a particle-wall record has a non-finite or impossible value");
  for (const double g : gap)
    if (std::isnan(g)) r.fail("a pair gap is not a number");
  for (const double g : wall_gap)
    if (std::isnan(g)) r.fail("a particle-wall gap is not a number");
  for (const auto& flags : {&active, &wall_active})
    for (const std::uint8_t a : *flags)
      if (a > 1) r.fail("an active flag is neither 0 nor 1");
  t.finish_topology(n);
  for (std::size_t k = 0; k < np; ++k) t.set_contact_record(k, records[k]);
  t.gap = std::move(gap);
  t.active = std::move(active);
  s.wall_table.walls = walls;
  s.wall_table.rolling = !wall_rolling.empty();
  s.wall_table.meshes = mesh_section;
  s.wall_table.start = std::move(wall_start);
  s.wall_table.wall = std::move(wall_of);
  s.wall_table.finish_topology();
  if (mesh_section) {
    s.wall_table.mesh_feature = std::move(mesh_feature);
    s.wall_table.mesh_point = std::move(mesh_point);
    s.wall_table.mesh_normal = std::move(mesh_normal);
  }
  s.mesh_rebuild_due = mesh_rebuild_due != 0;
  s.servo_states = std::move(servo_states);
  s.wall_table.record = std::move(wall_records);
  s.wall_table.gap = std::move(wall_gap);
  s.wall_table.active = std::move(wall_active);
  t.rolling = !rolling.empty();
  t.rolling_spring = std::move(rolling);
  s.wall_table.rolling_spring = std::move(wall_rolling);
}

void write_checkpoint_file(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0)
    throw RunError(fmt::format("cannot write checkpoint '{}': {}", tmp, std::strerror(errno)));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t k = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (k < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw RunError(fmt::format("writing checkpoint '{}' failed: {}", path, why));
    }
    done += static_cast<std::size_t>(k);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw RunError(fmt::format("writing checkpoint '{}' failed: {}", path, std::strerror(errno)));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0)
    throw RunError(fmt::format("cannot rename checkpoint to '{}': {}", path, std::strerror(errno)));
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

std::string read_file(const std::string& path) {
  // straight into one buffer of the file's size (a stream into a stringstream held the file
  // twice: some 50 GB more at 1e8 beads)
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw RunError(fmt::format("cannot read '{}': {}", path, std::strerror(errno)));
  std::string bytes;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec) bytes.reserve(static_cast<std::size_t>(size));
  char chunk[1 << 16];
  for (;;) {
    const ssize_t k = ::read(fd, chunk, sizeof chunk);
    if (k < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      throw RunError(fmt::format("cannot read '{}': {}", path, why));
    }
    if (k == 0) break;
    bytes.append(chunk, static_cast<std::size_t>(k));
  }
  ::close(fd);
  return bytes;
}

}  // namespace wetdem
