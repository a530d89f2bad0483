// Particle data as structure-of-arrays. Index order is internal (particles are re-sorted for
// memory locality, neighbor.sort_order); `id` is the stable name of a particle in every file wetdem
// writes.
#pragma once

#include <cstdint>
#include <vector>

#include "wetdem/boundary/periodic.hpp"
#include "wetdem/core/vec3.hpp"

namespace wetdem {

struct Particles {
  std::vector<std::uint32_t> id;
  std::vector<Vec3> position;          // x [m]
  std::vector<Vec3> velocity;          // v [m/s]
  std::vector<Vec3> angular_velocity;  // w [rad/s]
  std::vector<Vec3> force;             // F [N], from the last force pass
  std::vector<Vec3> torque;            // T [N m]
  std::vector<double> radius;          // r [m]
  // 1/m and 1/I; both 0 for a fixed particle (infinite mass: no force moves it, and it has no
  // weight), which otherwise has contacts, bridges and liquid like any other
  std::vector<double> inv_mass;         // 1/m [1/kg]
  std::vector<double> inv_inertia;      // 1/(2/5 m r^2) [1/(kg m^2)]
  std::vector<double> film_volume;      // V_f [m^3], liquid film on the particle
  std::vector<Vec3> position_at_build;  // x at the last neighbour-list build [m]
  std::vector<Image> image;             // periods crossed (periodic boundaries), else zeros
  // The liquid bridges to other particles (V_b > 0) that ruptured since the run began, counted
  // at each rupture (liquid/migration.cpp), and the liquid they released to this particle, V_b/2
  // each [m^3]: where and how much liquid is redistributed (thesis 3.2.3)
  std::vector<std::uint32_t> ruptures;
  std::vector<double> released_liquid;
  // the species of each particle: its index in Model::species (all 0 with one species)
  std::vector<std::uint8_t> species;
  // The particle's place in the one order of the whole run: ascending (order_code, id) is the
  // index order, on one rank and on every rank of a domain decomposition (whose local orders
  // are then parts of the one order, so that every sum over a particle's pairs, which runs in
  // the order of its partners, gives the same bits on any number of ranks). Set at each re-sort
  // (the cell key, neighbor/linked_cells.hpp sort_order), to the index when a run starts or
  // reads a checkpoint (number_in_order), and to after-all for a particle added since
  // (order_last).
  std::vector<std::uint64_t> order_code;
  static constexpr std::uint64_t order_last = ~std::uint64_t{0};
  void number_in_order() {
    for (std::size_t i = 0; i < order_code.size(); ++i) order_code[i] = i;
  }

  std::size_t size() const { return id.size(); }
  void resize(std::size_t n);
  // Adds a sphere of density rho with the kinematics given (fixed: at rest, never moving).
  void add(std::uint32_t pid, const Vec3& x, const Vec3& v, const Vec3& w, double r, double rho,
           double film, bool fixed = false, std::uint8_t of_species = 0);
  bool fixed(std::size_t i) const { return inv_mass[i] == 0.0; }
  // the position as if no periodic boundary had wrapped it
  Vec3 unwrapped_position(std::size_t i, const PeriodicBox& box) const {
    return box.unwrapped(position[i], image[i]);
  }
  // Reorders: new index k holds what was at old index order[k] (the particles not in `order`
  // are removed).
  void permute(const std::vector<std::uint32_t>& order);
  double mass(std::size_t i) const { return 1.0 / inv_mass[i]; }  // (infinite when fixed)
};

}  // namespace wetdem
