// The candidate test of the linked-cell search (neighbor/linked_cells.cpp) for a run of
// consecutive cell members, a vector at a time (neighbor/search_simd.cpp, Highway, on the target
// core/simd.hpp chose). The test is the portable loop's, with the same operations: member m is
// near particle i when
//   (dx^2 + dy^2) + dz^2 <= ((r_i + r_m) + skin)^2,   d = x_m - x_i.
// This header holds plain data only, as every target's code includes it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace wetdem {

// The members of the cells in cell order: their particle indices and positions and radii, each
// array readable member_padding entries beyond its last member (the vector test reads whole
// vectors; what it reads beyond a run counts for nothing).
inline constexpr std::size_t member_padding = 16;
struct CellMembers {
  const std::uint32_t* index;
  const double *x, *y, *z, *r;
};

// Appends the members of [m0, m1) near particle i (position xi, radius ri) to `up` (those with
// an index above i) and `down` (below i), in member order, and advances n_up and n_down. Both
// lists need room for member_padding more entries than they receive.
void near_members_simd(const CellMembers& members, std::uint32_t m0, std::uint32_t m1,
                       std::uint32_t i, const double xi[3], double ri, double skin,
                       std::uint32_t* up, std::size_t& n_up, std::uint32_t* down,
                       std::size_t& n_down);

// The same test for one fixed SVE vector length, which near_members_simd calls where
// core/simd.hpp chose that target (64-bit Arm builds: neighbor/search_simd.cpp compiled once per
// length, src/CMakeLists.txt).
using NearMembersKernel = void (*)(const CellMembers& members, std::uint32_t m0, std::uint32_t m1,
                                   std::uint32_t i, const double xi[3], double ri, double skin,
                                   std::uint32_t* up, std::size_t& n_up, std::uint32_t* down,
                                   std::size_t& n_down);
namespace sve256 {
extern const NearMembersKernel near_members;
}
namespace sve2_128 {
extern const NearMembersKernel near_members;
}

}  // namespace wetdem
