// frames.bin: the compact record of a run that `wetdem analyze` reads (SPEC section 5 needs, per
// output time, every particle's position, velocity, radius and liquid content V_f + 1/2 sum V_b
// (thesis 2.7.4), the drum's angular velocity for the flow speed (thesis Eq. 11), and the bridge
// volumes for the PDF). One frame per output interval, appended and flushed, so a running run can
// be analyzed too.
//
// Layout (little endian; docs/analysis.md has the table):
//   file header, 32 bytes: "WDMFRAME", u32 version (1 to 5, below), u32 header bytes = 32,
//                          u32 value bytes (4 = float32, 8 = float64), u32 0x01020304, u64 0
//   frame, repeated:
//     header, 64 bytes: "FRAM", u32 64, u64 frame bytes (all of the frame), u64 step,
//                       f64 time [s], f64 drum angular velocity [rad/s], f64 drum angle [rad],
//                       u32 particles N, u32 bridges M, u32 walls, u32 reference (version 5:
//                       1 when coded against the frame before, else 0)
//     N particles, sorted by id: u32 id, value x, y, z [m], vx, vy, vz [m/s], radius [m],
//                                liquid [m^3], and from version 3 on u32 ruptures (the liquid
//                                bridges to other particles that ruptured since the run began)
//                                and f64 released liquid (V_b/2 of each of them) [m^3]
//     M bridges with V_b > 0: u32 id a, u32 id b (a wall w: 0xFFFFFFFF - w), value V_b [m^3]
//     trailer, 8 bytes: "ENDF", u32 N
// Version 2 keeps the frame header and trailer and replaces the particles and bridges by one zstd
// frame of the same values in columns: the id differences, x, y, z, vx, vy, vz, radius, liquid,
// (version 4) ruptures, released liquid (8-byte planes), the differences of the ids a, the ids b
// and V_b, each column split into byte planes (all first bytes, then all second bytes, ...).
// Versions 3 and 4 are 1 and 2 with the rupture counts.
// Version 5 (analysis.frame_compression = "zstd", the default) codes a frame against the frames
// before it (temporal prediction, lossless): every key_interval-th frame is coded alone as in
// version 4 (the frame header's last u32 is 0), the others (1) hold, in byte planes, the
// differences of each value's bits from a prediction (zig-zag coded): the particle of the same id
// one frame before (positions: extrapolated from the two frames before, in the key frame's
// group), a bit mask of the previous frame's bridges still present, the new bridges' ids, and
// each bridge volume against the same bridge's one frame before. Bridges are in order of (a, b).
// A resumed run appends in its file's version. The values read back are bit for bit those
// written; the header's frame bytes give its length.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

inline constexpr std::uint32_t frame_wall_id(std::size_t wall) {
  return 0xFFFFFFFFu - static_cast<std::uint32_t>(wall);
}
inline constexpr bool frame_is_wall(std::uint32_t id) {
  return id >= 0xFFFFFF00u;
}

// Frames of version 5 start a group coded alone every this many frames (1 s at the default
// output interval): reading frame k decodes the frames from the group's first on.
inline constexpr int default_frame_key_interval = 100;

struct Frame {
  std::uint64_t step = 0;
  double time = 0.0;                   // [s]
  double drum_angular_velocity = 0.0;  // omega_z [rad/s], 0 before the drum starts
  double drum_angle = 0.0;             // [rad]
  std::uint32_t walls = 0;
  std::vector<std::uint32_t> id;
  std::vector<Vec3> position;  // [m]
  std::vector<Vec3> velocity;  // [m/s]
  std::vector<double> radius;  // [m]
  std::vector<double> liquid;  // V_f + 1/2 sum V_b(particle) + sum V_b(wall) [m^3]
  // Particles::ruptures and released_liquid [m^3] (empty in files of versions 1 and 2)
  std::vector<std::uint32_t> ruptures;
  std::vector<double> released_liquid;
  std::vector<std::uint32_t> bridge_a, bridge_b;
  std::vector<double> bridge_volume;  // [m^3], only V_b > 0

  std::size_t size() const { return id.size(); }
};

// Puts a frame's bridges in their canonical order, by (a, b) (a wall's id b after the particles).
void sort_bridges(Frame& frame);

// Appends frames. A fresh writer truncates the file; with `append` it checks the file header and
// cuts a partial last frame away first. Throws RunError when the file cannot be written.
class FrameWriter {
 public:
  // zstd: the frames compressed (file version 5, coded against the frames before with a key
  // frame every key_interval; key_interval = 0: version 4, each frame alone), else raw
  // (version 3); on append the file's own format is kept. Frames of versions 3 to 5 must carry
  // their rupture counts and released liquid; version 5 needs the ids increasing and writes the
  // bridges in order of (a, b) (sort_bridges).
  FrameWriter(const std::string& path, int value_bytes, bool append, bool zstd = false,
              int key_interval = default_frame_key_interval);
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;
  void write(const Frame& frame);

 private:
  std::string path_;
  int value_bytes_ = 4;
  bool zstd_ = false;
  bool ruptures_ = true;
  bool predicted_ = false;  // version 5
  int key_interval_ = default_frame_key_interval;
  std::size_t group_frames_ = 0;  // frames written since (and with) the last key frame
  Frame previous_, before_previous_;
  std::FILE* file_ = nullptr;
  std::string buffer_;
};

struct FrameInfo {
  std::uint64_t offset = 0, bytes = 0, step = 0;
  double time = 0.0, drum_angular_velocity = 0.0, drum_angle = 0.0;
  std::uint32_t particles = 0, bridges = 0;
  bool predicted = false;  // version 5: coded against the frame before
};

// Reads frames.bin: the index of the whole frames at open, then any frame on demand. A partial
// last frame (a running or killed run) is left out and said in `note()`. Throws InputError when
// the file is missing, is not a frame file, or has no whole frame.
class FrameReader {
 public:
  explicit FrameReader(const std::string& path);
  ~FrameReader();
  FrameReader(const FrameReader&) = delete;
  FrameReader& operator=(const FrameReader&) = delete;

  const std::vector<FrameInfo>& index() const { return index_; }
  std::size_t size() const { return index_.size(); }
  int value_bytes() const { return value_bytes_; }
  bool compressed() const { return zstd_; }
  // whether the frames hold rupture counts (versions 3 to 5)
  bool has_ruptures() const { return ruptures_; }
  // whether frames are coded against the frames before (version 5)
  bool predicted() const { return predicted_; }
  int version() const { return version_; }
  // Empty, or a sentence about a partial or damaged tail that was left out.
  const std::string& note() const { return note_; }
  // Frame k. In version 5 this decodes from the key frame of k's group, or on from the frame read
  // last (reading in order costs one frame each). Not for concurrent calls on one reader.
  Frame read(std::size_t k) const;

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  int value_bytes_ = 4;
  bool zstd_ = false;
  bool ruptures_ = false;
  bool predicted_ = false;
  int version_ = 0;
  std::vector<FrameInfo> index_;
  std::string note_;
  // version 5: the frame read last and the one before it
  Frame decode(std::size_t k, const Frame* previous, const Frame* before_previous) const;
  mutable std::size_t cached_ = static_cast<std::size_t>(-1);
  mutable Frame cache_[2];
};

// Cuts frames.bin back to its first `frames` whole frames (or to the frames with step <= `step`);
// returns the number of frames kept. For resumed runs.
std::size_t truncate_frames(const std::string& path, std::size_t frames);
std::size_t truncate_frames_after_step(const std::string& path, std::uint64_t step);

}  // namespace wetdem
