// Gaussian coarse-grained 2D maps and their VTI/CSV files; the equations are in maps.hpp.
#include "wetdem/analysis/maps.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "wetdem/core/constants.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/io/vtu.hpp"

namespace wetdem {

MapGrid MapGrid::around_drum(double radius, double spacing, double reach, double z) {
  MapGrid g;
  g.h = spacing;
  const int half = static_cast<int>(std::ceil((radius + reach) / spacing)) + 1;
  g.nx = g.ny = 2 * half + 1;
  g.x0 = g.y0 = -spacing * half;
  g.z = z;
  return g;
}

const MapField* Maps::find(const std::string& name) const {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

MapAccumulator::MapAccumulator(const MapGrid& grid, double width, double cutoff, double length)
    : g_(grid), w_(width), cut_(cutoff * width), length_(length) {
  const std::size_t n = g_.nodes();
  for (auto* v : {&sw_, &svol_, &px_, &py_, &grx_, &gry_, &gpxx_, &gpxy_, &gpyx_, &gpyy_, &sspeed_,
                  &sliq_, &sstrain_, &swt_, &stemp_})
    v->assign(n, 0.0);
}

// Calls f(node, weight, d weight/dx, d weight/dy) for the nodes within the cut-off of x, with
// weights normalised so that h^2 sum weight = 1.
template <class F>
void MapAccumulator::spread(const Vec3& x, F&& f) const {
  const int i0 = std::max(0, static_cast<int>(std::ceil((x.x - cut_ - g_.x0) / g_.h)));
  const int i1 = std::min(g_.nx - 1, static_cast<int>(std::floor((x.x + cut_ - g_.x0) / g_.h)));
  const int j0 = std::max(0, static_cast<int>(std::ceil((x.y - cut_ - g_.y0) / g_.h)));
  const int j1 = std::min(g_.ny - 1, static_cast<int>(std::floor((x.y + cut_ - g_.y0) / g_.h)));
  if (i1 < i0 || j1 < j0) return;
  const double inv2w2 = 1.0 / (2.0 * w_ * w_), c2 = cut_ * cut_;
  // the Gaussian shifted down to 0 at the cut-off: continuous, so its analytic gradient is the
  // whole gradient (a plain cut Gaussian would miss the step at the cut-off: 5 % low at 3 w)
  const double floor_ = std::exp(-c2 * inv2w2);
  double s = 0.0;
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double dx = g_.x(i) - x.x, dy = g_.y(j) - x.y, r2 = dx * dx + dy * dy;
      if (r2 < c2) s += std::exp(-r2 * inv2w2) - floor_;
    }
  if (!(s > 0.0)) return;
  const double norm_ = 1.0 / (s * g_.h * g_.h), inv_w2 = 1.0 / (w_ * w_);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double dx = g_.x(i) - x.x, dy = g_.y(j) - x.y, r2 = dx * dx + dy * dy;
      if (r2 >= c2) continue;
      const double e = std::exp(-r2 * inv2w2) * norm_;
      const auto node = static_cast<std::size_t>(j) * static_cast<std::size_t>(g_.nx) +
                        static_cast<std::size_t>(i);
      f(node, e - floor_ * norm_, -dx * inv_w2 * e, -dy * inv_w2 * e);
    }
}

void MapAccumulator::add_frame(std::span<const Vec3> pos, std::span<const double> radii,
                               std::span<const Vec3> phi, std::span<const double> speed,
                               std::span<const double> liquid, std::span<const double> strain,
                               double time) {
  if (frames_ == 0) t0_ = time;
  t1_ = time;
  ++frames_;
  have_strain_ = have_strain_ || !strain.empty();
  for (std::size_t p = 0; p < pos.size(); ++p) {
    const double vol = 4.0 / 3.0 * pi * radii[p] * radii[p] * radii[p];
    const double q_strain = strain.empty() ? 0.0 : strain[p];
    spread(pos[p], [&](std::size_t k, double wt, double gx, double gy) {
      sw_[k] += wt;
      svol_[k] += vol * wt;
      px_[k] += vol * phi[p].x * wt;
      py_[k] += vol * phi[p].y * wt;
      grx_[k] += vol * gx;
      gry_[k] += vol * gy;
      gpxx_[k] += vol * phi[p].x * gx;
      gpxy_[k] += vol * phi[p].x * gy;
      gpyx_[k] += vol * phi[p].y * gx;
      gpyy_[k] += vol * phi[p].y * gy;
      sspeed_[k] += speed[p] * wt;
      sliq_[k] += liquid[p] * wt;
      sstrain_[k] += q_strain * wt;
    });
  }
}

