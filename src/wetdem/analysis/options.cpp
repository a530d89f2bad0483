// Reads the [analysis] section (keys declared in case/config.cpp, documented in docs/analysis.md).
#include "wetdem/analysis/options.hpp"

#include <fmt/format.h>

#include "wetdem/case/config.hpp"
#include "wetdem/core/error.hpp"

namespace wetdem {

AnalysisOptions analysis_options(const Config& c) {
  AnalysisOptions o;
  o.repose.bins = static_cast<int>(c.get_int("analysis.repose_bins"));
  o.repose.fit_from = c.get_float("analysis.repose_fit_from");
  o.repose.fit_to = c.get_float("analysis.repose_fit_to");
  o.repose.max_gap = c.get_float("analysis.repose_max_gap");
  if (!(o.repose.fit_to > o.repose.fit_from))
    throw InputError(fmt::format(
        "analysis.repose_fit_to = {} must be larger than analysis.repose_fit_from = {} (the fit "
        "window runs from fit_from to fit_to, as fractions of the surface measured from its upper "
        "end)",
        o.repose.fit_to, o.repose.fit_from));
  const double window_bins = (o.repose.fit_to - o.repose.fit_from) * o.repose.bins;
  if (window_bins < 2.0)
    throw InputError(fmt::format(
        "the angle-of-repose fit window holds {:.3g} bins (analysis.repose_bins = {} times "
        "repose_fit_to - repose_fit_from = {}); a line needs at least 2",
        window_bins, o.repose.bins, o.repose.fit_to - o.repose.fit_from));
  o.mean_window = c.get_float("analysis.mean_window");
  o.temperature_radius = c.get_float("analysis.temperature_radius");
  o.strain_radius = c.get_float("analysis.strain_radius");
  o.cell_size = c.get_float("analysis.cell_size");
  o.cg_width = c.get_float("analysis.cg_width");
  o.cg_cutoff = c.get_float("analysis.cg_cutoff");
  o.map_window = c.get_float("analysis.map_window");
  o.map_end = c.get_float("analysis.map_end");
  o.map_min_solid_fraction = c.get_float("analysis.map_min_solid_fraction");
  o.pdf_bins = static_cast<int>(c.get_int("analysis.pdf_bins"));
  o.pdf_window = c.get_float("analysis.pdf_window");
  o.pdf_stride = static_cast<int>(c.get_int("analysis.pdf_stride"));
  o.pdf_times = c.get_list("analysis.pdf_times");
  o.pdf_wall_bridges = c.get_bool("analysis.pdf_wall_bridges");
  o.save_frames = c.get_bool("analysis.save_frames");
  o.frame_value_bytes = c.get_string("analysis.frame_precision") == "float64" ? 8 : 4;
  o.frame_zstd = c.get_string("analysis.frame_compression") == "zstd";
  o.vtu_fields = c.get_bool("analysis.vtu_fields");
  o.at_end = c.get_bool("analysis.at_end");
  return o;
}

}  // namespace wetdem
