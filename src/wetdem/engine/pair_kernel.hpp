// The pair pass kernels: over a range of list pairs, the gap of every pair and the force law of
// every pair with a force (engine/pair_lanes-inl.h), written into the pair table (the forces of a
// fused pass into the block's scratch, PairKernelData::force). Two kernels with the same bits: the
// portable one (engine/forces.cpp, any options) and the vector one (engine/pair_kernel_simd.cpp,
// written once with Highway and dispatched at run time to the processor's best target, core/simd).
// This header holds plain data only, as every target's code includes it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "wetdem/contact/contact_laws.hpp"

namespace wetdem {

struct Wall;  // walls/wall.hpp

// Several species (Model::species): the numbers of one type of contact (a species pair; or a
// species at the walls) in `SpeciesTypes::numbers`: law L's fields (all doubles, in their order:
// contact/contact_laws.hpp), then mu_s, mu_d and mu_r, type_stride<L> doubles a type.
template <class L>
inline constexpr std::size_t law_field_count = sizeof(L) / sizeof(double);
template <class L>
inline constexpr std::size_t type_stride = law_field_count<L> + 3;

// The species of the particles and the numbers of each type of contact, where a run has more than
// one species (count > 1); else count 1 and null arrays: every contact has the pass's numbers
// (lanes::PairLawParams). A pair (i, j) is of type S species[i] + species[j]; a particle at a
// wall of type species[i].
namespace lanes {
struct PairLawParams;
}
struct SpeciesTypes {
  std::uint32_t count = 1;                     // S
  const std::uint8_t* species = nullptr;       // per particle
  const double* numbers = nullptr;             // type_stride<L> per type, for the pass's law L
  const lanes::PairLawParams* laws = nullptr;  // per type (the portable kernels read these)
};

namespace lanes {
// Constant parameters of the law of one contact type (particle-particle, or particle-wall).
struct PairLawParams {
  // the contact law (its index in ContactLaws, contact/contact_laws.hpp) and the parameters of
  // every law (the kernel reads those of `contact_law`)
  std::uint8_t contact_law = 0;
  ContactLaws laws{};
  // the bridge law (its index in BridgeLaws, liquid/bridge_laws.hpp)
  std::uint8_t bridge_law = 0;
  double friction_static = 0.0, friction_dynamic = 0.0;  // mu_s, mu_d [-]
  double dt = 0.0;                                       // [s]
  bool wet = false;                                      // capillary bridges on
  // rolling resistance (Luding 2008): on, mu_r [-] (k_r and gamma_r from the law)
  bool rolling = false;
  double rolling_friction = 0.0;
  // viscous lubrication of the bridges between beads apart (SPEC 3): on, mu_l [Pa s]
  bool lubrication = false;
  double viscosity = 0.0;
};
}  // namespace lanes

// Raw views of the state the kernels read and write. Vectors of three are stored x, y, z.
struct PairKernelData {
  const double* position;          // 3 per particle [m]
  const double* velocity;          // 3 per particle [m/s]
  const double* angular_velocity;  // 3 per particle [1/s]
  const double* radius;            // per particle [m]
  std::size_t particle_count;      // the arrays' length
  // the radius of every particle where all have the same (the kernels then read no radii),
  // else 0
  double uniform_radius;
  // 1/m per particle (0 for a fixed one), for the laws whose damping needs m*
  // (Law::needs_mass, contact/contact_laws.hpp), else null
  const double* inv_mass;
  const std::uint32_t* first;  // per pair
  const std::uint32_t* second;
  // periodic boundaries: 3 per pair, the image shift s of d = (x_first - x_second) + s
  // (PairTable::image_shift); null without
  const double* image_shift;
  // the rolling springs xi_r [m], 3 per pair (PairTable::rolling_spring), where rolling
  // resistance is on (law.rolling), else null
  double* rolling_spring;
  // the bridge volumes V_b [m^3] per pair (PairTable::bridge_volume), where lubrication is on
  // (law.lubrication), else null
  const double* bridge_volume;
  // the bridge law's third term per pair (PairTable::capillary_shape) for a law that has one
  // (Bridge::needs_shape), else null
  const double* capillary_shape;
  double* record;  // PairRecord array, pair_record_stride doubles each (layout checked in
                   // forces.cpp): sliding spring 0-2, S_c 3, F_max 4, sqrt(r / V_b) 5
  const std::uint8_t* was_in_contact;  // per pair
  double* gap;                         // per pair [m]
  std::uint8_t* active;                // per pair
  std::uint8_t* event;                 // per pair
  // The force on `first` of each pair with a force [N]: pair k's at force[3 (k - force_first)].
  // Between outputs that is the force pass's block scratch (only the block's sums read it);
  // otherwise the pair table's array, with force_first 0.
  double* force;
  std::size_t force_first;
  double* table_force;      // the pair table's forces (3 per pair): an ended pair's are zeroed here
  double* normal_force;     // per pair [N]
  double* capillary_force;  // per pair [N]
  // Whether to store normal_force and capillary_force of the pairs with a force, which only
  // outputs read (a fused step, looked at by no one, skips them; an ended pair's are zeroed).
  bool store_outputs;
  lanes::PairLawParams law;
  SpeciesTypes types;  // several species: each pair's numbers by its type
};

inline constexpr std::size_t pair_record_stride = 6;          // doubles per PairRecord
inline constexpr std::size_t wall_record_stride = 8;          // doubles per ContactRecord
inline constexpr std::size_t wall_record_bonded_offset = 56;  // bytes to was_in_contact

// What a kernel call lists, in ascending order: the pairs that have a force after it (`active`),
// and those touching (the only ones with torques), with their torques beside them: torque[c][a]
// is component c of the torque on `first` (c = 0-2) and on `second` (c = 3-5) of the pair
// touching[a] (contiguous stores; the pair table's own torques are not written). Room for
// k1 - k0 entries each, and with_force for pair_list_room more (whole vectors are stored).
inline constexpr std::size_t pair_list_room = 64;
struct PairLists {
  std::uint32_t* with_force;
  std::uint32_t* touching;
  double* torque[6];
  std::size_t n_with_force = 0, n_touching = 0;
};

// The end of the force pass, with kick, for the particles [b, e) of a block: f = force + sum_force
// and t = torque + sum_torque become the particle's force and torque, then the second half kick
// and, with drift, the next step's first half kick and drift; the sums are zeroed
// (System::force_pass, `finish`: the same operations, so the same bits). A vector at a time.
// Vectors of three are stored x, y, z.
struct FinishData {
  double* force;   // 3 per particle: gravity and walls in, the total out [N]; particle p's at
                   // force[3 (p - force_first)] (between outputs the block's scratch)
  double* torque;  // [N m], as force
  std::size_t force_first;
  double* sum_force;  // 3 per particle: the pair sums, zeroed
  double* sum_torque;
  const double* inv_mass;  // per particle
  const double* inv_inertia;
  double* velocity;  // 3 per particle
  double* angular_velocity;
  double* position;
  const double* position_at_build;
  double half_dt, dt;
  bool drift;
};
struct FinishResult {
  double max_speed2 = 0.0;     // the largest |v|^2 after the kick
  double displacement2 = 0.0;  // with drift: the largest |x - x_build|^2
  std::uint64_t not_finite = 0;
};
void finish_simd(const FinishData& d, std::size_t b, std::size_t e, FinishResult& result);

// The particle-wall entries [s0, s1) of the force pass, two vectors at a time: the wall law of
// System::force_pass (`wall_entry`: gap and normal of a plane or the inside of a cylinder,
// evaluate_contact, the wall bridge's capillary force, the entry's flags and outputs) with the
// same operations, so the same bits; each entry's force and torque are then added to its
// particle's in the order of the entries. Without rolling resistance.
inline constexpr std::size_t wall_param_stride = 16;  // doubles per wall in `walls`
struct WallKernelData {
  const double* position;  // 3 per particle
  const double* velocity;
  const double* angular_velocity;
  const double* radius;
  double uniform_radius;  // as PairKernelData::uniform_radius
  double* force;          // 3 per particle: the entries' forces are added; particle p's at
                          // force[3 (p - force_first)] (as in FinishData)
  double* torque;         // 3 per particle, as force
  std::size_t force_first;
  const std::uint32_t* particle;  // per entry
  const std::uint32_t* wall;      // per entry
  double* record;  // ContactRecord array, wall_record_stride doubles each (layout checked in
                   // forces.cpp): sliding spring 0-2, V_b 3, S_c 4, F_max 5, sqrt(r / V_b) 6,
                   // was_in_contact byte 56
  double* gap;     // per entry
  std::uint8_t* active;
  std::uint8_t* event;
  double* normal_force;
  double* capillary_force;
  double* tangential_force;  // 3 per entry
  // Whether to store normal_force, capillary_force and tangential_force of the entries with a
  // force (as PairKernelData::store_outputs: an ended entry's are zeroed either way).
  bool store_outputs;
  // per wall: shape (WallShape: 0 plane, 1 cylinder, 2-4 the others), point 1-3, normal or axis
  // 4-6, radius 7, velocity 8-10, angular velocity 11-13, bridges (0 or 1) 14
  const double* walls;
  std::size_t wall_count;
  // The walls themselves, for the gaps of the shapes other than planes and cylinders (Wall::gap,
  // lane by lane), and whether there are any.
  const Wall* wall_objects;
  bool other_shapes;
  // the particle-wall law (r* = the particle's radius, m* its mass), with the wall bridges'
  // viscous lubrication (SPEC 3) and rolling resistance (the wall not turning)
  lanes::PairLawParams law;
  double* rolling_spring;         // 3 per entry where law.rolling, else null
  const double* inv_mass;         // per particle, for a law that needs m* (else null)
  const double* capillary_shape;  // per entry, for a bridge law with a third term (else null)
  SpeciesTypes types;             // several species: each entry's numbers by its species
  // mesh walls' slots (WallTable::mesh_gap, mesh_normal: 3 per entry): this pass's gap and
  // normal of each, read lane by lane; null without mesh walls
  const double* mesh_gap;
  const double* mesh_normal;
};
void wall_kernel_simd(const WallKernelData& d, std::size_t s0, std::size_t s1);

// The vector kernel over pairs [k0, k1), on the target core/simd.hpp chose.
void pair_kernel_simd(const PairKernelData& d, std::size_t k0, std::size_t k1, PairLists& lists);

// The three kernels of one fixed SVE vector length, which those above call where core/simd.hpp
// chose that target (64-bit Arm builds: engine/pair_kernel_simd.cpp compiled once per length,
// src/CMakeLists.txt).
struct VectorKernels {
  void (*pair)(const PairKernelData& d, std::size_t k0, std::size_t k1, PairLists& lists);
  void (*wall)(const WallKernelData& d, std::size_t s0, std::size_t s1);
  void (*finish)(const FinishData& d, std::size_t b, std::size_t e, FinishResult& result);
};
namespace sve256 {
extern const VectorKernels kernels;
}
namespace sve2_128 {
extern const VectorKernels kernels;
}

}  // namespace wetdem
