// From a checked case file to a ready System: resolves the contact parameters (thesis Eq. 10),
// the drum or the walls of a generic scene, the liquid model, and places the particles (the
// thesis' square grid in the drum, or a particle list). All cross-key checks live here and name
// the keys involved.
#pragma once

#include <string>

#include "wetdem/case/config.hpp"
#include "wetdem/engine/system.hpp"

namespace wetdem {

// Resolves the model (no particles); throws InputError for inconsistent keys.
Model build_model(const Config& config);
// Builds the whole initial state.
System build_system(const Config& config);

// The expected bed height [m] above the drum's lowest point: the circular segment of a drum of
// radius R that holds `area` (solved by bisection on the segment-area formula).
double segment_height(double radius, double area);

}  // namespace wetdem
