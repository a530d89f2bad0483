#include "wetdem/parallel/rank_team.hpp"

#include "wetdem/engine/model.hpp"

namespace wetdem {

std::string not_on_ranks(const Model& m) {
  if (m.periodic.periodic[0] && m.periodic.periodic[1] && m.periodic.periodic[2])
    return "periodic boundaries along all three axes (the slabs are cut along an axis that is "
           "not periodic)";
  if (m.outflow.enabled) return "an outlet (outflow.*)";
  if (m.pour.enabled) return "pouring (pour.*)";
  for (const Wall& w : m.walls)
    if (w.servo.on())
      return "a servo wall ('" + w.name + "': its load would be summed over the ranks each step)";
  return {};
}

}  // namespace wetdem
