// What a run does for the analysis at every output (SPEC section 5): the angle of repose of the
// current state for timeseries.csv (thesis 2.7.1), a frame in frames.bin for `wetdem analyze`,
// and the per-particle fields of thesis Eq. 11-13 in the VTU snapshots.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "wetdem/analysis/frames.hpp"
#include "wetdem/analysis/options.hpp"
#include "wetdem/engine/system.hpp"
#include "wetdem/io/vtu.hpp"

namespace wetdem {

class Config;

// The drum's angular velocity omega_z [rad/s] at time t (0 before rotation_start, as the walls).
double drum_angular_velocity(const Model& m, double t);
// The state of a System as a frame (particles in id order, bridges with V_b > 0).
Frame make_frame(const System& s);

class AnalysisRecorder {
 public:
  // Reads the [analysis] keys. A fresh run truncates `dir`/frames.bin; `append` (a resumed run)
  // keeps its whole frames.
  AnalysisRecorder(const std::string& dir, const Config& config, bool append = false);
  // Saves the frame (unless analysis.save_frames is false); returns the angle of repose [deg].
  double record(const System& s);
  // particle_mesh(s) plus flow_speed, flow_velocity, granular_temperature and strain_rate.
  VtuMesh particle_mesh(const System& s) const;
  const AnalysisOptions& options() const { return options_; }

 private:
  AnalysisOptions options_;
  std::unique_ptr<FrameWriter> writer_;
};

// The per-particle fields of Eq. 11-13 added to a particle mesh (index order of s).
void add_analysis_fields(VtuMesh& mesh, const System& s, const AnalysisOptions& options);
double mean_radius(std::span<const double> radii);

}  // namespace wetdem
