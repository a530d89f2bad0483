// `wetdem analyze`: thesis 2.7 (angle of repose, Eq. 11-13, liquid distribution), the bridge PDF
// and the summary; see analyze.hpp. The figures script is scripts/wetdem_figures.py, built into
// the binary (wetdem_figures_script.hpp is generated from it by CMake) and written next to the
// data, so a user can rerun or edit it.
#include "wetdem/analysis/analyze.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>

#include "wetdem/analysis/depth_profile.hpp"
#include "wetdem/analysis/discharge.hpp"
#include "wetdem/analysis/fields.hpp"
#include "wetdem/analysis/frames.hpp"
#include "wetdem/analysis/heap.hpp"
#include "wetdem/analysis/maps.hpp"
#include "wetdem/analysis/migration.hpp"
#include "wetdem/analysis/options.hpp"
#include "wetdem/analysis/pdf.hpp"
#include "wetdem/analysis/recorder.hpp"
#include "wetdem/analysis/repose.hpp"
#include "wetdem/analysis/wall_loads_summary.hpp"
#include "wetdem/case/config.hpp"
#include "wetdem/core/build_info.hpp"
#include "wetdem/core/constants.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/io/vtu.hpp"
#include "wetdem/run/steady.hpp"
#include "wetdem/scene/scene_kind.hpp"
#include "wetdem/scene/setup.hpp"
#include "wetdem_figures_script.hpp"

namespace fs = std::filesystem;

namespace wetdem {

namespace {

const double nan = std::numeric_limits<double>::quiet_NaN();

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (std::size_t k = 0; k < columns.size(); ++k)
      if (columns[k] == name) return static_cast<int>(k);
    return -1;
  }
};

// A CSV of numbers with one header line (after '#' comment lines); rows with the wrong number of
// fields (a row being written) are skipped.
Table read_csv(const fs::path& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  do {  // ('#' comment lines before the header are skipped)
    if (!std::getline(in, line)) return t;
  } while (!line.empty() && line[0] == '#');
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) t.columns.push_back(c);
  while (std::getline(in, line)) {
    std::vector<double> row;
    const char* p = line.c_str();
    while (*p) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p) break;
      row.push_back(v);
      p = end;
      if (*p == ',')
        ++p;
      else
        break;
    }
    if (row.size() == t.columns.size()) t.rows.push_back(std::move(row));
  }
  return t;
}

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return nan;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double std_of(const std::vector<double>& v) {
  if (v.size() < 2) return v.empty() ? nan : 0.0;
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

Vec3 up_of(const Model& m) {
  const Vec3 g{m.gravity.x, m.gravity.y, 0.0};
  return norm(g) > 0 ? (-1.0 / norm(g)) * g : Vec3{0.0, 1.0, 0.0};
}

void write_text(const fs::path& p, const std::string& s) {
  write_file_atomic(p.string(), s);
}

std::string pdf_csv(const Histogram& h, double v_max, const std::string& what) {
  std::string s = fmt::format(
      "# wetdem bridge-volume PDF ({}): {} bridges pooled, V_max = {} m^3; density in 1/m^3, "
      "density_vmax = density * V_max is the PDF of V_b/V_max\n"
      "volume_lo,volume_hi,volume,volume_over_vmax,density,density_vmax,count\n",
      what, h.inside, v_max);
  for (std::size_t k = 0; k < h.density.size(); ++k) {
    const double lo = h.edges[k], hi = h.edges[k + 1];
    const double c = what == "log bins" ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
    s += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{}\n", lo, hi, c, c / v_max,
                     h.density[k], h.density[k] * v_max, h.counts[k]);
  }
  return s;
}

// The fixed particles of a run (a rough base) by id, from its setup (the same case gives the
// same particles and ids), the top of the highest and its radius (-inf and 0 without any).
struct FixedParticles {
  std::vector<bool> fixed;
  double top = -INFINITY, radius = 0.0;
};
FixedParticles fixed_particles(const Config& config) {
  FixedParticles f;
  const System initial = build_system(config);
  const Particles& p = initial.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.fixed(i)) continue;
    if (f.fixed.size() <= p.id[i]) f.fixed.resize(p.id[i] + 1, false);
    f.fixed[p.id[i]] = true;
    if (p.position[i].y + p.radius[i] > f.top) {
      f.top = p.position[i].y + p.radius[i];
      f.radius = p.radius[i];
    }
  }
  return f;
}

// A scene's measure: its value, or null and "<key>_note" saying why it could not be taken
// (docs/analysis.md, "summary.json"); the note also goes to the notes, prefixed by `section`.
template <class Note>
void measure(nlohmann::ordered_json& obj, const std::string& section, const std::string& key,
             double value, const std::string& why_not, Note&& note) {
  if (std::isfinite(value)) {
    obj[key] = value;
    return;
  }
  obj[key] = nullptr;
  obj[key + "_note"] = why_not;
  note(fmt::format("{}.{} is null: {}", section, key, why_not));
}

// summary.json's run_directory: the run's directory relative to the working directory of the
// analysis when it lies inside it ("runs/chute_dry_22deg", "." for the directory itself), else
// its own name; never an absolute path (a published summary names no machine).
std::string run_directory_text(const fs::path& dir) {
  std::error_code ec;
  const fs::path abs = fs::weakly_canonical(fs::absolute(dir), ec);
  const fs::path cwd = fs::weakly_canonical(fs::current_path(ec), ec);
  const fs::path rel = abs.lexically_relative(cwd);
  if (!rel.empty() && *rel.begin() != "..") return rel.generic_string();
  return abs.filename().empty() ? abs.parent_path().filename().string() : abs.filename().string();
}

// The files of DIR/analysis each scene writes; those of the other scenes, left by an analysis
// that took the run for another scene (an older build), are removed.
struct SceneFiles {
  SceneKind scene;
  std::vector<const char*> data, figures;
};
const SceneFiles scene_files[] = {
    {SceneKind::Drum,
     {"angle_of_repose.csv", "surface.csv", "surface_profile.csv", "maps.vti", "maps.csv",
      "liquid_shells.csv"},
     {"angle_of_repose.png", "flow_speed.png", "granular_temperature.png", "liquid.png",
      "strain_rate.png"}},
    {SceneKind::LayerFlow,
     {"layer_flow.csv", "depth_profile.csv"},
     {"depth_profiles.png", "layer_flow.png"}},
    {SceneKind::Silo, {"discharge.csv"}, {"discharge.png"}},
    {SceneKind::Heap, {"heap.csv"}, {"heap_angle.png"}},
};
void remove_other_scenes_files(const fs::path& out, SceneKind scene) {
  std::error_code ec;
  for (const SceneFiles& f : scene_files) {
    if (f.scene == scene) continue;
    for (const char* name : f.data) fs::remove(out / name, ec);
    for (const char* name : f.figures) fs::remove(out / "figures" / name, ec);
  }
}

}  // namespace

bool analysis_at_end(const std::string& dir) {
  const fs::path c = fs::path(dir) / "case.toml";
  if (!fs::exists(c)) return false;
  return Config::from_file(c.string()).get_bool("analysis.at_end");
}

