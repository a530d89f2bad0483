// The derived numbers of a case (`wetdem info`): particle count and mass, k, gamma and t_c of both
// contact kinds (thesis Eq. 10), dt / t_c, the Froude number, the expected fill height, and for
// a wet case V_max (Eq. 3), the initial film, F_max (Eq. 6), S_c(V_max) (Eq. 7), the Bond and
// capillary numbers (Eq. 14, 15). For the command line and the Python module.
#pragma once

#include <nlohmann/json.hpp>

#include "wetdem/engine/system.hpp"

namespace wetdem {

nlohmann::ordered_json derived_numbers(const System& system);

}  // namespace wetdem
