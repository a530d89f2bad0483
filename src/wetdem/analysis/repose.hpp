// Angle of repose (thesis 2.7.1, Figure 8; SPEC section 5).
//
// The particles are projected on the drum cross-section: horizontal coordinate u = x . h and
// height v = x . up, with up = -g/|g| and h = up x z (for g = -y: u = x, v = y). The horizontal
// extent [min u, max u] is split into `bins` bins; in each bin the highest particle that belongs to
// the bed is the surface point (walking up from the lowest particle of the bin, a particle more
// than max_gap r_p above the one below it and everything above it are left out: particles in
// flight or stuck to the wall high up). A least-squares line v = a + b u is fitted through the
// surface points of the bins whose centres lie between fit_from and fit_to of the extent, measured
// from the upper end of the surface (the side the rotating wall lifts the bed to: +h for
// omega_z > 0). The surface turns S-shaped at high speed (thesis 3.1), which is why only this
// upper section is fitted. The angle of repose is atan(b) in degrees, signed so that a surface
// rising towards the upper end is positive.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "wetdem/analysis/options.hpp"
#include "wetdem/core/vec3.hpp"

namespace wetdem {

struct SurfacePoint {
  int bin = 0;
  double u = 0.0, v = 0.0;  // [m]
  bool fitted = false;      // inside the fit window
};

struct ReposeResult {
  double angle = 0.0;  // [deg]; NaN when fewer than 2 surface points lie in the window
  double slope = 0.0, intercept = 0.0;  // v = intercept + slope u  [-], [m]
  int upper_side = 1;                   // +1: the upper end is at +u, -1: at -u
  std::vector<SurfacePoint> surface;    // one per non-empty bin
};

// `rotation_sign`: sign of the drum's omega_z (+1, -1), or 0 to take the upper end from the data
// (the side the line through all surface points rises to). `up` is the unit vertical.
ReposeResult angle_of_repose(std::span<const Vec3> positions, double particle_radius,
                             int rotation_sign, const ReposeOptions& options,
                             const Vec3& up = {0.0, 1.0, 0.0});

// The angle [deg] of a line fitted through the surface points of `r` whose bin centres lie
// between `from` and `to` of the extent from the upper end (the same surface, another window:
// `wetdem analyze` reports the central section 0.2-0.8 beside the thesis' upper section, see
// docs/analysis.md). NaN with fewer than 2 points.
double angle_in_window(const ReposeResult& r, int bins, double from, double to);

}  // namespace wetdem
