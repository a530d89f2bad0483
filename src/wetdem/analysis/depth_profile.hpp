// Depth profiles of a layer flowing along x over a base, periodic along x and z (a chute):
// fields coarse-grained across the periodic directions with a Gaussian in the depth y
// (Weinhart, Thornton, Luding & Bokhove 2012, "From discrete particles to continuum fields near a
// boundary"; MercuryDPM's CG with a one-dimensional Gaussian), summed over the frames of a window:
//   solid fraction  phi(y) = sum_i V_i W(y - y_i) / A                        (A = L_x L_z)
//   velocity        u(y)   = sum_i m_i v_i W / sum_i m_i W                   (mass weighted)
//   temperature     T(y)   = sum_i m_i |v_i - u(y_i)|^2 W / (3 sum_i m_i W)  (thesis Eq. 12 in CG)
//   liquid, bridges,        per particle: sum_i q_i W / sum_i W
//   coordination number     (the number of particles, free or fixed, a particle touches:
//                            |x_i - x_j| < r_i + r_j + tolerance, the minimum image across the
//                            periods; the tolerance is the frames' rounding, see contact_numbers)
// with W(s) = exp(-s^2 / 2w^2) / (sqrt(2 pi) w), cut at `cutoff` w. Fixed particles (a rough
// base) count in the solid fraction only. Per frame also the flow's bulk numbers:
//   depth-averaged velocity  U = sum m v_x / sum m,  flow height  h = 2 (<y>_m - y_base) (a
//   uniform layer from the base's top y_base up to y_base + h), mass flow rate per unit width
//   Q = sum m v_x / L_x.
#pragma once

#include <cstdint>
#include <vector>

#include "wetdem/analysis/frames.hpp"

namespace wetdem {

struct DepthProfile {
  double y_from = 0.0, dy = 0.0;  // bin k at y_from + (k + 1/2) dy [m]
  std::vector<double> solid_fraction, velocity_x, velocity_y, temperature, liquid_per_particle,
      bridges_per_particle, coordination_number;
  std::size_t frames = 0;
  double y(std::size_t k) const { return y_from + (static_cast<double>(k) + 0.5) * dy; }
};

struct FlowNumbers {
  double time = 0.0;
  double depth_averaged_velocity = 0.0;  // U [m/s]
  double flow_height = 0.0;              // h above the base [m]
  double mass_flow_rate = 0.0;           // Q per unit width [kg/(m s)]
  double kinetic_energy = 0.0;           // of the free particles [J]
};

class DepthProfileAccumulator {
 public:
  // bins of dy from y_from to y_to; the periods L_x and L_z across the flow; density of the
  // beads; fixed: per id, whether the particle is fixed (ids beyond it are free)
  // contact_tolerance: as for contact_numbers
  DepthProfileAccumulator(double y_from, double y_to, double dy, double width, double cutoff,
                          double length_x, double length_z, double density, std::vector<bool> fixed,
                          double contact_tolerance = 0.0);
  void add_frame(const Frame& f);
  DepthProfile result() const;

 private:
  bool is_fixed(std::uint32_t id) const { return id < fixed_.size() && fixed_[id]; }
  // calls g(bin, weight) for the bins within the cutoff of y
  template <class G>
  void spread(double y, G&& g) const;
  double y_from_, dy_, w_, cutoff_, length_x_, length_z_, area_, density_, tolerance_;
  std::size_t bins_;
  std::vector<bool> fixed_;
  std::vector<double> volume_, mass_, px_, py_, kin_, count_, liquid_, bridges_, contacts_;
  std::size_t frames_ = 0;
};

// Per particle of the frame (in its order), the number of particles it touches,
// |x_i - x_j| < r_i + r_j + tolerance, with the minimum image along x and z where the period
// (length_x, length_z) is > 0. Glass-stiff contacts overlap by nanometres, less than float32
// frames resolve: give those frames' rounding as the tolerance (frame_contact_tolerance).
std::vector<int> contact_numbers(const Frame& f, double length_x, double length_z,
                                 double tolerance = 0.0);

// The largest error of a distance between two positions of the frame as stored: with value_bytes
// = 4 (float32) each coordinate is rounded by up to 2^-24 of the largest |coordinate|, so a
// distance by up to 2 sqrt(3) 2^-24 max|x|; float64 frames: 0 (the engine's own positions).
double frame_contact_tolerance(const Frame& f, int value_bytes);

// The bulk numbers of one frame (free particles only); y_base the top of the base, length L_x.
FlowNumbers flow_numbers(const Frame& f, const std::vector<bool>& fixed, double density,
                         double y_base, double length);

}  // namespace wetdem
