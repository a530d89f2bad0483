// The [analysis] section of a case (thesis 2.7, SPEC section 5): the angle-of-repose fit window,
// the averaging windows, the coarse-graining grid and width, the neighbour radii of Eq. 12 and
// Eq. 13, the bridge-volume PDF and what the run saves for `wetdem analyze`. Read once from the
// Config; the analysis code reads only these typed numbers.
#pragma once

#include <string>
#include <vector>

namespace wetdem {

class Config;

struct ReposeOptions {
  int bins = 20;           // horizontal bins over the bed's extent (thesis: 20)
  double fit_from = 0.10;  // fit window: bin centres between these fractions of the extent,
  double fit_to = 0.60;    //   measured from the upper end of the surface [-]
  double max_gap = 4.0;    // a particle more than this (in r_p) above the next lower one in its
                           //   bin is not bed surface (flying, or stuck to the wall) [-]
};

struct AnalysisOptions {
  ReposeOptions repose;
  double mean_window = 6.0;              // mean and std of the angle over the last ... [s]
  double temperature_radius = 3.0;       // Eq. 12 neighbours within ... r_p [-]
  double strain_radius = 3.0;            // Eq. 13 r_s in r_p [-]
  double cell_size = 1e-3;               // map grid spacing [m]
  double cg_width = 1.0;                 // Gaussian standard deviation w in r_p [-]
  double cg_cutoff = 3.0;                // kernel cut off at ... w [-]
  double map_window = 0.3;               // time average of the maps [s]
  double map_end = 0.0;                  // end of the map window [s]; 0 = the last frame
  double map_min_solid_fraction = 0.05;  // averages are NaN where the bed is thinner [-]
  int pdf_bins = 50;
  double pdf_window = 6.0;        // PDF pooled over the frames of the last ... [s]
  int pdf_stride = 10;            // ... every pdf_stride-th frame
  std::vector<double> pdf_times;  // or these times (nearest frame each) [s]
  bool pdf_wall_bridges = false;  // pool wall bridges into the PDF too
  bool save_frames = true;        // the run writes frames.bin
  int frame_value_bytes = 4;      // 4 = float32, 8 = float64 values in frames.bin
  bool frame_zstd = true;         // frames.bin compressed (version 5)
  bool vtu_fields = true;         // flow speed, temperature, strain rate in VTU snapshots
  bool at_end = true;             // `wetdem run` analyzes its directory at the end
};

// Reads and cross-checks the [analysis] keys; throws InputError naming the keys.
AnalysisOptions analysis_options(const Config& config);

}  // namespace wetdem