void MapAccumulator::add_events(std::span<const Vec3> pos, std::span<const double> weight,
                                std::span<const double> liquid, double seconds) {
  if (sevents_.empty()) sevents_.assign(g_.nodes(), 0.0);
  if (!liquid.empty() && sreleased_.empty()) sreleased_.assign(g_.nodes(), 0.0);
  for (std::size_t e = 0; e < pos.size(); ++e) {
    const double c = weight.empty() ? 1.0 : weight[e];
    const double v = liquid.empty() ? 0.0 : liquid[e];
    spread(pos[e], [&](std::size_t k, double wt, double, double) {
      sevents_[k] += c * wt;
      if (!liquid.empty()) sreleased_[k] += v * wt;
    });
  }
  event_seconds_ += seconds;
}

void MapAccumulator::set_temperature(std::span<const Vec3> pos, std::span<const double> temp,
                                     double time) {
  std::fill(swt_.begin(), swt_.end(), 0.0);
  std::fill(stemp_.begin(), stemp_.end(), 0.0);
  for (std::size_t p = 0; p < pos.size(); ++p)
    spread(pos[p], [&](std::size_t k, double wt, double, double) {
      swt_[k] += wt;
      stemp_[k] += temp[p] * wt;
    });
  t_temp_ = time;
  have_temperature_ = true;
}

Maps MapAccumulator::finish(double min_solid_fraction) const {
  Maps m;
  m.grid = g_;
  m.frames = frames_;
  m.time_from = t0_;
  m.time_to = t1_;
  m.temperature_time = t_temp_;
  const std::size_t n = g_.nodes();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double per = frames_ > 0 ? 1.0 / (length_ * frames_) : 0.0;
  MapField solid{"solid_fraction", "-", 1, std::vector<double>(n)};
  MapField liquid{"liquid", "m^3/m^3", 1, std::vector<double>(n)};
  MapField velocity{"flow_velocity", "m/s", 3, std::vector<double>(3 * n, 0.0)};
  MapField speed{"flow_speed", "m/s", 1, std::vector<double>(n)};
  MapField temperature{"granular_temperature", "m^2/s^2", 1, std::vector<double>(n)};
  MapField lpp{"liquid_per_particle", "m^3", 1, std::vector<double>(n)};
  MapField strain{"strain_rate", "1/s", 1, std::vector<double>(n)};
  MapField strain_cg{"strain_rate_cg", "1/s", 1, std::vector<double>(n)};
  for (std::size_t k = 0; k < n; ++k) {
    solid.data[k] = svol_[k] * per;
    liquid.data[k] = sliq_[k] * per;
    const bool inside = solid.data[k] >= min_solid_fraction && sw_[k] > 0.0;
    if (!inside) {
      for (int c = 0; c < 3; ++c) velocity.data[3 * k + static_cast<std::size_t>(c)] = nan;
      speed.data[k] = temperature.data[k] = lpp.data[k] = strain.data[k] = strain_cg.data[k] = nan;
      continue;
    }
    const double rho = svol_[k];
    const double vx = px_[k] / rho, vy = py_[k] / rho;
    velocity.data[3 * k] = vx;
    velocity.data[3 * k + 1] = vy;
    speed.data[k] = sspeed_[k] / sw_[k];
    lpp.data[k] = sliq_[k] / sw_[k];
    strain.data[k] = have_strain_ ? sstrain_[k] / sw_[k] : nan;
    temperature.data[k] = have_temperature_ && swt_[k] > 0.0 ? stemp_[k] / swt_[k] : nan;
    // grad V: d_a V_b = (d_a p_b - V_b d_a rho) / rho
    const double dxvx = (gpxx_[k] - vx * grx_[k]) / rho;
    const double dyvx = (gpxy_[k] - vx * gry_[k]) / rho;
    const double dxvy = (gpyx_[k] - vy * grx_[k]) / rho;
    const double dyvy = (gpyy_[k] - vy * gry_[k]) / rho;
    const double dxy = 0.5 * (dyvx + dxvy);
    strain_cg.data[k] = std::sqrt((dxvx - dyvy) * (dxvx - dyvy) + 4.0 * dxy * dxy);
  }
  // a sum over the events per axial length and time; NaN outside the bed where none spread
  auto event_map = [&](const char* name, const char* unit, const std::vector<double>& sums) {
    MapField f{name, unit, 1, std::vector<double>(n)};
    for (std::size_t k = 0; k < n; ++k)
      f.data[k] = std::isfinite(speed.data[k]) || sums[k] > 0.0
                      ? sums[k] / (length_ * event_seconds_)
                      : nan;
    return f;
  };
  const bool events = !sevents_.empty() && event_seconds_ > 0.0;
  const bool releases = events && !sreleased_.empty();
  MapField ruptures = events ? event_map("rupture_rate", "1/(m^3 s)", sevents_) : MapField{};
  MapField released = releases ? event_map("liquid_release_rate", "1/s", sreleased_) : MapField{};
  m.fields = {std::move(solid),       std::move(liquid), std::move(velocity), std::move(speed),
              std::move(temperature), std::move(lpp),    std::move(strain),   std::move(strain_cg)};
  if (events) m.fields.push_back(std::move(ruptures));
  if (releases) m.fields.push_back(std::move(released));
  return m;
}

