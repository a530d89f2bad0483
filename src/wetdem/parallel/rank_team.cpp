#include "wetdem/parallel/rank_team.hpp"

#include <algorithm>

#include "wetdem/engine/model.hpp"

namespace wetdem {

std::string not_on_ranks(const Model& m) {
  if (m.periodic.any()) return "periodic boundaries (ghosts across a period are not built yet)";
  if (m.outflow.enabled) return "an outlet (outflow.*)";
  if (m.pour.enabled) return "pouring (pour.*)";
  if (std::any_of(m.walls.begin(), m.walls.end(),
                  [](const Wall& w) { return w.shape == WallShape::Mesh; }))
    return "mesh walls";
  return {};
}

}  // namespace wetdem
