// Measures of the liquid's migration in the drum, as numbers rather than maps (thesis 3.2.3,
// Figures 24-27; the conclusion: "the liquid migrating away from regions of high strain rate").
//
// Bed centre and shells: the bed's centre c is the mean in-plane position of its particles; the
// particles, ranked by their distance to c, fall into `shells` shells of equal particle count
// (shell 1 the innermost fifth for 5 shells). A shell's liquid is the mean liquid per particle
// (V_f + 1/2 sum V_b, thesis 2.7.4) of its particles over the mean of all: 1 everywhere for a
// uniform distribution; shell 1 > 1 when the liquid gathers in the bed's core (the thesis' low
// capillary force), < 1 when the core dries (its high force, Figure 27).
//
// Ruptures between frames. Counted in the engine (frames of versions 3 and 4 hold each
// particle's count of ruptured bridges to other particles, Particles::ruptures): a particle whose
// count rose by c between the frames took part in c ruptures, each shared by two particles, so
// it stands for c/2 ruptures at its place in the first frame; every rupture is seen, however
// short its bridge lived. Without counts (versions 1 and 2): a particle-particle bridge with
// V_b > 0 in one frame and none in the next ruptured in between (V_b > 0 ends only by a
// rupture), one at the midpoint of the pair in the first frame; a bridge that forms and
// ruptures within one output interval is not seen, so this undercounts short bridges and shows
// where lasting bridges break.
//
// Map measures, over the nodes inside the bed (flow speed defined): the distance from the bed's
// centre of a field's weight, sum f d / sum f, over the bed's rms radius (sqrt of sum phi d^2 /
// sum phi, phi the solid fraction): below 1 when f sits nearer the centre than the bed's mass;
// the Pearson correlation of two maps; the flowing layer's thickness along the surface normal
// through the bed's centre (from the free surface down to where the flow speed falls below a
// fraction of its largest value on that line); the mean granular temperature of the bed's lower
// half (below its centre).
#pragma once

#include <span>
#include <vector>

#include "wetdem/analysis/frames.hpp"
#include "wetdem/analysis/maps.hpp"
#include "wetdem/core/vec3.hpp"

namespace wetdem {

// In-plane (x, y) mean of the positions.
Vec3 bed_centre(std::span<const Vec3> positions);

// Mean liquid per particle of each shell over the mean of all (see above); size `shells`.
std::vector<double> liquid_shells(std::span<const Vec3> positions, std::span<const double> liquid,
                                  int shells);

// Midpoints (frame `a`'s positions) of the particle-particle bridges of `a` that `b` no longer
// has. Both frames sorted by id (as frames.bin holds them).
// With `volumes`: their V_b in `a` too.
std::vector<Vec3> ruptured_between(const Frame& a, const Frame& b,
                                   std::vector<double>* volumes = nullptr);

// The ruptures between frames a and b as places and weights (the number of ruptures each place
// stands for) and the liquid they released, from the counts and released liquid where both
// frames have them (the particle's rise of released liquid), else from ruptured_between (V_b of
// each bridge gone). Particles not in both frames are left out.
struct RuptureEvents {
  std::vector<Vec3> place;
  std::vector<double> weight;
  std::vector<double> liquid;  // the liquid released there [m^3]
  bool counted = false;        // from the engine's counts
  double total() const;
};
RuptureEvents ruptures_between(const Frame& a, const Frame& b);

// sum f d / sum f over the bed's nodes, over the bed's rms radius (NaN without weight).
double weighted_distance(const Maps& maps, const std::string& field, const Vec3& centre);
// Pearson correlation of two map fields over the nodes where both are finite.
double map_correlation(const Maps& maps, const std::string& a, const std::string& b);
// Depth [m] of the flowing layer on the line through `centre` along the surface normal `up_n`
// (unit, pointing out of the bed): from the last node with solid fraction >= `solid_min` to the
// first node below the free surface where the flow speed falls below `fraction` of its largest
// value on the line. NaN when the line finds no bed.
double flowing_layer_depth(const Maps& maps, const Vec3& centre, const Vec3& up_n, double solid_min,
                           double fraction);
// The solid-fraction-weighted mean liquid per particle of the bed's nodes where `field` is in
// its top `share` (0.1: the highest tenth of the nodes), over that mean of all the bed's nodes:
// below 1 when the liquid has left the places where the field is highest.
double liquid_where_highest(const Maps& maps, const std::string& field, double share);
// Mean of a map field over the bed's nodes below the centre's height (v = x . up).
double lower_half_mean(const Maps& maps, const std::string& field, const Vec3& centre,
                       const Vec3& up);

}  // namespace wetdem