void write_vti(const std::string& path, const Maps& maps) {
  const MapGrid& g = maps.grid;
  std::ostringstream xml;
  std::string data;
  xml.precision(17);
  xml << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n"
      << "<ImageData WholeExtent=\"0 " << g.nx - 1 << " 0 " << g.ny - 1 << " 0 0\" Origin=\""
      << g.x0 << " " << g.y0 << " " << g.z << "\" Spacing=\"" << g.h << " " << g.h << " " << g.h
      << "\">\n<Piece Extent=\"0 " << g.nx - 1 << " 0 " << g.ny - 1 << " 0 0\">\n"
      << "<PointData Scalars=\"solid_fraction\">\n";
  for (const auto& f : maps.fields) {
    if (f.data.size() != g.nodes() * static_cast<std::size_t>(f.components))
      throw std::logic_error("map field " + f.name + " has the wrong size");
    xml << "<DataArray type=\"Float64\" Name=\"" << f.name << "\" NumberOfComponents=\""
        << f.components << "\" format=\"appended\" offset=\"" << data.size() << "\"/>\n";
    const std::uint64_t bytes = f.data.size() * sizeof(double);
    data.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
    data.append(reinterpret_cast<const char*>(f.data.data()), bytes);
  }
  xml << "</PointData>\n<CellData>\n</CellData>\n</Piece>\n</ImageData>\n"
         "<AppendedData encoding=\"raw\">\n_";
  write_file_atomic(path, xml.str() + data + "\n</AppendedData>\n</VTKFile>\n");
}

void write_map_csv(const std::string& path, const Maps& maps) {
  const MapGrid& g = maps.grid;
  std::string s = fmt::format(
      "# wetdem coarse-grained maps: {} x {} nodes, spacing {} m, {} frames from t = {} to {} s, "
      "granular_temperature at t = {} s; units: x,y m",
      g.nx, g.ny, g.h, maps.frames, maps.time_from, maps.time_to, maps.temperature_time);
  for (const auto& f : maps.fields) s += fmt::format(", {} {}", f.name, f.unit);
  s += "\nx,y";
  for (const auto& f : maps.fields) {
    if (f.components == 1)
      s += "," + f.name;
    else
      s += fmt::format(",{0}_x,{0}_y,{0}_z", f.name);
  }
  s += "\n";
  std::string row;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const auto k = static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) +
                     static_cast<std::size_t>(i);
      row = fmt::format("{:.6g},{:.6g}", g.x(i), g.y(j));
      for (const auto& f : maps.fields)
        for (int c = 0; c < f.components; ++c)
          row += fmt::format(
              ",{:.9g}",
              f.data[k * static_cast<std::size_t>(f.components) + static_cast<std::size_t>(c)]);
      s += row;
      s += "\n";
    }
  write_file_atomic(path, s);
}

}  // namespace wetdem
