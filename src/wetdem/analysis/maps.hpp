// 2D maps on the drum cross-section by Gaussian coarse-graining (SPEC section 5; thesis 2.7 and
// Appendix B; the coarse-graining of Weinhart et al., Granular Matter 2012, in 2D).
//
// Each particle i at (x_i, y_i) spreads over the grid nodes r with the 2D Gaussian
//   w_i(r) = (exp(-|r - x_i|^2 / (2 w^2)) - exp(-c^2 / 2)) / S_i   for |r - x_i| < c w, else 0
// (the Gaussian shifted to zero at its cut-off, so it is continuous and its analytic gradient
// exact),
// where S_i = h^2 sum_nodes exp(...) makes h^2 sum_r w_i(r) = 1 exactly, so every integral of a
// density map is the particle sum to round-off (liquid conservation holds on the map). Axial
// averaging is the projection on (x, y) and a division by the drum length L; the time average
// sums F frames. At a node r:
//   solid_fraction        phi(r)  = sum_t sum_i V_p,i w_i / (L F)                       [-]
//   liquid                l(r)    = sum_t sum_i V_l,i w_i / (L F)   liquid volume per volume [-]
//                         h^2 L sum_r l(r) = mean total liquid
//   particle averages     <q>(r)  = sum_t sum_i q_i w_i / sum_t sum_i w_i  for q = flow speed
//                         |phi_i| (Eq. 11), strain rate (Eq. 13), liquid per particle V_l,i
//   granular_temperature  <T>(r) from one frame only (thesis 2.7.3), T_i of Eq. 12
//   rupture_rate          sum over rupture events e of c_e w_e(r) / (L T_e)  [1/(m^3 s)], the
//                         events found over T_e seconds (analysis/migration.hpp)
//   liquid_release_rate   sum over rupture events e of V_e w_e(r) / (L T_e)  [1/s], the liquid
//                         V_e they released: where the liquid is redistributed
//   flow_velocity         V(r) = p / rho, rho = sum V_p,i w_i, p = sum V_p,i phi_i w_i  [m/s]
//   strain_rate_cg        gamma(r) = sqrt((D_xx - D_yy)^2 + 4 D_xy^2) = sqrt(2 D':D'), with
//                         D = (grad V + grad V^T)/2 and grad V = (grad p - V (x) grad rho)/rho from
//                         the analytic kernel gradient grad w_i = -(r - x_i)/w^2 w_i  [1/s]
//                         (= G for a simple shear v_x = G y: the proper strain rate of App. B)
// Averages are NaN where the solid fraction is below a threshold (outside the bed).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

struct MapGrid {
  double x0 = 0.0, y0 = 0.0, z = 0.0;  // first node; z only places the VTI in 3D [m]
  double h = 1e-3;                     // spacing [m]
  int nx = 1, ny = 1;
  double x(int i) const { return x0 + h * i; }
  double y(int j) const { return y0 + h * j; }
  std::size_t nodes() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
  // A grid over [-R, R]^2 with room for the kernel's cut-off beyond it.
  static MapGrid around_drum(double radius, double spacing, double reach, double z);
};

struct MapField {
  std::string name, unit;
  int components = 1;
  std::vector<double> data;  // node-major, x fastest; size nodes * components
};

struct Maps {
  MapGrid grid;
  int frames = 0;
  double time_from = 0.0, time_to = 0.0;  // window [s]
  double temperature_time = 0.0;          // time of the temperature snapshot [s]
  std::vector<MapField> fields;
  const MapField* find(const std::string& name) const;
};

class MapAccumulator {
 public:
  // width w [m], kernel cut off at cutoff * w, axial length L [m].
  MapAccumulator(const MapGrid& grid, double width, double cutoff, double length);
  // One frame of the time average. `strain_rate` may be empty.
  void add_frame(std::span<const Vec3> positions, std::span<const double> radii,
                 std::span<const Vec3> flow_velocities, std::span<const double> flow_speeds,
                 std::span<const double> liquid, std::span<const double> strain_rate, double time);
  // Events (bridge ruptures) at `positions`, `weight` of them at each (empty: one each),
  // releasing `liquid` [m^3] there (empty: no release map), found over `seconds` of the run: the
  // map rupture_rate counts them per volume and time [1/(m^3 s)] (sum over events of
  // c_e w_e / (L T)), liquid_release_rate the liquid released per volume and time [1/s].
  void add_events(std::span<const Vec3> positions, std::span<const double> weight,
                  std::span<const double> liquid, double seconds);
  // The single snapshot of the granular temperature.
  void set_temperature(std::span<const Vec3> positions, std::span<const double> temperature,
                       double time);
  Maps finish(double min_solid_fraction) const;

 private:
  template <class F>
  void spread(const Vec3& x, F&& f) const;
  MapGrid g_;
  double w_, cut_, length_;
  int frames_ = 0;
  double t0_ = 0.0, t1_ = 0.0, t_temp_ = 0.0;
  bool have_temperature_ = false;
  std::vector<double> sw_, svol_, px_, py_, grx_, gry_, gpxx_, gpxy_, gpyx_, gpyy_, sspeed_, sliq_,
      sstrain_, swt_, stemp_;
  bool have_strain_ = false;
  std::vector<double> sevents_, sreleased_;
  double event_seconds_ = 0.0;
};

// ParaView ImageData (.vti), raw appended Float64 point data; atomic write, throws RunError.
void write_vti(const std::string& path, const Maps& maps);
// x,y then every field (vector components as name_x, name_y, name_z); one row per node.
void write_map_csv(const std::string& path, const Maps& maps);

}  // namespace wetdem
