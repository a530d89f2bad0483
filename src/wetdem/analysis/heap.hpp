// The angle of repose of a heap poured onto a plane, y up: the free particles are binned in
// rings by their horizontal distance rho from the heap's axis (the vertical line through their
// median x and z); in each ring the highest particle top y + r is the surface; a line
// v = a + b rho is fitted by least squares through the rings between `fit_from` and `fit_to` of
// the heap's radius R (the outer edge of the outermost ring that holds a particle), and the
// angle is atan(-b). The heap ends at the first two empty rings out from the axis (beads that
// rolled away beyond are not the heap). Its height is the highest top; particles more than
// `max_gap` radii
// above the ring's next-highest (in flight) are not surface, as in the drum's measure
// (analysis/repose.hpp).
#pragma once

#include <cstdint>
#include <vector>

#include "wetdem/core/vec3.hpp"

namespace wetdem {

struct HeapResult {
  double angle = 0.0;   // [deg], NaN when fewer than 3 rings are fitted
  double height = 0.0;  // highest top above y_base [m]
  double radius = 0.0;  // R [m]
  int rings_fitted = 0;
};

// fixed[id]: the particle is fixed (a rough base: not part of the heap)
HeapResult heap_angle(const std::vector<std::uint32_t>& id, const std::vector<Vec3>& position,
                      const std::vector<double>& radius, const std::vector<bool>& fixed,
                      double y_base, double ring_width, double fit_from = 0.2, double fit_to = 0.8,
                      double max_gap = 4.0);

}  // namespace wetdem