AnalyzeResult analyze_run(const std::string& dir_s, const AnalyzeOptions& ao) {
  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  AnalyzeResult res;
  auto say = [&](const std::string& s) {
    if (ao.progress) std::fprintf(stderr, "analyze: %s\n", s.c_str());
  };
  auto note = [&](const std::string& s) {
    res.notes.push_back(s);
    say("note: " + s);
  };

  const fs::path dir(dir_s);
  if (!fs::is_directory(dir))
    throw InputError(
        fmt::format("'{}' is not a directory; give the output directory of a wetdem "
                    "run (wetdem run --out DIR)",
                    dir_s));
  const fs::path case_path = dir / "case.toml";
  if (!fs::exists(case_path))
    throw InputError(
        fmt::format("'{}' is not a wetdem run directory: it has no case.toml (every "
                    "run writes it before its first step)",
                    dir_s));
  const Config config = Config::from_file(case_path.string());
  const AnalysisOptions o = analysis_options(config);
  const Model model = build_model(config);
  // the scene decides the measures (scene/scene_kind.hpp): the drum's angle, shells and maps; a
  // layer flow's depth profiles; a silo's discharge; a heap's angle
  const SceneKind scene = scene_kind(config);
  const bool drum = scene == SceneKind::Drum;
  say(fmt::format("scene: {} ({})", scene_name(scene), scene_reason(config)));
  const FrameReader frames((dir / "frames.bin").string());
  if (!frames.note().empty()) note("frames.bin: " + frames.note());
  const auto& index = frames.index();
  const fs::path out = dir / "analysis";
  std::error_code ec;
  fs::create_directories(out / "figures", ec);
  if (ec)
    throw InputError(
        fmt::format("cannot create '{}': {}", (out / "figures").string(), ec.message()));
  remove_other_scenes_files(out, scene);

  const double t_rot = model.drum.enabled ? model.drum.rotation_start : 0.0;
  const double t_last = index.back().time;
  const int rot_sign = !model.drum.enabled || model.drum.angular_speed == 0.0
                           ? 0
                           : (model.drum.angular_speed > 0 ? 1 : -1);
  const Vec3 up = up_of(model);

  // --- 1. angle of repose of every frame (a drum)
  say(fmt::format("{} frames, t = {} ... {} s", index.size(), index.front().time, t_last));
  std::vector<double> angle(index.size(), nan);
  std::vector<double> central_window;  // the angle fitted over the central section 0.2-0.8
  const auto profile_bins = static_cast<std::size_t>(std::max(1, o.repose.bins));
  std::vector<double> profile_sum(profile_bins, 0.0), profile_sq(profile_bins, 0.0),
      profile_u(profile_bins, 0.0), profile_n(profile_bins, 0.0);
  // liquid shells and ruptures over the mean window (analysis/migration.hpp)
  std::vector<double> shell_sums(5, 0.0);
  double shell_frames = 0.0, rupture_count = 0.0, rupture_time = 0.0, rupture_distance_sum = 0.0;
  bool ruptures_counted = false;  // from the engine's counts (frames of version 3 or 4)
  double released_sum = 0.0, release_distance_sum = 0.0;  // the liquid the ruptures released
  double r_p = 0.0;
  std::size_t particles = 0;
  auto take_first_frame = [&](const Frame& f) {
    // the case's radius when the frame agrees with it (frames may hold float32 radii)
    r_p = mean_radius(f.radius);
    const double nominal = model.derived.particle_radius;
    if (nominal > 0 && std::fabs(r_p - nominal) <= 1e-6 * nominal) r_p = nominal;
    particles = f.size();
  };
  ReposeResult last_surface;
  if (!drum) {
    take_first_frame(frames.read(0));
  } else {
    std::string csv =
        "time,angle_of_repose,slope,intercept,surface_points,fitted_points,in_mean_window\n";
    const double from = std::max(t_last - o.mean_window, t_rot);
    std::vector<double> window;
    std::string shells_csv = fmt::format(
        "# mean liquid per particle of 5 shells of equal particle count around the bed's centre, "
        "over the mean of all (1 = uniform; shell_1 innermost); ruptures: {}; rupture_distance: "
        "their mean distance from the bed's centre over the bed's rms radius; released_liquid "
        "[m^3]: "
        "the liquid those ruptures released, release_distance its mean distance likewise\n"
        "time,shell_1,shell_2,shell_3,shell_4,shell_5,ruptures,rupture_distance,released_liquid,"
        "release_distance\n",
        frames.has_ruptures()
            ? "the ruptures of particle-particle bridges since the frame before, counted by the "
              "engine"
            : "the particle-particle bridges of the frame before gone in this one (frames "
              "without the engine's rupture counts)");
    Frame previous;
    for (std::size_t k = 0; k < index.size(); ++k) {
      const Frame f = frames.read(k);
      if (model.liquid.enabled) {
        const std::vector<double> sh = liquid_shells(f.position, f.liquid, 5);
        const Vec3 c = bed_centre(f.position);
        double rms = 0.0;
        for (const auto& x : f.position)
          rms += (x.x - c.x) * (x.x - c.x) + (x.y - c.y) * (x.y - c.y);
        rms = std::sqrt(rms / std::max<double>(1.0, static_cast<double>(f.size())));
        RuptureEvents ruptured;
        if (k > 0) ruptured = ruptures_between(previous, f);
        ruptures_counted = ruptures_counted || ruptured.counted;
        double dist = 0.0, released = 0.0, released_dist = 0.0;
        for (std::size_t e = 0; e < ruptured.place.size(); ++e) {
          const Vec3& x = ruptured.place[e];
          const double d = std::sqrt((x.x - c.x) * (x.x - c.x) + (x.y - c.y) * (x.y - c.y));
          dist += ruptured.weight[e] * d;
          released += ruptured.liquid[e];
          released_dist += ruptured.liquid[e] * d;
        }
        const double count = ruptured.total();
        const double rdist = !(count > 0) || !(rms > 0) ? nan : dist / count / rms;
        const double ldist = !(released > 0) || !(rms > 0) ? nan : released_dist / released / rms;
        shells_csv +=
            fmt::format("{},{},{},{},{},{},{},{},{},{}\n", f.time, sh[0], sh[1], sh[2], sh[3],
                        sh[4], k > 0 ? count : nan, rdist, k > 0 ? released : nan, ldist);
        if (f.time > t_rot + 1e-12 && f.time >= from - 1e-12) {
          for (std::size_t q = 0; q < 5; ++q) shell_sums[q] += sh[q];
          shell_frames += 1;
          if (k > 0) {
            rupture_count += count;
            rupture_time += f.time - previous.time;
            rupture_distance_sum += dist / std::max(rms, 1e-300);
            released_sum += released;
            release_distance_sum += released_dist / std::max(rms, 1e-300);
          }
        }
        previous = f;
      }
      if (k == 0) take_first_frame(f);
      const ReposeResult r = angle_of_repose(f.position, r_p, rot_sign, o.repose, up);
      angle[k] = r.angle;
      const bool in = f.time > t_rot + 1e-12 && f.time >= from - 1e-12 && std::isfinite(r.angle);
      if (in) {
        window.push_back(r.angle);
        const double central = angle_in_window(r, o.repose.bins, 0.2, 0.8);
        if (std::isfinite(central)) central_window.push_back(central);
        // the mean surface: each bin's height, bins counted from the upper end
        for (const auto& p : r.surface) {
          const int from_upper = r.upper_side > 0 ? o.repose.bins - 1 - p.bin : p.bin;
          if (from_upper < 0 || from_upper >= o.repose.bins) continue;
          const auto b = static_cast<std::size_t>(from_upper);
          profile_sum[b] += p.v;
          profile_sq[b] += p.v * p.v;
          profile_u[b] += p.u;
          profile_n[b] += 1.0;
        }
      }
      int fitted = 0;
      for (const auto& p : r.surface) fitted += p.fitted ? 1 : 0;
      csv += fmt::format("{},{},{},{},{},{},{}\n", f.time, r.angle, r.slope, r.intercept,
                         r.surface.size(), fitted, in ? 1 : 0);
      if (k + 1 == index.size()) last_surface = r;
    }
    write_text(out / "angle_of_repose.csv", csv);
    if (model.liquid.enabled) write_text(out / "liquid_shells.csv", shells_csv);
    std::string surf = fmt::format(
        "# surface points of the last frame (t = {} s); fit v = {} + {} u; u horizontal, v up [m]\n"
        "bin,u,v,fitted\n",
        t_last, last_surface.intercept, last_surface.slope);
    for (const auto& p : last_surface.surface)
      surf += fmt::format("{},{},{},{}\n", p.bin, p.u, p.v, p.fitted ? 1 : 0);
    write_text(out / "surface.csv", surf);
    std::string prof = fmt::format(
        "# the mean bed surface over the mean window ({} frames from t = {} s): per bin, counted "
        "from the upper end, the mean horizontal position u and height v of its surface point "
        "and the std of v [m]; bins split each frame's horizontal extent\n"
        "bin_from_upper,fraction_from_upper,u,v,v_std,frames\n",
        window.size(), from);
    for (std::size_t b = 0; b < profile_bins; ++b) {
      const double n = profile_n[b];
      const double mv = n > 0 ? profile_sum[b] / n : nan;
      const double sv = n > 1 ? std::sqrt(std::max(0.0, profile_sq[b] / n - mv * mv)) : nan;
      prof += fmt::format("{},{},{},{},{},{}\n", b,
                          (static_cast<double>(b) + 0.5) / static_cast<double>(profile_bins),
                          n > 0 ? profile_u[b] / n : nan, mv, sv, n);
    }
    write_text(out / "surface_profile.csv", prof);
    res.angle_mean = mean_of(window);
    res.angle_std = std_of(window);
    const double span = t_last - t_rot;
    if (span < o.mean_window - 1e-9)
      note(fmt::format(
          "the run has only {:.3g} s after the drum started (t_rot = {} s), less than "
          "analysis.mean_window = {} s: the angle's mean and std are over those {:.3g} "
          "s ({} frames), start-up transient included",
          std::max(span, 0.0), t_rot, o.mean_window, std::max(span, 0.0), window.size()));
    if (window.empty()) note("no frame after the drum started: the angle of repose has no mean");
  }
  const double mean_from = std::max(t_last - o.mean_window, t_rot);

  // --- 2. coarse-grained maps over the map window (a drum)
  const double w = o.cg_width * r_p;
  const double length = model.drum.enabled ? model.drum.length : 0.0;
  Maps maps;
  Vec3 map_centre{0.0, 0.0, 0.0};
  double liquid_in_window = 0.0;
  if (drum) {
    const double t_end = o.map_end > 0.0 ? std::min(o.map_end, t_last) : t_last;
    std::vector<std::size_t> sel;
    for (std::size_t k = 0; k < index.size(); ++k)
      if (index[k].time <= t_end + 1e-9 && index[k].time > t_end - o.map_window + 1e-9)
        sel.push_back(k);
    if (sel.empty()) {
      std::size_t best = 0;
      for (std::size_t k = 0; k < index.size(); ++k)
        if (std::fabs(index[k].time - t_end) < std::fabs(index[best].time - t_end)) best = k;
      sel.push_back(best);
    }
    if (sel.size() < 2 && index.size() > 1)
      note(fmt::format("the map window (analysis.map_window = {} s) holds {} frame(s)",
                       o.map_window, sel.size()));
    std::vector<Frame> fs_sel;
    fs_sel.reserve(sel.size());
    for (auto k : sel) fs_sel.push_back(frames.read(k));
    const double L = length;
    const MapGrid grid =
        MapGrid::around_drum(model.drum.radius, o.cell_size, o.cg_cutoff * w, 0.5 * L);
    MapAccumulator acc(grid, w, o.cg_cutoff, L);
    for (std::size_t s = 0; s < fs_sel.size(); ++s) {
      const Frame& f = fs_sel[s];
      map_centre = map_centre + (1.0 / static_cast<double>(fs_sel.size())) * bed_centre(f.position);
      if (model.liquid.enabled && s > 0 && sel[s] == sel[s - 1] + 1) {
        const RuptureEvents e = ruptures_between(fs_sel[s - 1], f);
        acc.add_events(e.place, e.weight, e.liquid, f.time - fs_sel[s - 1].time);
      }
      const bool last = s + 1 == fs_sel.size();
      const ParticleAnalysis a =
          particle_analysis(f.position, f.velocity, f.drum_angular_velocity, r_p,
                            o.temperature_radius, o.strain_radius, last);
      acc.add_frame(f.position, f.radius, a.flow_velocity, a.flow_speed, f.liquid, a.strain_rate,
                    f.time);
      if (last) acc.set_temperature(f.position, a.granular_temperature, f.time);
      for (double v : f.liquid) liquid_in_window += v;
    }
    liquid_in_window /= static_cast<double>(fs_sel.size());
    maps = acc.finish(o.map_min_solid_fraction);
    write_vti((out / "maps.vti").string(), maps);
    write_map_csv((out / "maps.csv").string(), maps);
    say(fmt::format("maps: {} x {} nodes of {} mm, {} frames t = {} ... {} s", grid.nx, grid.ny,
                    1e3 * grid.h, maps.frames, maps.time_from, maps.time_to));
  }

  // --- 3. bridge-volume PDF
  const double v_max = model.liquid.v_max(r_p);
  nlohmann::ordered_json bridges_json;
  if (!model.liquid.enabled) {
    note("a dry run: no bridge-volume PDF");
  } else {
    std::vector<std::size_t> sel;
    if (!o.pdf_times.empty()) {
      for (double t : o.pdf_times) {
        std::size_t best = 0;
        for (std::size_t k = 0; k < index.size(); ++k)
          if (std::fabs(index[k].time - t) < std::fabs(index[best].time - t)) best = k;
        if (std::find(sel.begin(), sel.end(), best) == sel.end()) sel.push_back(best);
      }
      std::sort(sel.begin(), sel.end());
    } else {
      const double from = std::max(t_last - o.pdf_window, t_rot);
      const auto stride = static_cast<std::size_t>(std::max(1, o.pdf_stride));
      for (std::size_t k = index.size(); k-- > 0;) {
        if (index[k].time < from - 1e-12 || (model.drum.enabled && index[k].time <= t_rot)) break;
        if ((index.size() - 1 - k) % stride == 0) sel.push_back(k);
      }
      if (sel.empty()) sel.push_back(index.size() - 1);
      std::reverse(sel.begin(), sel.end());
    }
    std::vector<double> volumes;
    double wall_count = 0, sum_b = 0, sum_liquid = 0;
    for (auto k : sel) {
      const Frame f = frames.read(k);
      for (std::size_t b = 0; b < f.bridge_volume.size(); ++b) {
        const bool wall = frame_is_wall(f.bridge_b[b]);
        wall_count += wall ? 1.0 : 0.0;
        sum_b += f.bridge_volume[b];
        if (!wall || o.pdf_wall_bridges) volumes.push_back(f.bridge_volume[b]);
      }
      for (double v : f.liquid) sum_liquid += v;
    }
    const double nf = static_cast<double>(sel.size());
    bridges_json["frames_pooled"] = sel.size();
    bridges_json["pooled_from"] = index[sel.front()].time;
    bridges_json["pooled_to"] = index[sel.back()].time;
    bridges_json["wall_bridges_in_pdf"] = o.pdf_wall_bridges;
    bridges_json["v_max"] = v_max;
    bridges_json["bridges_in_pdf_per_frame"] = static_cast<double>(volumes.size()) / nf;
    bridges_json["wall_bridges_per_frame"] = wall_count / nf;
    bridges_json["liquid_in_bridges_fraction"] = sum_liquid > 0 ? sum_b / sum_liquid : nan;
    if (volumes.empty()) {
      note("no bridges in the frames pooled for the PDF");
    } else {
      std::vector<double> sorted = volumes;
      std::sort(sorted.begin(), sorted.end());
      const double vmin = sorted.front(), vmaxo = sorted.back();
      double at_max = 0;
      for (double v : volumes) at_max += v >= v_max * (1.0 - 1e-6) ? 1.0 : 0.0;
      bridges_json["mean_volume"] = mean_of(volumes);
      bridges_json["mean_volume_over_vmax"] = mean_of(volumes) / v_max;
      bridges_json["median_volume_over_vmax"] = sorted[sorted.size() / 2] / v_max;
      bridges_json["std_volume_over_vmax"] = std_of(volumes) / v_max;
      bridges_json["min_volume"] = vmin;
      bridges_json["max_volume"] = vmaxo;
      bridges_json["fraction_at_vmax"] = at_max / static_cast<double>(volumes.size());
      const Histogram lin =
          density_histogram(volumes, linear_edges(0.0, std::max(v_max, vmaxo), o.pdf_bins));
      // Frames of float32 hold a volume below its least subnormal (1.4e-45 m^3; C_D = 1 makes
      // such bridges) as 0: it counts in the linear PDF's first bin and in zero_volume_fraction,
      // but has no place on the log axis, whose PDF is that of the positive volumes.
      const auto positive = std::upper_bound(sorted.begin(), sorted.end(), 0.0);
      bridges_json["zero_volume_fraction"] =
          static_cast<double>(positive - sorted.begin()) / static_cast<double>(sorted.size());
      const std::span<const double> logged(positive, sorted.end());
      const double lo = (logged.empty() ? v_max : logged.front()) * (1.0 - 1e-9),
                   hi = std::max(v_max, vmaxo) * (1.0 + 1e-9);
      const Histogram lg =
          density_histogram(logged, log_edges(lo, std::max(hi, lo * 1.0001), o.pdf_bins));
      write_text(out / "bridge_pdf.csv", pdf_csv(lin, v_max, "linear bins"));
      write_text(out / "bridge_pdf_log.csv", pdf_csv(lg, v_max, "log bins"));
      bridges_json["pdf_integral_linear"] = lin.integral();
      bridges_json["pdf_integral_log"] = lg.integral();
      say(fmt::format("bridge PDF: {} volumes from {} frames", volumes.size(), sel.size()));
    }
  }

  // --- 4. time series and run.json
  const Table ts = read_csv(dir / "timeseries.csv");
  double liquid_error_max = nan;
  nlohmann::ordered_json means;
  if (ts.rows.empty()) {
    note("timeseries.csv is missing or empty");
  } else {
    const int ct = ts.column("time");
    if (const int ce = ts.column("liquid_error"); ce >= 0) {
      liquid_error_max = 0.0;
      for (const auto& r : ts.rows)
        liquid_error_max = std::max(liquid_error_max, std::fabs(r[static_cast<std::size_t>(ce)]));
    }
    for (const char* name : {"kinetic_energy", "contacts", "wall_contacts", "bridges",
                             "empty_contacts", "bridge_volume", "film_volume"}) {
      const int c = ts.column(name);
      if (c < 0 || ct < 0) continue;
      std::vector<double> v;
      for (const auto& r : ts.rows)
        if (r[static_cast<std::size_t>(ct)] >= mean_from - 1e-12)
          v.push_back(r[static_cast<std::size_t>(c)]);
      means[name] = mean_of(v);
    }
  }
  nlohmann::json run_json;
  if (fs::exists(dir / "run.json")) {
    try {
      std::ifstream in(dir / "run.json");
      run_json = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
      note(fmt::format("run.json cannot be read ({}): no run time in the summary", e.what()));
    }
  } else {
    note(
        "run.json is missing (the run is still going, or stopped before its end): no run time in "
        "the summary");
  }
  auto run_value = [&](const char* key) {
    return run_json.is_object() && run_json.contains(key) && run_json[key].is_number()
               ? run_json[key].get<double>()
               : nan;
  };

  // --- 4b. a layer flow (periodic along the flow x: a chute): depth profiles and the bulk
  // numbers (analysis/depth_profile.hpp), and the steadiness criterion at the run's last row
  nlohmann::ordered_json layer_flow;
  auto lf_measure = [&](const std::string& key, double value, const std::string& why_not) {
    measure(layer_flow, "layer_flow", key, value, why_not, note);
  };
  const bool steady_enabled = config.get_bool("steady.enabled");
  if (scene == SceneKind::LayerFlow) {
    say("layer flow: depth profiles");
    const FixedParticles base = fixed_particles(config);
    const std::vector<bool>& fixed = base.fixed;
    double y_base = base.top;
    const double r_base = base.radius;
    const double density = config.get_float("particles.density");
    const double lx = model.periodic.length[0];
    // (profiles need the area across: periodic along z too)
    const double lz = model.periodic.periodic[2] ? model.periodic.length[2] : 0.0;
    const double r = r_p > 0 ? r_p : model.derived.particle_radius;
    if (!std::isfinite(y_base)) y_base = 0.0;  // (no base: heights from y = 0)
    std::string flow_csv =
        "# the free particles' bulk numbers per frame: depth-averaged velocity U = sum m v_x / "
        "sum m [m/s], flow height h = 2 (<y>_m - y_base) [m] above the base's top y_base, mass "
        "flow rate per unit width Q = sum m v_x / L_x [kg/(m s)], kinetic energy [J]\n"
        "time,depth_averaged_velocity,flow_height,mass_flow_rate,kinetic_energy\n";
    const double from = std::max(t_last - o.mean_window, index.front().time);
    std::vector<Frame> window;
    std::vector<double> u_w, h_w, q_w;
    double y_top = y_base;
    for (std::size_t k = 0; k < index.size(); ++k) {
      Frame f = frames.read(k);
      const FlowNumbers fn = flow_numbers(f, fixed, density, y_base, lx);
      flow_csv += fmt::format("{},{},{},{},{}\n", fn.time, fn.depth_averaged_velocity,
                              fn.flow_height, fn.mass_flow_rate, fn.kinetic_energy);
      if (f.time >= from - 1e-12) {
        u_w.push_back(fn.depth_averaged_velocity);
        h_w.push_back(fn.flow_height);
        q_w.push_back(fn.mass_flow_rate);
        for (std::size_t i = 0; i < f.size(); ++i)
          y_top = std::max(y_top, f.position[i].y + f.radius[i]);
        window.push_back(std::move(f));
      }
    }
    write_text(out / "layer_flow.csv", flow_csv);
    const double h_mean = mean_of(h_w);
    const double u_mean = mean_of(u_w);
    double surface_u = nan, phi_bulk = nan, z_bulk = nan;
    std::size_t profile_frames = window.size();
    if (lz > 0.0) {
      const double w_cg = o.cg_width * r;
      DepthProfileAccumulator acc(
          y_base - 2.0 * r_base, y_top + 3.0 * w_cg, 0.25 * r, w_cg, o.cg_cutoff, lx, lz, density,
          fixed,
          window.empty() ? 0.0 : frame_contact_tolerance(window.back(), frames.value_bytes()));
      for (const Frame& f : window) acc.add_frame(f);
      const DepthProfile p = acc.result();
      profile_frames = p.frames;
      std::string csv = fmt::format(
          "# depth profiles over {} frames from t = {} s, coarse-grained across x and z with a "
          "Gaussian in y of width {} m (cut at {} widths); y_over_d: height above the base's top "
          "y_base = {} m in particle diameters; velocities [m/s], temperature [m^2/s^2], liquid "
          "per particle [m^3], coordination number: the particles (free or fixed) a free one "
          "touches\n"
          "y,y_over_d,solid_fraction,velocity_x,velocity_y,temperature,liquid_per_particle,"
          "bridges_per_particle,coordination_number\n",
          p.frames, from, w_cg, o.cg_cutoff, y_base);
      double phi_sum = 0.0, phi_n = 0.0, z_sum = 0.0, z_n = 0.0;
      for (std::size_t k = 0; k < p.solid_fraction.size(); ++k) {
        const double yk = p.y(k);
        csv += fmt::format("{},{},{},{},{},{},{},{},{}\n", yk, (yk - y_base) / (2.0 * r),
                           p.solid_fraction[k], p.velocity_x[k], p.velocity_y[k], p.temperature[k],
                           p.liquid_per_particle[k], p.bridges_per_particle[k],
                           p.coordination_number[k]);
        // the bulk: the middle half of the flow height
        if (yk > y_base + 0.25 * h_mean && yk < y_base + 0.75 * h_mean) {
          phi_sum += p.solid_fraction[k];
          phi_n += 1.0;
          if (std::isfinite(p.coordination_number[k])) {
            z_sum += p.coordination_number[k];
            z_n += 1.0;
          }
        }
        if (yk <= y_base + h_mean && std::isfinite(p.velocity_x[k])) surface_u = p.velocity_x[k];
      }
      write_text(out / "depth_profile.csv", csv);
      phi_bulk = phi_n > 0 ? phi_sum / phi_n : nan;
      z_bulk = z_n > 0 ? z_sum / z_n : nan;
    }
    layer_flow["window"] = {from, t_last};
    layer_flow["frames"] = profile_frames;
    layer_flow["base_top"] = y_base;
    const std::string no_frames =
        fmt::format("no frame in the window {:.4g}-{:.4g} s (analysis.mean_window = {} s)", from,
                    t_last, o.mean_window);
    const std::string one_frame = fmt::format(
        "{} frame in the window {:.4g}-{:.4g} s (analysis.mean_window = {} s): no spread",
        u_w.size(), from, t_last, o.mean_window);
    const std::string no_profiles = fmt::format(
        "the depth profiles need the flow's area across it: the domain is not periodic along z "
        "(domain.periodic = \"{}\")",
        model.periodic.axes());
    const std::string no_height =
        fmt::format("the flow height {:.4g} m is not above the base's top", h_mean);
    lf_measure("depth_averaged_velocity", u_mean, no_frames);
    lf_measure("depth_averaged_velocity_std", u_w.size() > 1 ? std_of(u_w) : nan,
               u_w.empty() ? no_frames : one_frame);
    lf_measure("flow_height", h_mean, no_frames);
    lf_measure("flow_height_over_d", h_mean / (2.0 * r), no_frames);
    lf_measure("mass_flow_rate", mean_of(q_w), no_frames);
    lf_measure("mass_flow_rate_std", q_w.size() > 1 ? std_of(q_w) : nan,
               q_w.empty() ? no_frames : one_frame);
    const std::string no_bulk =
        lz > 0.0 ? (u_w.empty() ? no_frames
                                : fmt::format("no profile bin lies in the middle half of the flow "
                                              "height {:.4g} m above the base's top",
                                              h_mean))
                 : no_profiles;
    lf_measure("surface_velocity", surface_u,
               lz > 0.0 ? (u_w.empty() ? no_frames
                                       : fmt::format("no profile bin with particles lies below "
                                                     "the flow height {:.4g} m",
                                                     h_mean))
                        : no_profiles);
    lf_measure("bulk_solid_fraction", phi_bulk, no_bulk);
    lf_measure("bulk_coordination_number", z_bulk, no_bulk);
    lf_measure("froude", h_mean > 0 ? u_mean / std::sqrt(norm(model.gravity) * h_mean) : nan,
               u_w.empty() ? no_frames
               : norm(model.gravity) > 0
                   ? no_height
                   : std::string("there is no gravity (simulation.gravity = 0)"));
    {
      // the steadiness criterion (run/steady.hpp) on timeseries.csv's rows, as the run takes it
      nlohmann::ordered_json st;
      const SteadyCriterion sc{config.get_float("steady.window"),
                               config.get_float("steady.tolerance"),
                               config.get_float("steady.min_time")};
      st["enabled"] = steady_enabled;
      st["window"] = sc.window;
      st["tolerance"] = sc.tolerance;
      st["min_time"] = sc.min_time;
      const Table ts_steady = read_csv(dir / "timeseries.csv");
      const int ct = ts_steady.column("time"), cu = ts_steady.column("depth_averaged_velocity");
      std::vector<double> tt, uu;
      if (ct >= 0 && cu >= 0)
        for (const auto& row : ts_steady.rows) {
          tt.push_back(row[static_cast<std::size_t>(ct)]);
          uu.push_back(row[static_cast<std::size_t>(cu)]);
        }
      const SteadyCheck check = steady_at_end(tt, uu, sc);
      const std::string why =
          cu < 0 ? std::string(
                       "timeseries.csv has no depth_averaged_velocity column (a run of an older "
                       "build)")
          : tt.empty() ? std::string("timeseries.csv has no rows")
          : !check.taken
              ? fmt::format(
                    "the criterion cannot be taken at the last row (t = {} s): it needs t >= "
                    "steady.min_time = {} s and rows over a whole steady.window = {} s ({} "
                    "rows, at least 3)",
                    tt.back(), sc.min_time, sc.window, check.rows)
              : std::string();
      measure(st, "layer_flow.steady", "relative_change", check.taken ? check.relative_change : nan,
              why, note);
      st["steady"] = check.steady;
      layer_flow["steady"] = st;
      if (steady_enabled && check.taken)
        note(fmt::format(
            "layer flow: {} by steady.*: the depth-averaged velocity changed by {:.3g} % over the "
            "last {} s (steady.tolerance {:.3g} %)",
            check.steady ? "steady" : "not steady", 100.0 * check.relative_change, sc.window,
            100.0 * sc.tolerance));
    }
    res.scene_line = fmt::format(
        "layer flow: U = {:.4g} m/s, h = {:.3g} d, Q = {:.4g} kg/(m s), bulk solid fraction "
        "{:.3f}",
        u_mean, h_mean / (2.0 * r), mean_of(q_w), phi_bulk);
    if (!steady_enabled && u_w.size() > 1 &&
        std::fabs(u_w.back() - u_w.front()) > 0.05 * std::fabs(u_mean))
      note(fmt::format(
          "layer flow: the depth-averaged velocity changed from {:.4g} to {:.4g} m/s over the "
          "window: the flow is not steady yet (a longer run, or an angle nearer the onset)",
          u_w.front(), u_w.back()));
  }

  // --- 4b'. a heap (pouring, not periodic along x): its angle per frame
  nlohmann::ordered_json heap;
  if (scene == SceneKind::Heap) {
    say("heap: angle of repose");
    const FixedParticles base = fixed_particles(config);
    const std::vector<bool>& fixed = base.fixed;
    const double y_base = std::isfinite(base.top) ? base.top : 0.0;
    const double ring = 2.0 * model.derived.particle_radius;
    std::string csv =
        "# the heap's angle of repose per frame (analysis/heap.hpp): the surface in rings of one "
        "diameter around its axis (the mean over its sectors of the top of their stacks), the "
        "heap's edge (radius) where that falls to one bead layer, the line through the flank "
        "from 20 % of the radius to the edge; height above the base's top and radius [m]\n"
        "time,angle,height,radius,rings_fitted,points_fitted\n";
    const double from = std::max(t_last - o.mean_window, index.front().time);
    std::vector<double> angles;
    std::size_t in_window = 0;
    HeapResult last;
    for (std::size_t k = 0; k < index.size(); ++k) {
      const Frame f = frames.read(k);
      const HeapResult h = heap_angle(f.id, f.position, f.radius, fixed, y_base, ring);
      csv += fmt::format("{},{},{},{},{},{}\n", f.time, h.angle, h.height, h.radius, h.rings_fitted,
                         h.points_fitted);
      if (f.time >= from - 1e-12) {
        ++in_window;
        if (std::isfinite(h.angle)) angles.push_back(h.angle);
      }
      last = h;
    }
    write_text(out / "heap.csv", csv);
    heap["window"] = {from, t_last};
    const std::string no_angle = fmt::format(
        "none of the {} frames in the window {:.4g}-{:.4g} s (analysis.mean_window = {} s) has a "
        "heap's flank to fit (at least 3 rings of one diameter from 20 % of its radius to its "
        "edge, where the surface falls to one bead layer; the last frame's edge lies {:.3g} d "
        "from the axis: {})",
        in_window, from, t_last, o.mean_window, last.radius / ring,
        last.radius < 3.0 * ring ? "no heap stands, the beads spread into a layer"
                                 : "too few surface points");
    auto hp_measure = [&](const std::string& key, double value, const std::string& why_not) {
      measure(heap, "heap", key, value, why_not, note);
    };
    hp_measure("angle_mean", mean_of(angles), no_angle);
    hp_measure("angle_std", angles.size() > 1 ? std_of(angles) : nan,
               angles.empty()
                   ? no_angle
                   : fmt::format("one frame of the window {:.4g}-{:.4g} s has a heap angle: no "
                                 "spread",
                                 from, t_last));
    heap["height"] = last.height;
    heap["height_over_d"] = last.height / ring;
    heap["radius"] = last.radius;
    heap["radius_over_d"] = last.radius / ring;
    heap["rings_fitted"] = last.rings_fitted;
    heap["method"] = {{"ring_width", ring}, {"fit_from", 0.2}, {"edge_height_over_d", 1.0}};
    res.scene_line =
        fmt::format("heap: angle {:.2f} +- {:.2f} deg, height {:.3g} m, radius {:.3g} m",
                    mean_of(angles), std_of(angles), last.height, last.radius);
  }

  // --- 4c. a silo: the discharge through its outlet (outflow.csv), the mass flow rate against
  // time in bins of ten output intervals, and its mean and std over the mean window
  nlohmann::ordered_json discharge;
  if (scene == SceneKind::Silo) {
    const double bin = 10.0 * model.output.interval;
    const double t0 = index.front().time;
    const double from = std::max(t_last - o.mean_window, t0);
    discharge["window"] = {from, t_last};
    discharge["bin"] = bin;
    auto ds_measure = [&](const std::string& key, double value, const std::string& why_not) {
      measure(discharge, "discharge", key, value, why_not, note);
    };
    if (!model.outflow.enabled || !fs::exists(dir / "outflow.csv")) {
      const std::string why =
          model.outflow.enabled
              ? std::string("the run has no outflow.csv (it stopped before its first step?)")
              : std::string(
                    "the case has no outlet box (outflow.enabled = false): no particle is "
                    "counted leaving");
      for (const char* key : {"mass_flow_rate", "mass_flow_rate_std", "mass_out", "particles_out"})
        ds_measure(key, nan, why);
      res.scene_line = "silo: no discharge (" + why + ")";
    } else {
      const Table t = read_csv(dir / "outflow.csv");
      const int ct = t.column("time"), cm = t.column("mass"), cl = t.column("liquid");
      const auto bins = static_cast<std::size_t>(std::max(1.0, std::ceil((t_last - t0) / bin)));
      std::vector<double> mass(bins, 0.0), liquid(bins, 0.0), count(bins, 0.0);
      if (ct >= 0 && cm >= 0)
        for (const auto& row : t.rows) {
          const double tt = row[static_cast<std::size_t>(ct)];
          if (!(tt >= t0) || tt > t_last) continue;
          const auto k = std::min(bins - 1, static_cast<std::size_t>((tt - t0) / bin));
          mass[k] += row[static_cast<std::size_t>(cm)];
          if (cl >= 0) liquid[k] += row[static_cast<std::size_t>(cl)];
          count[k] += 1.0;
        }
      std::string csv = fmt::format(
          "# discharge through the outlet in bins of {} s: mass flow rate [kg/s], liquid flow "
          "rate [m^3/s], particles per second\n"
          "time,mass_flow_rate,liquid_flow_rate,particles_per_second\n",
          bin);
      std::vector<double> rates;
      for (std::size_t k = 0; k < bins; ++k) {
        const double b0 = t0 + static_cast<double>(k) * bin, b1 = std::min(t_last, b0 + bin);
        const double width = b1 - b0;
        if (!(width > 0)) continue;
        csv += fmt::format("{},{},{},{}\n", 0.5 * (b0 + b1), mass[k] / width, liquid[k] / width,
                           count[k] / width);
        if (b0 >= from - 1e-12 && width > 0.5 * bin) rates.push_back(mass[k] / width);
      }
      write_text(out / "discharge.csv", csv);
      double total = 0.0;
      for (const double m : mass) total += m;
      const std::string no_bin = fmt::format(
          "the discharge window {:.4g} s ({:.4g}-{:.4g} s: analysis.mean_window = {} s, or the "
          "whole run) holds no whole bin of {:.4g} s (ten output intervals)",
          t_last - from, from, t_last, o.mean_window, bin);
      ds_measure("mass_flow_rate", mean_of(rates), no_bin);
      ds_measure("mass_flow_rate_std", rates.size() > 1 ? std_of(rates) : nan,
                 rates.empty() ? no_bin
                               : fmt::format("the discharge window {:.4g} s ({:.4g}-{:.4g} s) "
                                             "holds one bin of {:.4g} s: no spread",
                                             t_last - from, from, t_last, bin));
      discharge["mass_out"] = total;
      discharge["particles_out"] = static_cast<double>(t.rows.size());
      // bins of the window no particle left through: a clog (with reinsertion it lasts)
      double empty_bins = 0.0;
      for (std::size_t k = 0; k < bins; ++k) {
        const double b0 = t0 + static_cast<double>(k) * bin, b1 = std::min(t_last, b0 + bin);
        if (b0 >= from - 1e-12 && b1 - b0 > 0.5 * bin && count[k] == 0.0) empty_bins += 1.0;
      }
      discharge["empty_bins"] = empty_bins;
      discharge["bins_in_window"] = static_cast<double>(rates.size());
      res.scene_line = fmt::format("discharge: {:.4g} +- {:.2g} kg/s over {:.3g}-{:.3g} s",
                                   mean_of(rates), std_of(rates), from, t_last);
    }
  }
  if (scene == SceneKind::Silo) {
    // the orifice and the bulk above it (analysis/discharge.hpp): Beverloo's D_o and rho_b
    const Wall* orifice = nullptr;
    for (const Wall& wl : model.walls)
      if (wl.shape == WallShape::Orifice) {
        orifice = &wl;
        break;
      }
    auto ds_measure = [&](const std::string& key, double value, const std::string& why_not) {
      measure(discharge, "discharge", key, value, why_not, note);
    };
    const double d_mean = 2.0 * r_p;
    const double from = std::max(t_last - o.mean_window, index.front().time);
    const std::string no_orifice =
        "the silo has no wall of type \"orifice\": the bulk is measured above an orifice";
    double phi = nan, phi_std = nan, in_region = nan;
    std::string why = no_orifice;
    if (orifice) {
      discharge["orifice_diameter"] = 2.0 * orifice->radius;
      discharge["orifice_diameter_over_d"] = 2.0 * orifice->radius / d_mean;
      const Vec3 axis = dot(orifice->normal, up) < 0.0 ? -1.0 * orifice->normal : orifice->normal;
      const ColumnRegion region = silo_bulk_region(orifice->point, axis, d_mean);
      discharge["bulk_region"] = {{"radius", region.radius},
                                  {"from", region.from},
                                  {"to", region.to},
                                  {"radius_over_d", region.radius / d_mean},
                                  {"from_over_d", region.from / d_mean},
                                  {"to_over_d", region.to / d_mean}};
      std::vector<double> phis, counts;
      for (std::size_t k = 0; k < index.size(); ++k) {
        if (index[k].time < from - 1e-12) continue;
        const Frame f = frames.read(k);
        const ColumnCount c = column_solid_fraction(f.position, f.radius, region);
        phis.push_back(c.solid_fraction);
        counts.push_back(static_cast<double>(c.particles));
      }
      phi = mean_of(phis);
      phi_std = phis.size() > 1 ? std_of(phis) : nan;
      in_region = mean_of(counts);
      why = phis.empty() ? fmt::format("no frame in the window {:.4g}-{:.4g} s", from, t_last)
            : in_region > 0.0
                ? std::string()
                : fmt::format(
                      "no particle in the bulk region (radius {:.3g} m, {:.3g}-{:.3g} m "
                      "above the orifice) in the window {:.4g}-{:.4g} s: the fill is "
                      "lower",
                      region.radius, region.from, region.to, from, t_last);
      if (!(in_region > 0.0)) phi = nan;
    } else {
      ds_measure("orifice_diameter", nan, no_orifice);
    }
    ds_measure("bulk_solid_fraction", phi, why);
    ds_measure("bulk_solid_fraction_std", std::isfinite(phi) ? phi_std : nan,
               why.empty() ? std::string("one frame in the window: no spread") : why);
    ds_measure("bulk_density", phi * config.get_float("particles.density"), why);
    if (std::isfinite(in_region)) discharge["bulk_particles"] = in_region;
  }
  if (scene == SceneKind::Generic) {
    note(fmt::format(
        "the run is none of the scenes with their own measures (drum, layer flow, silo, heap: "
        "{}): the summary has the common numbers only",
        scene_reason(config)));
    res.scene_line = "generic scene: no scene measures";
  }

  // --- 5. summary.json
  const MapField* liq_map = maps.find("liquid");
  double liquid_map_integral = 0.0;
  if (liq_map)
    for (double v : liq_map->data) liquid_map_integral += v;
  liquid_map_integral *= maps.grid.h * maps.grid.h * (model.drum.enabled ? length : 1.0);
  const MapField* speed_map = maps.find("flow_speed");
  double max_speed = 0.0;
  if (speed_map)
    for (double v : speed_map->data)
      if (std::isfinite(v)) max_speed = std::max(max_speed, v);

  nlohmann::ordered_json j;
  // the build of this analysis; the run's: run_commit
  j["wetdem_version"] = build_version();
  j["wetdem_commit"] = build_commit();
  j["run_directory"] = run_directory_text(dir);
  j["scene"] = scene_name(scene);
  j["scene_reason"] = scene_reason(config);
  nlohmann::ordered_json cs;
  cs["particles"] = particles;
  cs["particle_radius"] = r_p;
  cs["particle_density"] = config.get_float("particles.density");
  cs["time_step"] = model.dt;
  cs["end_time"] = model.end_time;
  cs["drum"] = model.drum.enabled;
  if (model.drum.enabled) {
    cs["drum_diameter"] = 2.0 * model.drum.radius;
    cs["drum_length"] = model.drum.length;
    cs["drum_rpm"] = config.get_float("drum.rpm");
    cs["rotation_start"] = model.drum.rotation_start;
    cs["cylinder_bridges"] = config.get_bool("drum.cylinder_bridges");
    cs["bridge_force_factor"] = config.get_float("drum.bridge_force_factor");
  }
  cs["friction_particle_particle"] = config.get_float("particle_particle.friction_static");
  cs["friction_particle_wall"] = config.get_float("particle_wall.friction_static");
  cs["liquid"] = model.liquid.enabled;
  if (model.liquid.enabled) {
    cs["liquid_total_volume"] = config.get_float("liquid.total_volume");
    cs["surface_tension"] = model.liquid.surface_tension;
    cs["contact_angle_deg"] = config.get_float("liquid.contact_angle");
    cs["beta"] = model.liquid.beta;
    cs["v_max"] = v_max;
    cs["migration_rule"] = model.liquid.migration_rule;
    cs["distribution_coefficient"] = model.liquid.migration.distribution_coefficient;
    cs["count_empty_contacts"] = model.liquid.migration.count_empty_contacts;
  }
  j["case"] = cs;
  if (drum) j["froude"] = model.derived.froude;
  j["bond"] = model.liquid.enabled ? model.derived.bond : 0.0;
  j["capillary_force_max"] = model.liquid.enabled ? model.derived.capillary_force_max : 0.0;
  j["capillary_number"] = model.derived.capillary_number;
  j["frames"] = index.size();
  j["time_first"] = index.front().time;
  j["time_last"] = t_last;
  if (drum) {
    j["angle_of_repose_mean"] = res.angle_mean;
    if (!std::isfinite(res.angle_mean))
      j["angle_of_repose_mean_note"] =
          fmt::format("no frame after the drum started (t_rot = {} s) has a surface to fit", t_rot);
    j["angle_of_repose_std"] = res.angle_std;
    j["angle_of_repose_last"] = angle.back();
    j["angle_of_repose_central_mean"] = mean_of(central_window);
    j["angle_of_repose_central_std"] = std_of(central_window);
    j["angle_of_repose_window"] = {mean_from, t_last};
    j["angle_of_repose_method"] = {{"bins", o.repose.bins},
                                   {"fit_from", o.repose.fit_from},
                                   {"fit_to", o.repose.fit_to},
                                   {"max_gap_radii", o.repose.max_gap}};
  }
  if (drum) {
    // the liquid's migration as numbers (analysis/migration.hpp)
    nlohmann::ordered_json mg;
    mg["bed_centre"] = {map_centre.x, map_centre.y};
    const double slope = std::isfinite(res.angle_mean)
                             ? last_surface.upper_side * std::tan(radians(res.angle_mean))
                             : 0.0;
    const Vec3 h = cross(up, Vec3{0.0, 0.0, 1.0});
    Vec3 normal = up - slope * h;
    normal = (1.0 / norm(normal)) * normal;
    mg["flowing_layer_depth"] = flowing_layer_depth(maps, map_centre, normal, 0.25, 0.2);
    mg["temperature_lower_half"] = lower_half_mean(maps, "granular_temperature", map_centre, up);
    mg["strain_rate_distance"] = weighted_distance(maps, "strain_rate", map_centre);
    mg["temperature_distance"] = weighted_distance(maps, "granular_temperature", map_centre);
    if (model.liquid.enabled) {
      std::vector<double> shells(5, nan);
      if (shell_frames > 0)
        for (std::size_t q = 0; q < 5; ++q) shells[q] = shell_sums[q] / shell_frames;
      mg["liquid_shells"] = shells;
      mg["core_liquid"] = shells[0];
      mg["outer_liquid"] = shells[4];
      mg["ruptures_per_second"] = rupture_time > 0 ? rupture_count / rupture_time : nan;
      // 1: the rupture measures count every rupture (the engine's counts); 0: only the bridges
      // seen in one frame and gone in the next
      mg["ruptures_counted_in_engine"] = ruptures_counted ? 1.0 : 0.0;
      mg["rupture_distance"] = rupture_count > 0 ? rupture_distance_sum / rupture_count : nan;
      mg["liquid_released_per_second"] = rupture_time > 0 ? released_sum / rupture_time : nan;
      mg["release_distance"] = released_sum > 0 ? release_distance_sum / released_sum : nan;
      mg["rupture_map_distance"] = weighted_distance(maps, "rupture_rate", map_centre);
      mg["release_map_distance"] = weighted_distance(maps, "liquid_release_rate", map_centre);
      mg["liquid_release_correlation"] =
          map_correlation(maps, "liquid_per_particle", "liquid_release_rate");
      mg["liquid_at_highest_release_rate"] = liquid_where_highest(maps, "liquid_release_rate", 0.1);
      mg["liquid_rupture_correlation"] =
          map_correlation(maps, "liquid_per_particle", "rupture_rate");
      mg["liquid_at_highest_strain_rate"] = liquid_where_highest(maps, "strain_rate", 0.1);
      mg["liquid_at_highest_rupture_rate"] = liquid_where_highest(maps, "rupture_rate", 0.1);
      mg["liquid_strain_correlation"] = map_correlation(maps, "liquid_per_particle", "strain_rate");
    }
    j["migration"] = mg;
  }
  if (!layer_flow.empty()) j["layer_flow"] = layer_flow;
  if (!discharge.empty()) j["discharge"] = discharge;
  if (!heap.empty()) j["heap"] = heap;
  j["liquid_error_max"] = liquid_error_max;
  // the loads on the walls over the mean window (walls.csv), every scene with walls
  const auto loads =
      wall_loads_summary(dir / "walls.csv", model, std::max(t_last - o.mean_window, t_rot));
  if (!loads.empty()) j["wall_loads"] = loads;
  j["means_over_window"] = means;
  j["bridges"] = bridges_json;
  if (drum)
    j["maps"] = {{"window", {maps.time_from, maps.time_to}},
                 {"frames", maps.frames},
                 {"cell_size", maps.grid.h},
                 {"cg_width", w},
                 {"temperature_time", maps.temperature_time},
                 {"flow_speed_max", max_speed},
                 {"liquid_map_integral", liquid_map_integral},
                 {"liquid_total_mean", liquid_in_window}};
  const double run_wall = run_value("wall_seconds");
  j["run_wall_seconds"] = run_wall;
  j["ns_per_particle_step"] = run_value("ns_per_particle_step");
  j["run_steps"] = run_value("steps");
  j["run_threads"] = run_value("threads");
  if (run_json.is_object() && run_json.contains("commit") && run_json["commit"].is_string())
    j["run_commit"] = run_json["commit"];
  // what ended the run (run.json of this build on): "end_time", "steady" or "signal", and when
  if (run_json.is_object() && run_json.contains("ended_by") && run_json["ended_by"].is_string()) {
    j["ended_by"] = run_json["ended_by"];
    j["ended_at"] = run_value("ended_at");
  }

  j["figures"] = nlohmann::json::array();
  j["notes"] = res.notes;
  write_text(dir / "summary.json", j.dump(2) + "\n");  // the figures script reads it

  // --- 6. figures
  std::vector<std::string> figures;
  const fs::path script = out / "figures.py";
  write_text(script, wetdem_figures_script);
  if (!ao.figures) {
    note(fmt::format("figures not drawn (--no-figures); draw them with: {} {} {}", ao.python,
                     script.string(), dir.string()));
  } else if (!fs::exists(ao.python) ||
             std::system((shell_quote(ao.python) + " -c 'import matplotlib, numpy' >/dev/null 2>&1")
                             .c_str()) != 0) {
    note(
        fmt::format("figures not drawn: {} with matplotlib and numpy was not found (Debian: apt "
                    "install python3-matplotlib); the data are written, draw them later with: "
                    "{} {} {}",
                    ao.python, ao.python, script.string(), dir.string()));
  } else {
    say("drawing figures");
    const std::string cmd = shell_quote(ao.python) + " " + shell_quote(script.string()) + " " +
                            shell_quote(dir.string()) + " 1>&2";
    if (std::system(cmd.c_str()) != 0) {
      note(fmt::format("the figures script failed; rerun it to see why: {} {} {}", ao.python,
                       script.string(), dir.string()));
    } else {
      res.figures_made = true;
      for (const auto& e : fs::directory_iterator(out / "figures"))
        if (e.path().extension() == ".png")
          figures.push_back("analysis/figures/" + e.path().filename().string());
      std::sort(figures.begin(), figures.end());
    }
  }
  j["figures"] = figures;
  res.seconds = std::chrono::duration<double>(clock::now() - t_start).count();
  j["analysis_seconds"] = res.seconds;
  j["analysis_fraction_of_run"] = run_wall > 0 ? res.seconds / run_wall : nan;
  j["notes"] = res.notes;
  write_text(dir / "summary.json", j.dump(2) + "\n");
  say(fmt::format("done in {:.1f} s{}; summary in {}", res.seconds,
                  run_wall > 0 ? fmt::format(" ({:.1f} % of the run's {:.0f} s)",
                                             100 * res.seconds / run_wall, run_wall)
                               : std::string(),
                  (dir / "summary.json").string()));
  return res;
}

}  // namespace wetdem
