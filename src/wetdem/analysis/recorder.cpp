// Run-time side of the analysis: frames.bin, the angle of repose per output (thesis 2.7.1) and
// the Eq. 11-13 fields in the VTU snapshots; see recorder.hpp.
#include "wetdem/analysis/recorder.hpp"

#include <algorithm>
#include <filesystem>
#include <numeric>

#include "wetdem/analysis/fields.hpp"
#include "wetdem/analysis/repose.hpp"
#include "wetdem/case/config.hpp"
#include "wetdem/io/snapshot.hpp"

namespace wetdem {

double drum_angular_velocity(const Model& m, double t) {
  return m.drum.angular_velocity(t);
}

double mean_radius(std::span<const double> radii) {
  if (radii.empty()) return 0.0;
  return std::accumulate(radii.begin(), radii.end(), 0.0) / static_cast<double>(radii.size());
}

namespace {
Vec3 up_of(const Model& m) {
  const Vec3 g{m.gravity.x, m.gravity.y, 0.0};
  return norm(g) > 0 ? (-1.0 / norm(g)) * g : Vec3{0.0, 1.0, 0.0};
}
int rotation_sign(const Model& m) {
  if (!m.drum.enabled || m.drum.angular_speed == 0.0) return 0;
  return m.drum.angular_speed > 0 ? 1 : -1;
}
}  // namespace

Frame make_frame(const System& s) {
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  Frame f;
  f.step = s.step;
  f.time = s.time;
  f.drum_angular_velocity = drum_angular_velocity(s.model, s.time);
  f.drum_angle = s.model.drum.angle(s.time);
  f.walls = static_cast<std::uint32_t>(s.model.walls.size());
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });
  const ParticleLiquid liq = particle_liquid(s);
  f.id.resize(n);
  f.position.resize(n);
  f.velocity.resize(n);
  f.radius.resize(n);
  f.liquid.resize(n);
  f.ruptures.resize(n);
  f.released_liquid.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = order[k];
    f.id[k] = p.id[i];
    f.position[k] = p.position[i];
    f.velocity[k] = p.velocity[i];
    f.radius[k] = p.radius[i];
    f.liquid[k] = liq.liquid[i];
    f.ruptures[k] = p.ruptures[i];
    f.released_liquid[k] = p.released_liquid[i];
  }
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const double vb = s.pairs.bridge_volume[k];
    if (!(vb > 0.0)) continue;
    const std::uint32_t a = p.id[s.pairs.first[k]], b = p.id[s.pairs.second[k]];
    f.bridge_a.push_back(std::min(a, b));
    f.bridge_b.push_back(std::max(a, b));
    f.bridge_volume.push_back(vb);
  }
  for (std::size_t slot = 0; slot < s.wall_table.size(); ++slot) {
    const double vb = s.wall_table.record[slot].bridge_volume;
    if (!(vb > 0.0)) continue;
    f.bridge_a.push_back(p.id[s.wall_table.particle[slot]]);
    f.bridge_b.push_back(frame_wall_id(s.wall_table.wall[slot]));
    f.bridge_volume.push_back(vb);
  }
  sort_bridges(f);  // frames hold their bridges in order of (a, b), whatever the engine's order
  return f;
}

AnalysisRecorder::AnalysisRecorder(const std::string& dir, const Config& config, bool append)
    : options_(analysis_options(config)) {
  if (options_.save_frames)
    writer_ =
        std::make_unique<FrameWriter>((std::filesystem::path(dir) / "frames.bin").string(),
                                      options_.frame_value_bytes, append, options_.frame_zstd);
}

double AnalysisRecorder::record(const System& s) {
  if (writer_) writer_->write(make_frame(s));
  const ReposeResult r = angle_of_repose(s.particles.position, mean_radius(s.particles.radius),
                                         rotation_sign(s.model), options_.repose, up_of(s.model));
  return r.angle;
}

VtuMesh AnalysisRecorder::particle_mesh(const System& s) const {
  VtuMesh m = wetdem::particle_mesh(s);
  if (options_.vtu_fields) add_analysis_fields(m, s, options_);
  return m;
}

void add_analysis_fields(VtuMesh& mesh, const System& s, const AnalysisOptions& o) {
  const auto& p = s.particles;
  const ParticleAnalysis a =
      particle_analysis(p.position, p.velocity, drum_angular_velocity(s.model, s.time),
                        mean_radius(p.radius), o.temperature_radius, o.strain_radius);
  VtuField phi{"flow_velocity", 3, {}};
  phi.data.reserve(3 * p.size());
  for (const auto& v : a.flow_velocity) {
    phi.data.push_back(v.x);
    phi.data.push_back(v.y);
    phi.data.push_back(v.z);
  }
  mesh.point_fields.push_back(std::move(phi));
  mesh.point_fields.push_back({"flow_speed", 1, a.flow_speed});
  mesh.point_fields.push_back({"granular_temperature", 1, a.granular_temperature});
  mesh.point_fields.push_back({"strain_rate", 1, a.strain_rate});
}

}  // namespace wetdem
